# Command-line tests. They run `cellmech_test_driver`: the program's own main.cc and cli.cc linked
# with the test-only `cli_probe` case instead of the real ones, so that the command line, scene
# reading, result files and exit codes are tested independently of the physics.
add_executable(cellmech_test_driver ${PROJECT_SOURCE_DIR}/cases/main.cc probe_experiment.cc)
target_link_libraries(cellmech_test_driver PRIVATE cellmech_cases_common cellmech_warnings)

set(scenes ${CMAKE_CURRENT_SOURCE_DIR}/scenes)
set(work ${CMAKE_CURRENT_BINARY_DIR}/work)

# cellmech_add_input_error_test(<name> <regex> [TOUCH <file>...] ARGS <arguments...>)
# Bad input: exit code 2, one stderr line matching <regex>, nothing written.
function(cellmech_add_input_error_test name regex)
  cmake_parse_arguments(ARG "" "" "TOUCH;ARGS" ${ARGN})
  set(touch_options)
  foreach(file ${ARG_TOUCH})
    list(APPEND touch_options --touch ${file})
  endforeach()
  add_test(NAME cli.input_error.${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/expect_input_error.sh ${touch_options}
            $<TARGET_FILE:cellmech_test_driver> ${work}/input_error.${name} "${regex}" ${ARG_ARGS})
  set_tests_properties(cli.input_error.${name} PROPERTIES LABELS unit TIMEOUT 60)
endfunction()

set(error "^cellmech: error: ")

# The scene file itself.
cellmech_add_input_error_test(missing_file
  "${error}.*/scenes/no_such_scene\\.prm: cannot open scene file: no such file$"
  ARGS run ${scenes}/no_such_scene.prm)
cellmech_add_input_error_test(unknown_parameter
  "${error}.*/unknown_parameter\\.prm:4: Probe/Bogus: unknown parameter \\(Probe declares: "
  ARGS run ${scenes}/unknown_parameter.prm)
cellmech_add_input_error_test(unknown_subsection
  "${error}.*/unknown_subsection\\.prm:3: Probe/Unloading: unknown subsection"
  ARGS run ${scenes}/unknown_subsection.prm)
cellmech_add_input_error_test(out_of_range
  "${error}.*/out_of_range\\.prm:3: Probe/Steps: value '5000' does not match \\[Integer range 1\\.\\.\\.1000 \\(inclusive\\)\\]$"
  ARGS run ${scenes}/out_of_range.prm)
cellmech_add_input_error_test(wrong_type
  "${error}.*/wrong_type\\.prm:3: Probe/Radius: value 'two' does not match \\[Double "
  ARGS run ${scenes}/wrong_type.prm)
cellmech_add_input_error_test(bad_selection
  "${error}.*/bad_selection\\.prm:4: Probe/Loading/Mode: value 'square' does not match \\[Selection ramp\\|sine \\]$"
  ARGS run ${scenes}/bad_selection.prm)
cellmech_add_input_error_test(loop_value
  "${error}.*/loop_value\\.prm:3: Probe/Steps: value '\\{10,20\\}' does not match \\[Integer "
  ARGS run ${scenes}/loop_value.prm)
cellmech_add_input_error_test(malformed_line
  "${error}.*/malformed_line\\.prm:3: Probe: cannot parse 'Radius 2\\.5'"
  ARGS run ${scenes}/malformed_line.prm)
cellmech_add_input_error_test(set_without_equals
  "${error}.*/set_without_equals\\.prm:3: Probe: 'set Radius 2\\.5' needs the form 'set NAME = VALUE'$"
  ARGS run ${scenes}/set_without_equals.prm)
cellmech_add_input_error_test(unterminated_subsection
  "${error}.*/unterminated_subsection\\.prm:2: Probe: subsection is not closed by 'end'$"
  ARGS run ${scenes}/unterminated_subsection.prm)
cellmech_add_input_error_test(stray_end
  "${error}.*/stray_end\\.prm:5: 'end' without a matching 'subsection'$"
  ARGS run ${scenes}/stray_end.prm)
cellmech_add_input_error_test(missing_case
  "${error}.*/missing_case\\.prm: Case: missing: .*registered cases: cli_probe"
  ARGS run ${scenes}/missing_case.prm)
cellmech_add_input_error_test(unknown_case
  "${error}.*/unknown_case\\.prm:2: Case: unknown case 'cli_prob' \\(registered cases: cli_probe\\)$"
  ARGS run ${scenes}/unknown_case.prm)
cellmech_add_input_error_test(inconsistent_parameters
  "${error}.*/inconsistent\\.prm: Probe/Steps: a sine history needs at least 4 steps, got 2$"
  ARGS run ${scenes}/inconsistent.prm)
cellmech_add_input_error_test(json_unknown_parameter
  "${error}.*/unknown_parameter\\.json: Probe/Bogus: unknown parameter"
  ARGS run ${scenes}/unknown_parameter.json)
cellmech_add_input_error_test(json_out_of_range
  "${error}.*/out_of_range\\.json: Probe/Steps: value '0' does not match \\[Integer range 1\\.\\.\\.1000"
  ARGS run ${scenes}/out_of_range.json)
cellmech_add_input_error_test(json_malformed
  "${error}.*/malformed\\.json:3: malformed JSON: "
  ARGS run ${scenes}/malformed.json)
# Included fragments (`include FILE`): errors name the file and line they are in.
cellmech_add_input_error_test(include_missing
  "${error}.*/include_missing\\.prm:3: cannot open included file 'fragments/no_such_fragment\\.prm' \\(.*/scenes/fragments/no_such_fragment\\.prm\\): no such file$"
  ARGS run ${scenes}/include_missing.prm)
cellmech_add_input_error_test(include_bad_value
  "${error}.*/scenes/fragments/bad_value\\.prm:3: Probe/Steps: value '5000' does not match \\[Integer range 1\\.\\.\\.1000"
  ARGS run ${scenes}/include_bad_value.prm)
cellmech_add_input_error_test(include_unknown_parameter
  "${error}.*/scenes/fragments/unknown_parameter\\.prm:2: Probe/Bogus: unknown parameter \\(Probe declares: "
  ARGS run ${scenes}/include_unknown_parameter.prm)
cellmech_add_input_error_test(include_cycle
  "${error}.*/scenes/fragments/cycle\\.prm:2: include cycle: .*/include_cycle\\.prm includes .*/fragments/cycle\\.prm includes .*/scenes/include_cycle\\.prm$"
  ARGS run ${scenes}/include_cycle.prm)
cellmech_add_input_error_test(include_unclosed
  "${error}.*/scenes/fragments/unclosed\\.prm:1: Probe: subsection is not closed by 'end' in this included file$"
  ARGS run ${scenes}/include_unclosed.prm)
cellmech_add_input_error_test(include_no_name
  "${error}.*/include_no_name\\.prm:2: 'include' needs a file name$"
  ARGS run ${scenes}/include_no_name.prm)
cellmech_add_input_error_test(params_bad_scene
  "${error}.*/unknown_parameter\\.prm:4: Probe/Bogus: unknown parameter"
  ARGS params ${scenes}/unknown_parameter.prm)

# Inputs the scene fuzzer once found faults with (tests/fuzz/corpus/, docs/reliability.md): each
# was an internal error (exit 1) and is now bad input.
set(corpus ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus)
cellmech_add_input_error_test(fuzz_not_utf8
  "${error}.*/corpus/not_utf8\\.prm:3: not UTF-8 text \\(byte 0x8C\\) at column 12$"
  ARGS run ${corpus}/not_utf8.prm)
cellmech_add_input_error_test(fuzz_underflow_in_units
  "${error}.*/corpus/underflow_in_units\\.prm:9: Units/Time: '1e-9999' is outside the range of a double \\(magnitudes from 2\\.2e-308 to 1\\.8e308, or 0\\)$"
  ARGS run ${corpus}/underflow_in_units.prm)
cellmech_add_input_error_test(fuzz_underflow_in_a_sweep
  "${error}.*/corpus/underflow_in_a_sweep\\.sweep: run 'radius_1__amplitude_1e-320': --set: Probe/Loading/Amplitude: '1e-320' is outside the range of a double"
  ARGS sweep ${corpus}/underflow_in_a_sweep.sweep)

# The scene-wide `Units` block: a bad mapping, a non-positive custom value, a value a named mapping
# derives otherwise.
cellmech_add_input_error_test(units_bad_mapping
  "${error}--set: Units/Mapping: value 'lj' does not match \\[Selection mechanical\\|thermal\\|custom \\]$"
  ARGS run ${scenes}/good.prm --set Units/Mapping=lj)
cellmech_add_input_error_test(units_bad_mapping_in_file
  "${error}.*/units_bad_mapping\\.prm:5: Units/Mapping: value 'lj' does not match \\[Selection mechanical\\|thermal\\|custom \\]$"
  ARGS run ${scenes}/units_bad_mapping.prm)
cellmech_add_input_error_test(units_custom_zero
  "${error}.*/units_custom_zero\\.prm:6: Units/Length: must be positive and finite with Mapping = custom, got 0 m$"
  ARGS run ${scenes}/units_custom_zero.prm)
cellmech_add_input_error_test(units_custom_zero_set
  "${error}--set: Units/Energy: must be positive and finite with Mapping = custom, got 0 J$"
  ARGS run ${scenes}/good.prm --set Units/Mapping=custom --set Units/Energy=0)
cellmech_add_input_error_test(units_negative
  "${error}--set: Units/Time: value '-1' does not match \\[Double 0\\.\\.\\.MAX_DOUBLE \\(inclusive\\)\\]$"
  ARGS run ${scenes}/good.prm --set Units/Mapping=custom --set Units/Time=-1)
cellmech_add_input_error_test(units_conflict
  "${error}.*/units_conflict\\.prm:6: Units/Length: 2e-06 m is not what Mapping = thermal derives \\(5\\.98[0-9]*e-08 m\\); the three base units are read only with Mapping = custom$"
  ARGS run ${scenes}/units_conflict.prm)
cellmech_add_input_error_test(units_conflict_set
  "${error}--set: Units/Length: 1e-06 m is not what Mapping = thermal derives \\(5\\.98[0-9]*e-08 m\\); the three base units are read only with Mapping = custom$"
  ARGS run ${scenes}/good.prm --set Units/Mapping=thermal --set Units/Length=1e-6)
cellmech_add_input_error_test(units_params_custom_zero
  "${error}.*/units_custom_zero\\.prm:6: Units/Length: must be positive"
  ARGS params ${scenes}/units_custom_zero.prm)

# The command line.
cellmech_add_input_error_test(unknown_command
  "${error}unknown command 'frobnicate'; try 'cellmech help'$"
  ARGS frobnicate)
cellmech_add_input_error_test(no_command
  "${error}missing command; try 'cellmech help'$"
  ARGS)
cellmech_add_input_error_test(unknown_top_level_option
  "${error}unknown option '--frobnicate'"
  ARGS --frobnicate)
cellmech_add_input_error_test(unknown_run_option
  "${error}run: unknown option '--frobnicate'"
  ARGS run ${scenes}/good.prm --frobnicate)
cellmech_add_input_error_test(missing_scene
  "${error}run: missing the scene file"
  ARGS run --quiet)
cellmech_add_input_error_test(two_scenes
  "${error}run: unexpected argument '.*good\\.json'"
  ARGS run ${scenes}/good.prm ${scenes}/good.json)
cellmech_add_input_error_test(option_without_value
  "${error}--output: expects a value"
  ARGS run ${scenes}/good.prm --output)
cellmech_add_input_error_test(set_without_equals_sign
  "${error}--set 'Probe/Radius': expected 'Section/Subsection/Name=value'$"
  ARGS run ${scenes}/good.prm --set Probe/Radius)
cellmech_add_input_error_test(set_empty_name
  "${error}--set '=3': expected 'Section/Subsection/Name=value'$"
  ARGS run ${scenes}/good.prm --set =3)
cellmech_add_input_error_test(set_unknown_parameter
  "${error}--set: Probe/Bogus: unknown parameter"
  ARGS run ${scenes}/good.prm --set Probe/Bogus=1)
cellmech_add_input_error_test(set_unknown_subsection
  "${error}--set: Nope/Radius: unknown parameter \\(there is no subsection Nope\\)$"
  ARGS run ${scenes}/good.prm --set Nope/Radius=1)
cellmech_add_input_error_test(set_subsection
  "${error}--set: Probe: is a subsection, not a parameter$"
  ARGS run ${scenes}/good.prm --set Probe=1)
cellmech_add_input_error_test(set_out_of_range
  "${error}--set: Probe/Steps: value '0' does not match \\[Integer range 1\\.\\.\\.1000"
  ARGS run ${scenes}/good.prm --set Probe/Steps=0)
cellmech_add_input_error_test(set_unknown_case
  "${error}--set: Case: unknown case 'nope'"
  ARGS run ${scenes}/good.prm --set Case=nope)
cellmech_add_input_error_test(bad_thread_count
  "${error}--threads: expects a positive integer, got '0'$"
  ARGS run ${scenes}/good.prm --threads 0)

# `cellmech calibrate`: bad data and options (calibrate/ holds the files).
set(calibrate_data ${CMAKE_CURRENT_SOURCE_DIR}/calibrate)
cellmech_add_input_error_test(calibrate_missing_file
  "${error}.*/calibrate/no_such\\.csv: cannot open: no such file$"
  ARGS calibrate ${calibrate_data}/no_such.csv)
cellmech_add_input_error_test(calibrate_empty_file
  "${error}.*/calibrate/empty\\.csv: no header line \\(expected frequency_Hz, G_storage_Pa, G_loss_Pa\\)$"
  ARGS calibrate ${calibrate_data}/empty.csv)
cellmech_add_input_error_test(calibrate_malformed_row
  "${error}.*/calibrate/malformed_row\\.csv:3: 2 fields, the header \\(line 1\\) has 3$"
  ARGS calibrate ${calibrate_data}/malformed_row.csv)
cellmech_add_input_error_test(calibrate_not_a_number
  "${error}.*/calibrate/not_a_number\\.csv:3: G_storage_Pa: 'abc' is not a finite number$"
  ARGS calibrate ${calibrate_data}/not_a_number.csv)
cellmech_add_input_error_test(calibrate_negative_modulus
  "${error}.*/calibrate/negative_modulus\\.csv:3: G_storage_Pa: negative modulus -60 \\(a Prony series has G' >= 0 and G'' >= 0 at every frequency\\)$"
  ARGS calibrate ${calibrate_data}/negative_modulus.csv)
cellmech_add_input_error_test(calibrate_zero_frequency
  "${error}.*/calibrate/zero_frequency\\.csv:3: frequency_Hz: the frequency must be positive, got 0$"
  ARGS calibrate ${calibrate_data}/zero_frequency.csv)
cellmech_add_input_error_test(calibrate_too_few_points
  "${error}.*/calibrate/too_few_points\\.csv: 2 data rows, a fit needs 3 at least$"
  ARGS calibrate ${calibrate_data}/too_few_points.csv)
cellmech_add_input_error_test(calibrate_missing_column
  "${error}.*/calibrate/missing_column\\.csv:2: no column 'G_storage_Pa' in the header \\(expected frequency_Hz, G_storage_Pa, G_loss_Pa; the header names frequency_Hz, G_storage, G_loss_Pa\\)$"
  ARGS calibrate ${calibrate_data}/missing_column.csv)
cellmech_add_input_error_test(calibrate_unfinished_run
  "${error}.*/calibrate/unfinished_run: no summary\\.json: the run did not finish$"
  ARGS calibrate ${calibrate_data}/unfinished_run)
cellmech_add_input_error_test(calibrate_not_a_run
  "${error}.*/scenes: not the output folder of a cytoskeleton_rheology run: no moduli\\.csv$"
  ARGS calibrate ${scenes})
cellmech_add_input_error_test(calibrate_no_output_folder
  "${error}no_such_folder/bulk\\.prm: cannot write: no folder no_such_folder$"
  ARGS calibrate ${calibrate_data}/good.csv --output no_such_folder/bulk.prm)
cellmech_add_input_error_test(calibrate_bad_branches
  "${error}--branches-per-decade: expects a number in \\(0, 20\\], got 0$"
  ARGS calibrate ${calibrate_data}/good.csv --branches-per-decade 0)
cellmech_add_input_error_test(calibrate_bad_poisson_ratio
  "${error}--poisson-ratio: expects a number in \\(-1, 0\\.5\\), got 0\\.5$"
  ARGS calibrate ${calibrate_data}/good.csv --poisson-ratio 0.5)
cellmech_add_input_error_test(calibrate_bad_long_term_modulus
  "${error}--long-term-modulus: expects 'lowest' or 'fit', got 'low'$"
  ARGS calibrate ${calibrate_data}/good.csv --long-term-modulus low)
cellmech_add_input_error_test(calibrate_bad_min_relaxation_time
  "${error}--min-relaxation-time: expects a positive time in simulation units, got 0$"
  ARGS calibrate ${calibrate_data}/good.csv --min-relaxation-time 0)
cellmech_add_input_error_test(calibrate_no_input
  "${error}calibrate: missing the input \\(a CSV file or a cytoskeleton_rheology results folder\\)"
  ARGS calibrate --poisson-ratio 0.3)
cellmech_add_input_error_test(calibrate_units_of_a_bad_scene
  "${error}.*/units_custom_zero\\.prm:6: Units/Length: must be positive and finite with Mapping = custom, got 0 m$"
  ARGS calibrate ${calibrate_data}/good.csv --units ${scenes}/units_custom_zero.prm)

# Successful calibrations: the fragment, its report, and a scene that includes it (through the
# real `cellmech`, whose continuum and whole-cell cases declare Continuum/Material and Units).
foreach(scenario si_csv rheology_run included_by_a_scene units_of_a_scene)
  add_test(NAME cli.calibrate.${scenario}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_calibrate.sh ${scenario}
            $<TARGET_FILE:cellmech> ${calibrate_data} ${PROJECT_SOURCE_DIR} ${work}/calibrate.${scenario})
  set_tests_properties(cli.calibrate.${scenario} PROPERTIES LABELS unit TIMEOUT 60)
endforeach()

# The output folder: a plain file where the folder (or one of its parents) should be. A
# permission-based test would pass for root, who may write anywhere.
cellmech_add_input_error_test(output_is_a_file
  "${error}blocker: cannot create output folder: "
  TOUCH blocker
  ARGS run ${scenes}/good.prm --output blocker)
cellmech_add_input_error_test(output_below_a_file
  "${error}blocker/results: cannot create output folder: "
  TOUCH blocker
  ARGS run ${scenes}/good.prm --output blocker/results)

# Successful runs and the files they leave.
foreach(scenario set_override summary_contents default_output_folder quiet json_scene run_failure
                 params_all params_scene units_default units_thermal units_custom params_units include)
  add_test(NAME cli.run.${scenario}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_run.sh ${scenario}
            $<TARGET_FILE:cellmech_test_driver> ${scenes} ${work}/run.${scenario})
  set_tests_properties(cli.run.${scenario} PROPERTIES LABELS unit TIMEOUT 60)
endforeach()

# Faults during a run (docs/reliability.md): a full disk (a file-size limit, and a real tmpfs where
# a mount namespace can be made), the output folder removed, an HDF5 file that cannot be written,
# an unstable time step, a finite-element solve that does not converge: exit 3, one line, nothing
# half-written, no NaN in any result file.
foreach(scenario disk_full_limit disk_full_tmpfs folder_removed)
  add_test(NAME cli.fault.${scenario}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_faults.sh ${scenario}
            $<TARGET_FILE:cellmech_test_driver> ${scenes} ${work}/fault.${scenario})
  set_tests_properties(cli.fault.${scenario} PROPERTIES LABELS unit TIMEOUT 60 SKIP_RETURN_CODE 77)
endforeach()
foreach(fault hdf5_limit:tests/regression/dpd_fluid_small.prm
              unstable_step:tests/regression/dpd_fluid_small.prm
              fe_no_convergence:cases/continuum_indentation/continuum_indentation.prm)
  string(REPLACE ":" ";" fault ${fault})
  list(GET fault 0 scenario)
  list(GET fault 1 scene)
  add_test(NAME cli.fault.${scenario}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_faults.sh ${scenario}
            $<TARGET_FILE:cellmech> ${scenes} ${work}/fault.${scenario} ${PROJECT_SOURCE_DIR}/${scene})
  set_tests_properties(cli.fault.${scenario} PROPERTIES LABELS unit TIMEOUT 120)
endforeach()

add_test(NAME cli.version COMMAND cellmech_test_driver --version)
set_tests_properties(cli.version PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "^cellmech [0-9]+\\.[0-9]+\\.[0-9]+ \\(git ([0-9a-f]+|unknown)\\)")
add_test(NAME cli.help COMMAND cellmech_test_driver help)
set_tests_properties(cli.help PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION "Usage:.*cellmech run SCENE")
# The real program, with the real cases linked in, starts and knows its version.
add_test(NAME cli.cellmech_version COMMAND cellmech --version)
set_tests_properties(cli.cellmech_version PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "^cellmech [0-9]+\\.[0-9]+\\.[0-9]+ \\(git ([0-9a-f]+|unknown)\\)")

# Bad dpd_fluid scenes, run through the real `cellmech` with the case linked in: the checks of the
# case's own parse_parameters, reported on one line with the parameter's path.
set(dpd_scene ${PROJECT_SOURCE_DIR}/tests/regression/dpd_fluid_small.prm)
function(cellmech_add_dpd_fluid_input_error_test name regex)
  add_test(NAME cli.input_error.dpd_fluid_${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/expect_input_error.sh
            $<TARGET_FILE:cellmech> ${work}/input_error.dpd_fluid_${name} "${regex}"
            run ${dpd_scene} ${ARGN})
  set_tests_properties(cli.input_error.dpd_fluid_${name} PROPERTIES LABELS unit TIMEOUT 60)
endfunction()
cellmech_add_dpd_fluid_input_error_test(box_too_small
  "${error}.*/dpd_fluid_small\\.prm: DPD fluid/Box size: every edge must be at least two cutoffs plus skins \\(2\\.6[0-9]*\\), got 2(\\.0*)?$"
  --set "DPD fluid/Box size=2,2,2")
cellmech_add_dpd_fluid_input_error_test(unknown_species
  "${error}.*/dpd_fluid_small\\.prm: Pair DPD/Interactions: unknown species 'water' in 'fluid-water: 25/4\\.5/1'$"
  --set "Pair DPD/Interactions=fluid-water: 25/4.5/1")
cellmech_add_dpd_fluid_input_error_test(malformed_interaction
  "${error}.*/dpd_fluid_small\\.prm: Pair DPD/Interactions: fluid-fluid: expected 'a/gamma/rc' or 'none', got '25/4\\.5'$"
  --set "Pair DPD/Interactions=fluid-fluid: 25/4.5")
cellmech_add_dpd_fluid_input_error_test(more_blocks_than_samples
  "${error}.*/dpd_fluid_small\\.prm: DPD fluid/Blocks: fewer samples \\(500\\) than blocks \\(1000\\)$"
  --set "DPD fluid/Blocks=1000")
# An instruction set the CPU or the build lacks, forced through the environment.
cellmech_add_dpd_fluid_input_error_test(unknown_simd_target
  "${error}CELLMECH_SIMD_TARGET: SIMD target 'avx9' is not available on this CPU and build \\(available: [a-z0-9_, ]*scalar; aliases: avx512, scalar, best\\)$")
set_tests_properties(cli.input_error.dpd_fluid_unknown_simd_target PROPERTIES
  ENVIRONMENT CELLMECH_SIMD_TARGET=avx9)

# Every real case has the Units block: a bad mapping or a zero custom length in each case's scene
# is bad input (exit 2, one line), and `cellmech params` lists Units/Mapping for every case.
add_test(NAME cli.units_every_case
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_units_every_case.sh $<TARGET_FILE:cellmech>
          ${work}/units_every_case
          ${PROJECT_SOURCE_DIR}/cases/indentation/indentation_small.prm
          ${PROJECT_SOURCE_DIR}/cases/microinjection/microinjection_small.prm
          ${PROJECT_SOURCE_DIR}/cases/membrane_rheology/membrane_rheology_small.prm
          ${PROJECT_SOURCE_DIR}/cases/cytoskeleton_rheology/tiny.prm
          ${PROJECT_SOURCE_DIR}/cases/continuum_indentation/continuum_indentation.prm
          ${PROJECT_SOURCE_DIR}/cases/continuum_aspiration/continuum_aspiration.prm
          ${dpd_scene})
set_tests_properties(cli.units_every_case PROPERTIES LABELS unit TIMEOUT 120)
add_subdirectory(study)
add_subdirectory(sweep)

# A continuum case under mpirun -np 2: one set of files, written by rank 0 (cases/common/result_sink.h,
# writes_output()).
find_program(CELLMECH_CLI_MPIEXEC NAMES mpiexec mpirun)
if(CELLMECH_CLI_MPIEXEC)
  add_test(NAME cli.continuum_mpi2_writes_once
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_mpi_output.sh ${CELLMECH_CLI_MPIEXEC}
            $<TARGET_FILE:cellmech> ${PROJECT_SOURCE_DIR}/cases/continuum_aspiration/continuum_aspiration.prm
            ${work}/continuum_mpi2)
  set_tests_properties(cli.continuum_mpi2_writes_once PROPERTIES
    LABELS regression TIMEOUT 300
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
endif()

# Limits scaled in the checked builds (cmake/CellMechTesting.cmake).
cellmech_scale_test_timeouts()
