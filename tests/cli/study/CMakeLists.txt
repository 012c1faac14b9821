# `cellmech study`, run through cellmech_test_driver (the program with only the test-only
# cli_probe case): a tiny study end to end (pareto.csv by hand, a re-run reusing every run), and
# bad study files.
set(files ${CMAKE_CURRENT_SOURCE_DIR}/files)
set(work ${CMAKE_CURRENT_BINARY_DIR}/work)

add_test(NAME cli.study.tiny
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_study.sh
          $<TARGET_FILE:cellmech_test_driver> ${files} ${work}/tiny)
set_tests_properties(cli.study.tiny PROPERTIES LABELS unit TIMEOUT 120)

function(cellmech_add_study_input_error_test name regex)
  add_test(NAME cli.study.input_error.${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/../expect_input_error.sh
            $<TARGET_FILE:cellmech_test_driver> ${work}/input_error.${name} "${regex}" ${ARGN})
  set_tests_properties(cli.study.input_error.${name} PROPERTIES LABELS unit TIMEOUT 60)
endfunction()

set(error "^cellmech: error: ")
cellmech_add_study_input_error_test(missing_file
  "${error}.*/no_such\\.study: cannot open sweep file$"
  study ${files}/no_such.study)
cellmech_add_study_input_error_test(no_error
  "${error}.*/no_error\\.study: no 'error RESULT = absolute\\|relative\\|standard errors' line$"
  study ${files}/no_error.study)
cellmech_add_study_input_error_test(not_a_variant
  "${error}.*/not_a_variant\\.study: reference: 'steps_30' is not a variant of the study \\(its variants: steps_10, steps_20\\)$"
  study ${files}/not_a_variant.study)
cellmech_add_study_input_error_test(bad_kind
  "${error}.*/bad_kind\\.study:4: error work_nN_um: expected 'absolute', 'relative', 'standard errors' or 'relative L2', got 'squared'$"
  study ${files}/bad_kind.study)
cellmech_add_study_input_error_test(bad_reference_run
  "${error}.*/bad_reference_run\\.study: run 'reference': --set: Probe/Steps: value '5000' does not match"
  study ${files}/bad_reference_run.study)
cellmech_add_study_input_error_test(missing_study_file
  "${error}study: missing the study file; try 'cellmech help'$"
  study --jobs 2)

# Limits scaled in the checked builds (cmake/CellMechTesting.cmake).
cellmech_scale_test_timeouts()
