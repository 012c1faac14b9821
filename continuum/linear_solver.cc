#include "continuum/linear_solver.h"

#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_gmres.h>

#include <Teuchos_ParameterList.hpp>

#include <algorithm>

namespace cellmech::continuum
{
  using namespace dealii;

  LinearSolver::LinearSolver(const LinearSolverParameters &parameters, const unsigned int p)
      : prm(parameters)
      , degree(p)
  {
  }

  void
  LinearSolver::initialize(const TrilinosWrappers::SparseMatrix &matrix,
                           const Epetra_MultiVector             &null_space)
  {
    ++n_setups;
    if (prm.solver == "direct")
      {
        direct = std::make_unique<TrilinosWrappers::SolverDirect>(direct_control);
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
    if (prm.solver == "gmres-amg")
      {
        SolverGMRES<TrilinosWrappers::MPI::Vector> solver(control);
        solver.solve(matrix, x, b, *amg);
      }
    else
      {
        SolverCG<TrilinosWrappers::MPI::Vector> solver(control);
        solver.solve(matrix, x, b, *amg);
      }
    return control.last_step();
  }
} // namespace cellmech::continuum
