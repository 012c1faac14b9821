#pragma once
// The linear solves inside Newton: CG or GMRES preconditioned by ML AMG with the rigid-body
// modes as near-null space, or a direct solve (Amesos KLU or MUMPS, or CHOLMOD on one rank).
#include "continuum/parameters.h"

#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <Epetra_MultiVector.h>

#include <memory>

namespace cellmech::continuum
{
  class LinearSolver
  {
  public:
    LinearSolver(const LinearSolverParameters &parameters, unsigned int degree);
    ~LinearSolver();

    /// Builds the AMG hierarchy (or the factorisation) for `matrix`, which must outlive the
    /// solves; `null_space`: the six rigid-body modes on the matrix's row map.
    void
    initialize(const dealii::TrilinosWrappers::SparseMatrix &matrix,
               const Epetra_MultiVector                     &null_space);
    /// x = A^-1 b to the relative tolerance; returns the iteration count (1 for direct, 0 for
    /// b = 0).
    unsigned int
    solve(const dealii::TrilinosWrappers::SparseMatrix &matrix,
          dealii::TrilinosWrappers::MPI::Vector        &x,
          const dealii::TrilinosWrappers::MPI::Vector  &b);
    unsigned int
    setups() const
    {
      return n_setups;
    }
    /// Whether the matrices to come are symmetric (the default). A nonsymmetric one (the
    /// force-based material weighting) is factorised by Amesos KLU where CHOLMOD was asked for
    /// (MUMPS where MUMPS was) and solved by GMRES where the parameters ask for CG; takes effect
    /// at the next initialize().
    void
    set_symmetric(bool symmetric)
    {
      symmetric_matrix = symmetric;
    }

  private:
    LinearSolverParameters                                     prm;
    unsigned int                                               degree;
    std::unique_ptr<dealii::TrilinosWrappers::PreconditionAMG> amg;
    dealii::SolverControl                                      direct_control;
    std::unique_ptr<dealii::TrilinosWrappers::SolverDirect>    direct;
    /// The CHOLMOD factor of `Direct solver = cholmod` (one rank), opaque here so that the
    /// header does not pull in SuiteSparse.
    struct Cholesky;
    std::unique_ptr<Cholesky> cholesky;
    unsigned int              n_setups         = 0;
    bool                      symmetric_matrix = true;
  };
} // namespace cellmech::continuum
