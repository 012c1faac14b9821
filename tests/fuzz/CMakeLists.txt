# The scene and sweep readers under seeded mutation (scene_fuzz.cc, docs/reliability.md): every
# mutant of the seeds ends with exit 0 or exit 2 and one line, within the per-input time limit,
# and a rejected one leaves no output folder. The `unit` test runs a fixed seed for at most about a
# minute; the long run of docs/reliability.md is the same executable with more inputs.
get_property(case_targets GLOBAL PROPERTY CELLMECH_CASE_TARGETS)
add_executable(cellmech_scene_fuzz scene_fuzz.cc ${PROJECT_SOURCE_DIR}/tests/cli/probe_experiment.cc)
target_link_libraries(cellmech_scene_fuzz PRIVATE cellmech_cases_common ${case_targets} cellmech_warnings)

# Seeds: the CLI tests' scenes and sweep files (the cli_probe case), one small scene of every real
# case, and corpus/ (inputs the fuzzer once found a fault with, kept as regression inputs).
set(CELLMECH_FUZZ_SEEDS
  ${PROJECT_SOURCE_DIR}/tests/cli/scenes
  ${PROJECT_SOURCE_DIR}/tests/cli/sweep/files
  ${PROJECT_SOURCE_DIR}/tests/regression/dpd_fluid_small.prm
  ${PROJECT_SOURCE_DIR}/cases/indentation/indentation_small.prm
  ${PROJECT_SOURCE_DIR}/cases/indentation/indentation_coupled_small.prm
  ${PROJECT_SOURCE_DIR}/cases/microinjection/microinjection_small.prm
  ${PROJECT_SOURCE_DIR}/cases/membrane_rheology/membrane_rheology_small.json
  ${PROJECT_SOURCE_DIR}/cases/cytoskeleton_rheology/tiny.prm
  ${PROJECT_SOURCE_DIR}/cases/continuum_indentation/continuum_indentation.prm
  ${PROJECT_SOURCE_DIR}/cases/continuum_aspiration/continuum_aspiration.prm
  ${PROJECT_SOURCE_DIR}/cases/common/calibrated_bulk.prm
  ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(CELLMECH_FUZZ_SEEDS ${CELLMECH_FUZZ_SEEDS} PARENT_SCOPE)

add_test(NAME fuzz.scene_readers
  COMMAND cellmech_scene_fuzz --work ${CMAKE_CURRENT_BINARY_DIR}/work --seed 1 --inputs 3000
          --max-seconds 60 --input-time-limit 10 --program-every 40 ${CELLMECH_FUZZ_SEEDS})
set_tests_properties(fuzz.scene_readers PROPERTIES LABELS unit TIMEOUT 180)

# The long run of docs/reliability.md (label `fuzz`, in neither `make test` nor CI): other seeds of
# the mutator, 12,000 inputs, every 25th rejected one also through the whole program. `make fuzz`
# runs it in the sanitizer build.
add_test(NAME fuzz.scene_readers_long
  COMMAND cellmech_scene_fuzz --work ${CMAKE_CURRENT_BINARY_DIR}/work_long --seed 20 --inputs 12000
          --input-time-limit 10 --program-every 25 ${CELLMECH_FUZZ_SEEDS})
set_tests_properties(fuzz.scene_readers_long PROPERTIES LABELS fuzz TIMEOUT 7200)

# Limits scaled in the checked builds (cmake/CellMechTesting.cmake).
cellmech_scale_test_timeouts()
