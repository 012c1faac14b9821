#include "continuum/mpi_environment.h"

#include <deal.II/base/mpi.h>

#include <atomic>
#include <cstdlib>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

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
    {
      const IgnoredByLeakCheck open_mpi_start_up;
      new dealii::Utilities::MPI::MPI_InitFinalize(argc, argv, 1);
    }
    std::atexit([] {
      check_leaks_before_mpi_finalize();
      int finalized = 0;
      MPI_Finalized(&finalized);
      if (!finalized)
        MPI_Finalize();
    });
  }

  namespace
  {
    std::atomic<std::size_t> mesh_count{0};
  }

  bool
  launched_by_mpi()
  {
    for (const char *name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
      if (std::getenv(name) != nullptr)
        return true;
    return false;
  }

  bool
  mpi_initialized()
  {
    int initialized = 0;
    MPI_Initialized(&initialized);
    return initialized != 0;
  }

  std::size_t
  meshes_built()
  {
    return mesh_count.load();
  }

  void
  count_mesh_built()
  {
    ++mesh_count;
  }

  IgnoredByLeakCheck::IgnoredByLeakCheck()
  {
#if defined(__SANITIZE_ADDRESS__)
    __lsan_disable();
#endif
  }

  IgnoredByLeakCheck::~IgnoredByLeakCheck()
  {
#if defined(__SANITIZE_ADDRESS__)
    __lsan_enable();
#endif
  }

  void
  check_leaks_before_mpi_finalize()
  {
#if defined(__SANITIZE_ADDRESS__)
    __lsan_do_leak_check();
#endif
  }
} // namespace cellmech::continuum
