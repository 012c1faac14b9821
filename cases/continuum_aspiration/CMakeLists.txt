# Continuum-only aspiration (issue 7): the finite-element viscoelastic solid with a rigid obstacle.
cellmech_add_case(continuum_aspiration SOURCES continuum_aspiration.cc LIBRARIES cellmech_continuum cellmech_continuum_case_setup)
target_compile_definitions(cellmech_case_continuum_aspiration PRIVATE CELLMECH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The standard linear solid's creep into the pipette against the analytic creep compliance
# (creep.prm): creep_shape_error 0.018, the floor of nu = 0.49 (1.1e-2 at 0.499; IDA's tolerance
# changes it by less than 1e-5, docs/accuracy.md). Deterministic; about 12 s.
cellmech_add_regression(continuum_aspiration_creep
  SCENE ${CMAKE_CURRENT_SOURCE_DIR}/creep.prm
  REFERENCE ${CMAKE_CURRENT_SOURCE_DIR}/creep_reference.json
  ARGS --threads 1
  TIMEOUT 300)
