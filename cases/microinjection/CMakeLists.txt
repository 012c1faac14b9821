# Microinjection of the whole pure-particle cell (paper sections 2.2.2, 3.4; Figures 5-7).
cellmech_add_case(microinjection SOURCES microinjection.cc LIBRARIES cellmech_coupled_case)
target_compile_definitions(cellmech_case_microinjection PRIVATE CELLMECH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The whole pipeline on a small cell (aspiration, saved states, injection, strain, histogram);
# about 25 s on one core.
cellmech_add_regression(microinjection_small
  SCENE ${CMAKE_CURRENT_SOURCE_DIR}/microinjection_small.prm
  REFERENCE ${CMAKE_CURRENT_SOURCE_DIR}/microinjection_small_reference.json
  TIMEOUT 600)

# Figure 6: less deformation at rupture at 5x injection speed than at 1x (high_strain_fraction at
# the puncture, default cell, speeds 0.1 and 0.5; 0.27-0.35 vs 0.21-0.29 over seeds 1-4,
# docs/wholecell.md). Two default-cell runs, 3-5 minutes on one core: scheduled first.
add_test(NAME regression.microinjection_speed_order
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_speed_order.sh $<TARGET_FILE:cellmech>
          ${CMAKE_CURRENT_SOURCE_DIR}/microinjection.prm ${CMAKE_BINARY_DIR}/regression/microinjection_speed 0.1)
set_tests_properties(regression.microinjection_speed_order PROPERTIES LABELS regression TIMEOUT 1500 COST 1000)

# The coupled pipeline (Model = coupled) end to end on the small cell: the ball held by the holding
# pipette's contact and suction, the patch injected, strain of the patch's network, the coupled
# keys. Counts exact; statistics within about twice the scatter of seeds 5, 6, 7 (rupture depth
# 1.59 / 1.82 / 1.43 um, strain_mean -0.13 / -0.27 / -0.08). 32 s alone on one core.
cellmech_add_regression(microinjection_coupled_small
  SCENE ${CMAKE_CURRENT_SOURCE_DIR}/microinjection_coupled_small.prm
  REFERENCE ${CMAKE_CURRENT_SOURCE_DIR}/microinjection_coupled_small_reference.json
  ARGS --threads 1
  TIMEOUT 600)
# Its <instant>_coupled.xdmf files show the ball's mesh and the particles of one instant together.
set_tests_properties(regression.microinjection_coupled_small PROPERTIES
  FIXTURES_SETUP microinjection_coupled_small_run)
add_test(NAME regression.microinjection_coupled_small_xdmf
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/coupling/check_coupled_xdmf.py
          ${CMAKE_BINARY_DIR}/regression/microinjection_coupled_small aspirated rupture)
set_tests_properties(regression.microinjection_coupled_small_xdmf PROPERTIES
  LABELS regression TIMEOUT 60 FIXTURES_REQUIRED microinjection_coupled_small_run)
