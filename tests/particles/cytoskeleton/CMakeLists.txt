# Tests of the cytoskeleton: bonded terms, Bell-Dembo kinetics, network generator, rheology
# pipeline.
set(cytoskeleton_test_definitions
  CELLMECH_TEST_REFERENCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/reference")

cellmech_add_gtest(test_cytoskeleton_terms
  SOURCES test_bonded_terms.cc test_weighted_terms.cc
  LIBRARIES cellmech_particles)
target_compile_definitions(test_cytoskeleton_terms PRIVATE ${cytoskeleton_test_definitions})

cellmech_add_gtest(test_cytoskeleton_kinetics
  SOURCES test_kinetics.cc
  LIBRARIES cellmech_particles)

cellmech_add_gtest(test_cytoskeleton_network
  SOURCES test_network.cc
  LIBRARIES cellmech_particles)

# The rheology pipeline of cases/cytoskeleton_rheology on known inputs (a DPD fluid, synthetic
# signals) and on a small network; about a minute on one core.
cellmech_add_gtest(test_cytoskeleton_rheology
  SOURCES test_rheology_pipeline.cc ${PROJECT_SOURCE_DIR}/cases/cytoskeleton_rheology/oscillatory_shear.cc
  LIBRARIES cellmech_particles cellmech_analysis cellmech_cases_common
  LABELS regression
  TIMEOUT 900)

# The diffusive polymerization phase on a small box: growth, percolation, capacity, threads,
# restart; about 20 s on one core.
cellmech_add_gtest(test_cytoskeleton_polymerization
  SOURCES test_polymerization.cc
  LIBRARIES cellmech_particles
  TIMEOUT 300)

# The seed ensemble behind the growth tests' thresholds: a bench (label bench), about five minutes
# on one core.
cellmech_add_gtest(bench_polymerization_ensemble
  SOURCES bench_polymerization_ensemble.cc
  LIBRARIES cellmech_particles
  LABELS bench
  TIMEOUT 3600)
