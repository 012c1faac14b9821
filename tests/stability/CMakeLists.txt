# Stability stress tests (docs/accuracy.md, "Stability").

# The energy and temperature studies of the particle models (NVE drift, temperature vs dt).
add_executable(stability_study stability_study.cc)
target_link_libraries(stability_study PRIVATE cellmech_particles cellmech_cases_common
  cellmech_warnings)
target_compile_definitions(stability_study PRIVATE CELLMECH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# NVE (gamma = sigma = 0) over 1e4 steps: the total energy of each particle model stays within a
# bound per particle measured with a margin (docs/accuracy.md gives the 1e5-step study).
add_test(NAME stability.nve_energy
  COMMAND stability_study check-nve 10000 fluid:0.02 membrane:0.02 network:0.02 cell:0.02)
set_tests_properties(stability.nve_energy PROPERTIES LABELS unit TIMEOUT 300)

# The defaults sit at <= 50 % of the stable limit: each model's scene at twice its default time
# step is stable (scripts/stability_map.py says what stable means).
foreach(model fluid membrane network cell coupled)
  add_test(NAME stability.default_at_most_half_limit.${model}
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/stability_map.py --check ${model}
            --factor 2 --cellmech $<TARGET_FILE:cellmech>
            --output ${CMAKE_BINARY_DIR}/stability/margin_${model})
  set_tests_properties(stability.default_at_most_half_limit.${model} PROPERTIES
    LABELS regression TIMEOUT 600)
endforeach()

# Adversarial scenes: each runs, or stops with a one-line InstabilityError naming term, step and
# particle and the last good state saved, or is refused as bad input; never NaN in a result file.
function(stability_adversarial name expected scene)
  add_test(NAME stability.adversarial.${name}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_outcome.py $<TARGET_FILE:cellmech>
            ${CMAKE_BINARY_DIR}/stability/${name} ${expected} ${PROJECT_SOURCE_DIR}/${scene} ${ARGN})
  set_tests_properties(stability.adversarial.${name} PROPERTIES LABELS regression TIMEOUT 600)
endfunction()
