#include "continuum/mpi_environment.h"

#include <deal.II/base/mpi.h>

#include <cstdlib>

namespace cellmech::continuum
{
  void
  ensure_mpi_initialized()
  {
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (initialized)
      return;
    // deal.II's MPI_InitFinalize (p4est, Zoltan set-up) is created once and never destroyed: as
    // a static object its destructor ran at exit after the vector-memory pools of deal.II (static
    // objects created later, during the run, so destroyed earlier) and released their memory
    // once more (a segmentation fault after every continuum case). MPI itself is finalised by
    // an exit handler registered here, before any of those pools exist, so it runs after them.
    static int    argc = 0;
    static char **argv = nullptr;
    new dealii::Utilities::MPI::MPI_InitFinalize(argc, argv, 1);
    std::atexit([] {
      int finalized = 0;
      MPI_Finalized(&finalized);
      if (!finalized)
        MPI_Finalize();
    });
  }
} // namespace cellmech::continuum
