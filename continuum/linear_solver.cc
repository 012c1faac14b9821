#include "continuum/linear_solver.h"

#include "continuum/solve_failure.h"

#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_gmres.h>

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>
#include <Epetra_CrsMatrix.h>
#include <Teuchos_ParameterList.hpp>

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace cellmech::continuum
{
  using namespace dealii;

  // The matrix is symmetric positive definite (stiffness, springs, membrane; constrained rows
  // keep a positive diagonal): a supernodal Cholesky factor of its lower triangle.
  struct LinearSolver::Cholesky
  {
    Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> factor;
    Eigen::VectorXd                                                        rhs, solution;
  };

  LinearSolver::LinearSolver(const LinearSolverParameters &parameters, const unsigned int p)
      : prm(parameters)
      , degree(p)
  {
  }

  LinearSolver::~LinearSolver() = default;

  namespace
  {
    bool
    use_cholmod(const LinearSolverParameters         &prm,
                const TrilinosWrappers::SparseMatrix &matrix,
                const bool                            symmetric)
    {
      return symmetric && prm.solver == "direct" && prm.direct_solver == "cholmod" &&
             matrix.trilinos_matrix().Comm().NumProc() == 1;
    }
  } // namespace

  void
  LinearSolver::initialize(const TrilinosWrappers::SparseMatrix &matrix,
                           const Epetra_MultiVector             &null_space)
  {
    ++n_setups;
    if (use_cholmod(prm, matrix, symmetric_matrix))
      {
        const Epetra_CrsMatrix             &A   = matrix.trilinos_matrix();
        const Epetra_Map                   &row = A.RowMap();
        const Epetra_Map                   &col = A.ColMap();
        const int                           n   = A.NumMyRows();
        std::vector<Eigen::Triplet<double>> entries;
        entries.reserve(static_cast<std::size_t>(A.NumMyNonzeros()));
        for (int i = 0; i < n; ++i)
          {
            int     length  = 0;
            double *values  = nullptr;
            int    *indices = nullptr;
            A.ExtractMyRowView(i, length, values, indices);
            for (int k = 0; k < length; ++k)
              {
                const int j = row.LID(col.GID(indices[k]));
                if (j >= i)
                  entries.emplace_back(j, i, values[k]);
              }
          }
        Eigen::SparseMatrix<double> lower(n, n);
        lower.setFromTriplets(entries.begin(), entries.end());
        cholesky = std::make_unique<Cholesky>();
        cholesky->factor.compute(lower);
        if (cholesky->factor.info() != Eigen::Success)
          throw SolveFailure("continuum: the CHOLMOD factorisation failed (the matrix is not "
                             "positive definite)");
        cholesky->rhs.resize(n);
        return;
      }
    if (prm.solver == "direct")
      {
        direct = std::make_unique<TrilinosWrappers::SolverDirect>(
            direct_control,
            TrilinosWrappers::SolverDirect::AdditionalData(
                false,
                // CHOLMOD's place: MUMPS on several ranks (symmetric), KLU for a nonsymmetric
                // matrix (always built into Amesos).
                prm.direct_solver == "klu" || (!symmetric_matrix && prm.direct_solver == "cholmod")
                    ? "Amesos_Klu"
                    : "Amesos_Mumps"));
        direct->initialize(matrix);
        return;
      }
    TrilinosWrappers::PreconditionAMG::AdditionalData data;
    data.elliptic              = true;
    data.higher_order_elements = degree > 1;
    data.smoother_sweeps       = prm.amg_smoother_sweeps;
    data.w_cycle               = prm.amg_w_cycle;
    data.aggregation_threshold = prm.amg_aggregation_threshold;
    Teuchos::ParameterList              list;
    std::unique_ptr<Epetra_MultiVector> translations;
    data.set_parameters(list, translations, matrix);
    list.set("null space: type", "pre-computed");
    list.set("null space: dimension", null_space.NumVectors());
    list.set("null space: vectors", null_space.Values());
    list.set("coarse: max size", static_cast<int>(prm.amg_coarse_size));
    amg = std::make_unique<TrilinosWrappers::PreconditionAMG>();
    amg->initialize(matrix, list);
  }

  unsigned int
  LinearSolver::solve(const TrilinosWrappers::SparseMatrix &matrix,
                      TrilinosWrappers::MPI::Vector        &x,
                      const TrilinosWrappers::MPI::Vector  &b)
  {
    if (use_cholmod(prm, matrix, symmetric_matrix))
      {
        const auto &bv = b.trilinos_vector();
        std::copy(bv[0], bv[0] + bv.MyLength(), cholesky->rhs.data());
        cholesky->solution = cholesky->factor.solve(cholesky->rhs);
        std::copy(cholesky->solution.data(),
                  cholesky->solution.data() + cholesky->solution.size(),
                  x.trilinos_vector()[0]);
        return 1;
      }
    if (prm.solver == "direct")
      {
        direct->solve(x, b);
        return 1;
      }
    const double  norm = b.l2_norm();
    SolverControl control(prm.max_iterations, std::max(prm.tolerance * norm, 1e-300));
    x = 0;
    if (norm == 0)
      return 0;
    try
      {
        if (prm.solver == "gmres-amg" || !symmetric_matrix)
          {
            SolverGMRES<TrilinosWrappers::MPI::Vector> solver(control);
            solver.solve(matrix, x, b, *amg);
          }
        else
          {
            SolverCG<TrilinosWrappers::MPI::Vector> solver(control);
            solver.solve(matrix, x, b, *amg);
          }
      }
    catch (const SolverControl::NoConvergence &failure)
      {
        throw SolveFailure("continuum: the " + prm.solver +
                           " linear solve did not converge: " + std::to_string(failure.last_step) +
                           " iterations, residual " + SolveFailure::number(failure.last_residual) +
                           " > " + SolveFailure::number(control.tolerance()) +
                           " (Continuum/Linear solver/Maximum iterations, Relative tolerance, "
                           "or Solver = direct)");
      }
    return control.last_step();
  }
} // namespace cellmech::continuum
