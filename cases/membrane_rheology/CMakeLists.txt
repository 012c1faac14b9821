# Particle-tracking rheology of the free membrane (paper §2.1.4, §3.1, Figure 1).
cellmech_add_case(membrane_rheology SOURCES membrane_rheology.cc)
target_compile_definitions(cellmech_case_membrane_rheology PRIVATE
  CELLMECH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A tiny scene (a 162-vertex sphere, a few thousand steps): well under a minute.
cellmech_add_regression(membrane_rheology_small
  SCENE membrane_rheology_small.prm
  REFERENCE membrane_rheology_small.json
  ARGS --threads 1)

# A stop request (the first broken bond, Rupture/Stop at rupture) ends the run with its reason in
# summary.json and the state saved (stop_state.h5).
add_test(NAME cases.membrane_rheology_stop_reason
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_stop_reason.sh $<TARGET_FILE:cellmech>
          ${CMAKE_CURRENT_SOURCE_DIR}/membrane_rheology_small.prm
          ${CMAKE_BINARY_DIR}/cases/membrane_rheology_stop_reason)
set_tests_properties(cases.membrane_rheology_stop_reason PROPERTIES LABELS unit TIMEOUT 120)
