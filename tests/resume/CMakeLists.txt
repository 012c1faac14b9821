# Resuming an interrupted run (docs/reliability.md, "Resume"): each case's small scene, run once
# uninterrupted (the fixture), then interrupted and resumed with `cellmech run --resume`; the
# resumed run's CSVs and summary.json (but its wall times) must be the uninterrupted run's, byte
# for byte. check_resume.sh describes the modes.
#
# cellmech_add_resume_tests(<case> SCENE <scene> [RANGE "<lo> <hi>"] [MODES <mode>...]
#                           [IGNORE <summary key>...] [CHANGE <path=value>]
#                           [EXECUTABLE <target>] [LABEL <label>] [ARGS <run arguments>...]
#                           [REFERENCE_FROM <folder> <fixture>])
# REFERENCE_FROM: the uninterrupted run is a regression test's (fixture <fixture>, output in
# <folder>), which runs the same scene with the same arguments: it is copied, not run again.
function(cellmech_add_resume_tests name)
  cmake_parse_arguments(ARG "" "SCENE;RANGE;TIMEOUT;CHANGE;EXECUTABLE;LABEL" "MODES;IGNORE;ARGS;REFERENCE_FROM"
                        ${ARGN})
  if(NOT ARG_EXECUTABLE)
    set(ARG_EXECUTABLE cellmech)
  endif()
  if(NOT ARG_LABEL)
    set(ARG_LABEL regression)
  endif()
  if(NOT ARG_CHANGE)
    set(ARG_CHANGE "Integrator/Seed=12345")
  endif()
  if(NOT ARG_RANGE)
    set(ARG_RANGE "10 400")
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set(work ${CMAKE_CURRENT_BINARY_DIR}/work/${name})
  set(script ${CMAKE_CURRENT_SOURCE_DIR}/check_resume.sh)
  string(REPLACE ";" "," ignored "${ARG_IGNORE}")
  set(environment "CELLMECH_RESUME_RANGE=${ARG_RANGE};CELLMECH_RESUME_IGNORE=${ignored};CELLMECH_RESUME_CHANGE=${ARG_CHANGE}")
  set(reference_environment "${environment}")
  set(reference_fixture "")
  if(ARG_REFERENCE_FROM)
    list(GET ARG_REFERENCE_FROM 0 reference_folder)
    list(GET ARG_REFERENCE_FROM 1 reference_fixture)
    list(APPEND reference_environment "CELLMECH_RESUME_REFERENCE_FROM=${reference_folder}")
  endif()
  add_test(NAME resume.${name}.reference
    COMMAND ${script} reference $<TARGET_FILE:${ARG_EXECUTABLE}> ${ARG_SCENE} ${work} ${ARG_ARGS})
  set_tests_properties(resume.${name}.reference PROPERTIES
    LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT} FIXTURES_SETUP resume_${name}
    ENVIRONMENT "${reference_environment}")
  if(reference_fixture)
    set_tests_properties(resume.${name}.reference PROPERTIES FIXTURES_REQUIRED ${reference_fixture})
  endif()
  foreach(mode ${ARG_MODES})
    add_test(NAME resume.${name}.${mode}
      COMMAND ${script} ${mode} $<TARGET_FILE:${ARG_EXECUTABLE}> ${ARG_SCENE} ${work} ${ARG_ARGS})
    set_tests_properties(resume.${name}.${mode} PROPERTIES
      LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT} FIXTURES_REQUIRED resume_${name}
      ENVIRONMENT "${environment}")
  endforeach()
endfunction()

set(cases ${PROJECT_SOURCE_DIR}/cases)
# The machinery without physics: the test-only cli_probe case (one phase, 200 steps of 10 ms for
# the signal test).
cellmech_add_resume_tests(cli_probe
  SCENE ${PROJECT_SOURCE_DIR}/tests/cli/scenes/good.prm
  EXECUTABLE cellmech_test_driver
  LABEL unit
  RANGE "1 199"
  CHANGE "Probe/Radius=3"
  MODES stop sigterm kill changed
  TIMEOUT 60
  ARGS --set "Probe/Steps=200" --set "Testing/Step delay=0.01")
# Indentation: every mode. The small scene shortened further: 6300 steps in all (relaxation 500,
# approach, indentation at 0.5).
set(indentation_short --set "Relaxation/Min steps=250" --set "Relaxation/Max steps=500"
    --set "Probe/Speed=0.5" --set "Probe/Max depth=0.8" --set "Analysis/Depth max=0.8"
    --set "Analysis/Depth min=0.3")
cellmech_add_resume_tests(indentation
  SCENE ${cases}/indentation/indentation_small.prm
  RANGE "20 6200"
  MODES stop sigterm kill changed
  ARGS ${indentation_short})

# The other particle cases: a stop at a random step of the whole run, resumed. dpd_fluid's
# particle_steps_per_second is a wall-time figure.
cellmech_add_resume_tests(dpd_fluid
  SCENE ${PROJECT_SOURCE_DIR}/tests/regression/dpd_fluid_small.prm
  RANGE "10 4490"
  MODES stop sigterm
  IGNORE results.particle_steps_per_second
  ARGS --set "DPD fluid/Production steps=2500" --set "Shear/Production steps=1000")
cellmech_add_resume_tests(membrane_rheology
  SCENE ${cases}/membrane_rheology/membrane_rheology_small.prm
  RANGE "10 2490"
  MODES stop
  ARGS --set "Rheology/Production steps=2000")
cellmech_add_resume_tests(cytoskeleton_rheology
  SCENE ${cases}/cytoskeleton_rheology/tiny.prm
  RANGE "10 14400"
  MODES stop
  ARGS --set "Rheology/Cycles=8" --set "Rheology/Discarded cycles=2")
cellmech_add_resume_tests(microinjection
  SCENE ${cases}/microinjection/microinjection_small.prm
  RANGE "10 5550"
  MODES stop)

# The coupled cases: the particle patch, the finite-element ball and the windows. The coupling's
# wall times are results too. The microinjection's holding pipette is a contact in the ball's
# Newton matrix: the kept AMG hierarchy was built from the matrix of some earlier Newton iterate,
# and the checkpoint holds that matrix's entries (continuum/checkpoint.cc).
set(coupled_wall_times results.coupling_wall_time_continuum_s
    results.coupling_wall_time_particles_s results.coupling_wall_time_transfer_s)
# Their uninterrupted runs are the regression tests' (the same scenes and arguments).
cellmech_add_resume_tests(indentation_coupled
  SCENE ${cases}/indentation/indentation_coupled_small.prm
  RANGE "10 2650"
  MODES stop
  TIMEOUT 900
  IGNORE ${coupled_wall_times}
  REFERENCE_FROM ${CMAKE_BINARY_DIR}/regression/indentation_coupled_small
                 indentation_coupled_small_serial
  ARGS --threads 1)
cellmech_add_resume_tests(microinjection_coupled
  SCENE ${cases}/microinjection/microinjection_coupled_small.prm
  RANGE "10 4000"
  MODES stop
  TIMEOUT 900
  IGNORE ${coupled_wall_times}
  REFERENCE_FROM ${CMAKE_BINARY_DIR}/regression/microinjection_coupled_small
                 microinjection_coupled_small_run
  ARGS --threads 1)

# Limits scaled in the checked builds (cmake/CellMechTesting.cmake).
cellmech_scale_test_timeouts()
