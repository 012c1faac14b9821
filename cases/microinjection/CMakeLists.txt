# Microinjection of the whole pure-particle cell (paper sections 2.2.2, 3.4; Figures 5-7).
cellmech_add_case(microinjection SOURCES microinjection.cc)
target_compile_definitions(cellmech_case_microinjection PRIVATE CELLMECH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The whole pipeline on a small cell (aspiration, saved states, injection, strain, histogram);
# about 25 s on one core.
cellmech_add_regression(microinjection_small
  SCENE ${CMAKE_CURRENT_SOURCE_DIR}/microinjection_small.prm
  REFERENCE ${CMAKE_CURRENT_SOURCE_DIR}/microinjection_small_reference.json
  TIMEOUT 600)

# Figure 6 (less deformation at rupture at 5x injection speed than at 1x) is not reproduced: the
# small cell does not rupture within the travel, and compared at the end of the same travel the
# order depends on the measure (high_strain_fraction 0.72 at 5x vs 0.54 at 1x, tensile p95 0.095
# vs 0.30; docs/wholecell.md). check_speed_order.sh stays as the command that measures it; it is
# not a test while the model does not give the paper's result.
