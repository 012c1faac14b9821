# `cellmech sweep`, run through cellmech_test_driver (the program with only the test-only
# cli_probe case), so that running, failing, skipping and gathering are tested without physics.
set(files ${CMAKE_CURRENT_SOURCE_DIR}/files)
set(work ${CMAKE_CURRENT_BINARY_DIR}/work)

foreach(scenario product zip failure_and_rerun resume)
  add_test(NAME cli.sweep.${scenario}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_sweep.sh ${scenario}
            $<TARGET_FILE:cellmech_test_driver> ${files} ${work}/${scenario})
  set_tests_properties(cli.sweep.${scenario} PROPERTIES LABELS unit TIMEOUT 120)
endforeach()

# Bad sweep files and options: exit 2, one stderr line matching <regex>, nothing written (the
# checks of ../expect_input_error.sh).
function(cellmech_add_sweep_input_error_test name regex)
  add_test(NAME cli.sweep.input_error.${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/../expect_input_error.sh
            $<TARGET_FILE:cellmech_test_driver> ${work}/input_error.${name} "${regex}" ${ARGN})
  set_tests_properties(cli.sweep.input_error.${name} PROPERTIES LABELS unit TIMEOUT 60)
endfunction()

set(error "^cellmech: error: ")
cellmech_add_sweep_input_error_test(missing_file
  "${error}.*/no_such\\.sweep: cannot open sweep file$"
  sweep ${files}/no_such.sweep)
cellmech_add_sweep_input_error_test(unknown_keyword
  "${error}.*/unknown_keyword\\.sweep:3: unknown keyword 'repeat' \\(known: "
  sweep ${files}/unknown_keyword.sweep)
cellmech_add_sweep_input_error_test(no_scene
  "${error}.*/no_scene\\.sweep: no 'scene = FILE' line$"
  sweep ${files}/no_scene.sweep)
cellmech_add_sweep_input_error_test(no_vary
  "${error}.*/no_vary\\.sweep: no 'vary Section/Name = a \\| b \\| \\.\\.\\.' line$"
  sweep ${files}/no_vary.sweep)
cellmech_add_sweep_input_error_test(bad_combine
  "${error}.*/bad_combine\\.sweep:2: combine: expected 'product' or 'zip', got 'cartesian'$"
  sweep ${files}/bad_combine.sweep)
cellmech_add_sweep_input_error_test(zip_unequal
  "${error}.*/zip_unequal\\.sweep:4: combine = zip needs lists of equal length: Probe/Loading/Amplitude has 3 values, Probe/Radius has 2$"
  sweep ${files}/zip_unequal.sweep)
cellmech_add_sweep_input_error_test(empty_value
  "${error}.*/empty_value\\.sweep:2: vary Probe/Radius: an empty value in '1 \\| \\| 2'$"
  sweep ${files}/empty_value.sweep)
cellmech_add_sweep_input_error_test(duplicate_value
  "${error}.*/duplicate_value\\.sweep:2: vary Probe/Radius: the value '1' appears twice$"
  sweep ${files}/duplicate_value.sweep)
cellmech_add_sweep_input_error_test(plot_not_varied
  "${error}.*/plot_not_varied\\.sweep: plot: 'Probe/Steps' is not a varied parameter$"
  sweep ${files}/plot_not_varied.sweep)
cellmech_add_sweep_input_error_test(folder_clash
  "${error}.*/folder_clash\\.sweep: runs 1 and 2 would share the folder 'mode_a_b' "
  sweep ${files}/folder_clash.sweep)
# Values the scene's case rejects stop the sweep before any run starts.
cellmech_add_sweep_input_error_test(missing_scene
  "${error}.*/missing_scene\\.sweep: run 'radius_1': .*/no_such_scene\\.prm: cannot open scene file: no such file$"
  sweep ${files}/missing_scene.sweep)
cellmech_add_sweep_input_error_test(unknown_parameter
  "${error}.*/unknown_parameter\\.sweep: run 'bogus_1': --set: Probe/Bogus: unknown parameter"
  sweep ${files}/unknown_parameter.sweep)
cellmech_add_sweep_input_error_test(out_of_range
  "${error}.*/out_of_range\\.sweep: run 'steps_5000': --set: Probe/Steps: value '5000' does not match \\[Integer range 1\\.\\.\\.1000"
  sweep ${files}/out_of_range.sweep)
cellmech_add_sweep_input_error_test(inconsistent
  "${error}.*/inconsistent\\.sweep: run 'steps_2': .*/good\\.prm: Probe/Steps: a sine history needs at least 4 steps, got 2$"
  sweep ${files}/inconsistent.sweep)
# The command line.
cellmech_add_sweep_input_error_test(missing_sweep_file
  "${error}sweep: missing the sweep file; try 'cellmech help'$"
  sweep --jobs 2)
cellmech_add_sweep_input_error_test(bad_jobs
  "${error}--jobs: expects a positive integer, got '0'$"
  sweep ${files}/product.sweep --jobs 0)
cellmech_add_sweep_input_error_test(unknown_option
  "${error}sweep: unknown option '--frobnicate'"
  sweep ${files}/product.sweep --frobnicate)

# Sweeps over MPI ranks: `mpirun -np 2` and `-np 3` give the sweep_results.csv of `--jobs 2`
# (timing columns aside), skip finished runs, and isolate a failing run (check_mpi_sweep.sh).
find_program(CELLMECH_SWEEP_MPIEXEC NAMES mpiexec mpirun)
if(CELLMECH_SWEEP_MPIEXEC)
  add_test(NAME cli.sweep.mpi
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_mpi_sweep.sh ${CELLMECH_SWEEP_MPIEXEC}
            $<TARGET_FILE:cellmech> $<TARGET_FILE:cellmech_test_driver> ${files} ${work}/mpi)
  set_tests_properties(cli.sweep.mpi PROPERTIES
    LABELS regression TIMEOUT 400
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
endif()

# Limits scaled in the checked builds (cmake/CellMechTesting.cmake).
cellmech_scale_test_timeouts()
