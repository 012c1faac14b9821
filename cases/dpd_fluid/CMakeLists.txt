# The Groot-Warren DPD fluid: equation of state, thermostat and Lees-Edwards viscosity.
cellmech_add_case(dpd_fluid SOURCES dpd_fluid.cc)
target_compile_definitions(cellmech_case_dpd_fluid PRIVATE CELLMECH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Benchmark (ctest label `bench`, not part of `make test`).
add_executable(bench_dpd_fluid bench_dpd_fluid.cc)
target_link_libraries(bench_dpd_fluid PRIVATE cellmech_particles cellmech_warnings)
add_test(NAME bench_dpd_fluid COMMAND bench_dpd_fluid 2000 1 2)
set_tests_properties(bench_dpd_fluid PROPERTIES LABELS bench TIMEOUT 900)
# Particle-steps/s of every SIMD target the CPU has, one thread, side by side.
add_test(NAME bench_dpd_fluid_targets COMMAND bench_dpd_fluid 1000 targets)
set_tests_properties(bench_dpd_fluid_targets PROPERTIES LABELS bench TIMEOUT 900)

# Limits scaled in the checked builds (cmake/CellMechTesting.cmake).
cellmech_scale_test_timeouts()
