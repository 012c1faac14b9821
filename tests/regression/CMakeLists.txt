# Regression tests (label `regression`): a scene and a reference summary, compared with per-key
# tolerances. The cli_probe regression exercises the harness itself; each case adds its own with
# cellmech_add_regression() next to its scene.
cellmech_add_regression(cli_probe
  SCENE ${PROJECT_SOURCE_DIR}/tests/cli/scenes/good.prm
  REFERENCE cli_probe.json
  EXECUTABLE cellmech_test_driver
  ARGS --set Probe/Steps=40)

add_test(NAME regression_harness.compare_summary
  COMMAND /usr/bin/python3 -m unittest -v test_compare_summary
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(regression_harness.compare_summary PROPERTIES LABELS unit TIMEOUT 60
  ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)

# The dpd_fluid case: a 648-particle Groot-Warren fluid, short equilibrium and shear runs (a few
# seconds). Tolerances admit the statistical scatter between the AVX-512 and the portable kernel.
cellmech_add_regression(dpd_fluid_small
  SCENE dpd_fluid_small.prm
  REFERENCE dpd_fluid_small.json
  ARGS --threads 1
  TIMEOUT 300)
