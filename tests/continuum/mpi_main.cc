// gtest main for the continuum tests: deal.II's distributed triangulation needs MPI, and a test
// run under mpirun must initialise it once per process.
#include "continuum/mpi_environment.h"

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <optional>

int
main(int argc, char **argv)
{
  std::optional<dealii::Utilities::MPI::MPI_InitFinalize> mpi;
  {
    const cellmech::continuum::IgnoredByLeakCheck open_mpi_start_up;
    mpi.emplace(argc, argv, 1);
  }
  ::testing::InitGoogleTest(&argc, argv);
  // Only rank 0 prints gtest's report; every rank still runs every check.
  if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) != 0)
    delete ::testing::UnitTest::GetInstance()->listeners().Release(
        ::testing::UnitTest::GetInstance()->listeners().default_result_printer());
  const int result = RUN_ALL_TESTS();
  cellmech::continuum::check_leaks_before_mpi_finalize();
  return result;
}
