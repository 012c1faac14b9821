#pragma once
// The `cellmech` program does not initialise MPI (the particle cases do not need it); a continuum
// case calls this before it builds a distributed triangulation. Under mpirun it joins the job;
// alone it runs as a singleton. deal.II's MPI_InitFinalize also initialises p4est.

#include <cstddef>

namespace cellmech::continuum
{
  void
  ensure_mpi_initialized();

  /// Whether MPI is initialised in this process (by ensure_mpi_initialized or by a caller).
  bool
  mpi_initialized();

  /// Whether an MPI launcher (mpirun, mpiexec, srun) started this process, from the variables it
  /// sets: known before MPI is initialised, and without initialising it.
  bool
  launched_by_mpi();

  /// How many finite-element meshes this process has built (ViscoelasticSolid's make_grid).
  /// summary.json reports it with mpi_initialized(): a scene without a continuum shows that it
  /// paid for neither.
  std::size_t
  meshes_built();

  /// Counted by make_grid.
  void
  count_mesh_built();

  /// In a LeakSanitizer build, the leak check of the process, run now instead of at exit: before
  /// MPI_Finalize, while Open MPI's components are still loaded and what it keeps for the
  /// process is still reachable, so that a report names our code, not an unloaded library.
  /// Nothing in other builds. LeakSanitizer checks once: the exit-time check is then skipped.
  void
  check_leaks_before_mpi_finalize();

  /// While one exists, LeakSanitizer ignores what this thread allocates (nothing in other
  /// builds). Around MPI_Init: Open MPI opens every component there and closes those it does not
  /// select, so what they keep has no module left to name in a report.
  struct IgnoredByLeakCheck
  {
    IgnoredByLeakCheck();
    ~IgnoredByLeakCheck();
    IgnoredByLeakCheck(const IgnoredByLeakCheck &) = delete;
    IgnoredByLeakCheck &
    operator=(const IgnoredByLeakCheck &) = delete;
  };
} // namespace cellmech::continuum
