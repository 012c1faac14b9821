# AFM indentation of the whole pure-particle cell (paper sections 2.2.1, 3.3; Figures 3-4).
cellmech_add_case(indentation SOURCES indentation.cc LIBRARIES cellmech_coupled_case)
target_compile_definitions(cellmech_case_indentation PRIVATE CELLMECH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A small cell (radius 4, coarse mesh, few filaments), a short relaxation and a fast probe: the
# force grows with depth and the fit runs; well under a minute.
cellmech_add_regression(indentation_small
  SCENE ${CMAKE_CURRENT_SOURCE_DIR}/indentation_small.prm
  REFERENCE ${CMAKE_CURRENT_SOURCE_DIR}/indentation_small_reference.json
  TIMEOUT 600)

# The coupled pipeline (Model = coupled) end to end on the small cell: set-up, windows, analysis
# and the coupled keys (particles, FE dofs, handshake particles per cell), with the volume and
# area constraints across both halves (the cap's force terms, the ball's rank-one loads; the
# total volume and area stay within 1 % of their targets); under two minutes.
cellmech_add_regression(indentation_coupled_small
  SCENE ${CMAKE_CURRENT_SOURCE_DIR}/indentation_coupled_small.prm
  REFERENCE ${CMAKE_CURRENT_SOURCE_DIR}/indentation_coupled_small_reference.json
  ARGS --threads 1
  TIMEOUT 600)
# The same without them: the ball's surface membrane holds k_a locally.
cellmech_add_regression(indentation_coupled_small_unconstrained
  SCENE ${CMAKE_CURRENT_SOURCE_DIR}/indentation_coupled_small.prm
  REFERENCE ${CMAKE_CURRENT_SOURCE_DIR}/indentation_coupled_small_unconstrained_reference.json
  ARGS --threads 1 --set "Coupling/Volume constraint=false" --set "Coupling/Area constraint=false"
  TIMEOUT 600)
# Force blending (docs/coupling.md, Energy and force blending): each bonded term's force on a
# particle times alpha there, the ball's nodal forces times 1 - alpha at the node (KLU), a padding
# ring of weight 0 beyond the shell that follows the ball; under a minute.
cellmech_add_regression(indentation_coupled_small_force_blending
  SCENE ${CMAKE_CURRENT_SOURCE_DIR}/indentation_coupled_small.prm
  REFERENCE ${CMAKE_CURRENT_SOURCE_DIR}/indentation_coupled_small_force_blending_reference.json
  ARGS --threads 1 --set "Coupling/Blending=force"
  TIMEOUT 600)
# Its output is the serial run that the parallel ones below are compared with.
set_tests_properties(regression.indentation_coupled_small PROPERTIES
  FIXTURES_SETUP indentation_coupled_small_serial)
# A scene pays for the finite elements only when it has them: the particles-only small run built
# no mesh and started no MPI, the coupled one did both (summary.json).
set_tests_properties(regression.indentation_small PROPERTIES FIXTURES_SETUP indentation_small_run)
add_test(NAME regression.indentation_finite_elements_only_when_used
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_finite_elements_only_when_used.py
          ${CMAKE_BINARY_DIR}/regression/indentation_small/summary.json
          ${CMAKE_BINARY_DIR}/regression/indentation_coupled_small/summary.json)
set_tests_properties(regression.indentation_finite_elements_only_when_used PROPERTIES
  LABELS regression TIMEOUT 60
  FIXTURES_REQUIRED "indentation_small_run;indentation_coupled_small_serial")
# The relaxation reports the drift the cell's height still has when the probe comes, and warns
# when it is resolved and above 0.1 of the probe's speed: the noise-free small cell (still
# settling) against the thermal regression run (slope within its noise). About 20 s.
add_test(NAME regression.indentation_relaxation_drift
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_relaxation_drift.py $<TARGET_FILE:cellmech>
          ${CMAKE_CURRENT_SOURCE_DIR}/indentation_small.prm
          ${CMAKE_BINARY_DIR}/regression/indentation_relaxation_drift
          ${CMAKE_BINARY_DIR}/regression/indentation_small/summary.json)
set_tests_properties(regression.indentation_relaxation_drift PROPERTIES
  LABELS regression TIMEOUT 300 FIXTURES_REQUIRED indentation_small_run)
# Its <instant>_coupled.xdmf files show the ball's mesh and the particles of one instant together.
add_test(NAME regression.indentation_coupled_small_xdmf
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/coupling/check_coupled_xdmf.py
          ${CMAKE_BINARY_DIR}/regression/indentation_coupled_small relaxed indented)
set_tests_properties(regression.indentation_coupled_small_xdmf PROPERTIES
  LABELS regression TIMEOUT 60 FIXTURES_REQUIRED indentation_coupled_small_serial)

# Coupling/Rest shape: the coupled cell started in the shape its particles-only run relaxed to
# (the ball's top where the relaxed membrane's is, 0.1 below the sphere's); about a minute.
add_test(NAME regression.indentation_coupled_small_rest_shape
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_rest_shape_small.sh $<TARGET_FILE:cellmech>
          ${CMAKE_CURRENT_SOURCE_DIR}/indentation_coupled_small.prm
          ${CMAKE_BINARY_DIR}/regression/indentation_coupled_small_rest_shape
          ${CMAKE_BINARY_DIR}/regression/indentation_coupled_small)
set_tests_properties(regression.indentation_coupled_small_rest_shape PROPERTIES
  LABELS regression TIMEOUT 600 FIXTURES_REQUIRED indentation_coupled_small_serial)

# Coupling/Rest shape = auto: made once by the scene's particles-only relaxation, then read from
# the cache (same E on 2 threads), keyed by the cell, made once by runs started together, a stop
# while it is made resumed, under mpirun (if there is one) made by rank 0; the refusals around it
# (about two minutes).
find_program(CELLMECH_CASE_MPIEXEC NAMES mpiexec mpirun)
set(rest_shape_mpiexec "")
if(CELLMECH_CASE_MPIEXEC)
  set(rest_shape_mpiexec ${CELLMECH_CASE_MPIEXEC})
endif()
add_test(NAME regression.indentation_coupled_small_rest_shape_auto
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_rest_shape_auto.sh $<TARGET_FILE:cellmech>
          ${CMAKE_CURRENT_SOURCE_DIR}/indentation_coupled_small.prm
          ${PROJECT_SOURCE_DIR}/cases/microinjection/microinjection_coupled_small.prm
          ${CMAKE_BINARY_DIR}/regression/indentation_coupled_small_rest_shape_auto
          ${rest_shape_mpiexec})
set_tests_properties(regression.indentation_coupled_small_rest_shape_auto PROPERTIES
  LABELS regression TIMEOUT 900
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")

# The same coupled run on two OpenMP threads: bit-identical results and CSVs (about 2 minutes).
add_test(NAME regression.indentation_coupled_small_threads2
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_coupled_parallel.sh threads $<TARGET_FILE:cellmech>
          ${CMAKE_CURRENT_SOURCE_DIR}/indentation_coupled_small.prm
          ${CMAKE_BINARY_DIR}/regression/indentation_coupled_small
          ${CMAKE_BINARY_DIR}/regression/indentation_coupled_small_threads2)
set_tests_properties(regression.indentation_coupled_small_threads2 PROPERTIES
  LABELS regression TIMEOUT 900 FIXTURES_REQUIRED indentation_coupled_small_serial
  ENVIRONMENT OMP_NUM_THREADS=2)

# And under mpirun -np 2 (the finite elements distributed, the particles replicated): one set of
# files, results within the solver's round-off of the serial run (3 to 13 minutes on 2 busy cores).
find_program(CELLMECH_CASE_MPIEXEC NAMES mpiexec mpirun)
if(CELLMECH_CASE_MPIEXEC)
  add_test(NAME regression.indentation_coupled_small_mpi2
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_coupled_parallel.sh mpi2 $<TARGET_FILE:cellmech>
            ${CMAKE_CURRENT_SOURCE_DIR}/indentation_coupled_small.prm
            ${CMAKE_BINARY_DIR}/regression/indentation_coupled_small
            ${CMAKE_BINARY_DIR}/regression/indentation_coupled_small_mpi2 ${CELLMECH_CASE_MPIEXEC})
  set_tests_properties(regression.indentation_coupled_small_mpi2 PROPERTIES
    LABELS regression TIMEOUT 1800 FIXTURES_REQUIRED indentation_coupled_small_serial
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
endif()

# The same scene as Model = continuum (the whole cell a finite-element ball, the probe a rigid
# rounded cone on its surface membrane, no particles): deterministic, so the reference holds to
# 1e-6 (the run under mpirun -np 2 differs by 1e-10); about 10 s. The tip refinement is off to
# keep it short (the scene's default refines twice under the tip).
cellmech_add_regression(indentation_continuum_small
  SCENE ${CMAKE_CURRENT_SOURCE_DIR}/indentation_coupled_small.prm
  REFERENCE ${CMAKE_CURRENT_SOURCE_DIR}/indentation_continuum_small_reference.json
  ARGS --threads 1 --set Model=continuum --set "Continuum model/Tip refinements=0"
  TIMEOUT 300)

# Verification against an analytic result: a cold, stiff bare membrane shell indented by the cone;
# its stiffness against Reissner's thin-shell k/2 (shell_reissner.prm says why these values). The
# reference's stiffness is the mean of seeds 3, 5, 8 (ratios 0.80, 0.85, 0.91 to Reissner); the
# tolerance, 25 %, keeps the ratio within 0.64-1.07. About a minute.
cellmech_add_regression(indentation_shell_reissner
  SCENE ${CMAKE_CURRENT_SOURCE_DIR}/shell_reissner.prm
  REFERENCE ${CMAKE_CURRENT_SOURCE_DIR}/shell_reissner_reference.json
  TIMEOUT 600)

# E grows with mu0: the small scene at mu0 = 5 and 300.
add_test(NAME regression.indentation_mu0_order
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_mu0_order.sh $<TARGET_FILE:cellmech>
          ${CMAKE_CURRENT_SOURCE_DIR}/indentation_small.prm ${CMAKE_BINARY_DIR}/regression/indentation_mu0)
set_tests_properties(regression.indentation_mu0_order PROPERTIES LABELS regression TIMEOUT 900)

# The bulk sweep for tests (sweeps/bulk_small.sweep, docs/bulk.md section 4): the small coupled
# indentation at three G_inf; every run finishes, sweep_results.csv has the bulk sweep's columns,
# and E does not depend on G_inf beyond the fit's error. Three runs of about 20 s on one thread
# (224 s for the test on the loaded 2-core machine).
add_test(NAME regression.indentation_bulk_small_sweep
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_bulk_small.sh $<TARGET_FILE:cellmech>
          ${CMAKE_CURRENT_SOURCE_DIR}/sweeps/bulk_small.sweep
          ${CMAKE_BINARY_DIR}/regression/indentation_bulk_small_sweep)
set_tests_properties(regression.indentation_bulk_small_sweep PROPERTIES LABELS regression TIMEOUT 600)

# Bad geometry (probe inside the cell, pipettes overlapping it, suction without a pipette, ...)
# exits 2 naming the parameter.
add_test(NAME cli.wholecell_bad_geometry
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_bad_geometry.sh $<TARGET_FILE:cellmech> ${PROJECT_SOURCE_DIR}/cases)
set_tests_properties(cli.wholecell_bad_geometry PROPERTIES LABELS unit TIMEOUT 120)

# The unit mapping only relabels the output: the small scene (probe travel cut to the fit window)
# under Units/Mapping = mechanical and thermal gives identical *_sim and dimensionless results, and
# each SI result is its *_sim value times the mapping's unit (young_modulus_kPa scales by the
# pressure-unit ratio 16.71). Two runs of about 20 s each on one thread.
add_test(NAME regression.indentation_unit_mappings
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_unit_mappings.sh $<TARGET_FILE:cellmech>
          ${CMAKE_CURRENT_SOURCE_DIR}/indentation_small.prm
          ${CMAKE_BINARY_DIR}/regression/indentation_unit_mappings
          --set "Probe/Max depth=0.8")
set_tests_properties(regression.indentation_unit_mappings PROPERTIES LABELS regression TIMEOUT 300)

# Benchmark of the whole cell's step (ctest label `bench`, not part of `make test`).
add_executable(bench_whole_cell bench_whole_cell.cc)
target_link_libraries(bench_whole_cell PRIVATE cellmech_particles cellmech_warnings)
add_test(NAME bench_whole_cell COMMAND bench_whole_cell 500 3 1)
set_tests_properties(bench_whole_cell PROPERTIES LABELS bench TIMEOUT 900)

# A scene pays only for what it uses: the whole cell with an empty species, idle terms and idle
# plugins against the bare cell (each within 2 % of the step), and with sparse sampling and
# output (ctest label `bench`; docs/performance.md).
add_executable(bench_scene_costs bench_scene_costs.cc)
target_link_libraries(bench_scene_costs PRIVATE cellmech_particles cellmech_warnings)
add_test(NAME bench_scene_costs COMMAND bench_scene_costs 400 7 0.02)
set_tests_properties(bench_scene_costs PROPERTIES LABELS bench TIMEOUT 1800)
