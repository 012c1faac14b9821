# Continuum verification (issues 7, 16; the surface membrane). One test executable (deal.II compile time dominates); the
# parallel, transfer and coupling-window tests run once more under mpirun -np 2.
cellmech_add_gtest(test_continuum
  SOURCES test_continuum.cc test_continuum_coupling.cc test_continuum_membrane.cc mpi_main.cc
  LIBRARIES cellmech_continuum cellmech_analysis
  TIMEOUT 300)

find_program(CELLMECH_MPIEXEC NAMES mpiexec mpirun)
if(CELLMECH_MPIEXEC)
  add_test(NAME continuum.mpi2
    COMMAND ${CELLMECH_MPIEXEC} -np 2 --oversubscribe $<TARGET_FILE:test_continuum>
            --gtest_filter=ContinuumParallel.*:ContinuumTransfer.*:ContinuumCoupling.*)
  set_tests_properties(continuum.mpi2 PROPERTIES
    LABELS unit TIMEOUT 300
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
endif()

# The calibrated bulk of docs/bulk.md: the committed fragments cases/common/calibrated_bulk.prm and
# calibrated_bulk_coupled.prm are the Prony fits of their data, the coupled cases default to the
# second, and the finite-element solid with either reproduces the data's G', G''.
cellmech_add_gtest(test_calibrated_bulk
  SOURCES test_calibrated_bulk.cc mpi_main.cc
  LIBRARIES cellmech_coupled_case cellmech_cases_common cellmech_continuum cellmech_analysis
  TIMEOUT 300)
target_compile_definitions(test_calibrated_bulk PRIVATE CELLMECH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
