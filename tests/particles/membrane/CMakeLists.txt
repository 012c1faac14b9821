# Tests of the membrane: force-style checks of every term, moduli and bending energies, rupture,
# and a short thermal sphere (label regression).
set(membrane_test_definitions
  CELLMECH_TEST_REFERENCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/reference")

cellmech_add_gtest(test_membrane_terms
  SOURCES test_membrane_terms.cc test_weighted_terms.cc
  LIBRARIES cellmech_particles)
target_compile_definitions(test_membrane_terms PRIVATE ${membrane_test_definitions})

cellmech_add_gtest(test_membrane_mechanics
  SOURCES test_membrane_mechanics.cc
  LIBRARIES cellmech_particles)

# A short thermal run (a few thousand steps of a 500-vertex sphere).
cellmech_add_gtest(test_membrane_thermal
  SOURCES test_membrane_thermal.cc
  LIBRARIES cellmech_particles
  LABELS regression
  TIMEOUT 600)
