# Stability stress tests (docs/accuracy.md, "Stability").

# The energy and temperature studies of the particle models (NVE drift, temperature vs dt).
add_executable(stability_study stability_study.cc)
target_link_libraries(stability_study PRIVATE cellmech_particles cellmech_cases_common
  cellmech_warnings)
target_compile_definitions(stability_study PRIVATE CELLMECH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# NVE (gamma = sigma = 0) for 5000 steps after 5000 thermostatted ones: the largest |E - E0| per
# particle of each model stays within about 5x the measured value (docs/accuracy.md; the engine
# gives the same digits on every CPU). The network's and the cell's bounds are large because their
# energy is not conserved at the default dt (docs/accuracy.md, "Energy drift").
add_test(NAME stability.nve_energy
  COMMAND stability_study check-nve 5000 fluid:0.005 membrane:1e-4 network:10 cell:1)
set_tests_properties(stability.nve_energy PROPERTIES LABELS regression TIMEOUT 300)

# The defaults sit at <= 50 % of the stable limit: each model's scene at twice its default time
# step is stable (scripts/stability_map.py says what stable means). Not the network: its limit
# is 1.83x its default (the ACP torsions; docs/accuracy.md), so its test asks for 1.5x.
foreach(model fluid membrane cell coupled)
  add_test(NAME stability.default_at_most_half_limit.${model}
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/stability_map.py --check ${model}
            --factor 2 --cellmech $<TARGET_FILE:cellmech>
            --output ${CMAKE_BINARY_DIR}/stability/margin_${model})
  set_tests_properties(stability.default_at_most_half_limit.${model} PROPERTIES
    LABELS regression TIMEOUT 600)
endforeach()
add_test(NAME stability.default_margin.network
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/stability_map.py --check network
          --factor 1.5 --cellmech $<TARGET_FILE:cellmech>
          --output ${CMAKE_BINARY_DIR}/stability/margin_network)
set_tests_properties(stability.default_margin.network PROPERTIES LABELS regression TIMEOUT 600)

# Adversarial scenes: each runs, or stops with a one-line InstabilityError naming term, step and
# particle and the last good state saved, or is refused as bad input; never NaN in a result file.
function(stability_adversarial name expected scene)
  add_test(NAME stability.adversarial.${name}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_outcome.py $<TARGET_FILE:cellmech>
            ${CMAKE_BINARY_DIR}/stability/${name} ${expected} ${PROJECT_SOURCE_DIR}/${scene} ${ARGN})
  set_tests_properties(stability.adversarial.${name} PROPERTIES LABELS regression TIMEOUT 600)
endfunction()

# A probe driven 10x faster than the paper's fastest speed (Figure 6's x5 = 0.5 per time unit):
# runs; the summary and headline say the probe went through the membrane.
stability_adversarial(probe_10x_fastest ran cases/indentation/indentation_small.prm
  --set Probe/Speed=5)
# Suction 10x the small scene's 0.05 kPa: runs; the cell is drawn 2.6 um into the holding pipette
# without a plateau (headline and aspiration_plateau = 0), the shortened injection does not
# rupture it.
stability_adversarial(suction_10x ran cases/microinjection/microinjection_small.prm
  --set Suction/Pressure=0.5 --set "Relaxation/Aspiration max steps=1000"
  --set "Injection pipette/Max travel=2")
# A membrane at l_max / l0 = 1.05 (x0 = 1/1.05, rupture off): a thermal bond reaches l_max within
# a few steps; the InstabilityError names the WLC term, the two particles, the length and step.
stability_adversarial(membrane_lmax_1_05 instability
  cases/membrane_rheology/membrane_rheology_small.prm --set Membrane/x0=0.952381
  --set Rupture/Enabled=false)
# Overlapping initial particles: a random fill at three times the fluid's density (each particle
# within the cutoff of about 38 others): runs at T = 1 (DPD is soft). Exactly coincident particles:
# Engine.CoincidentParticlesOfASoftFluidRunStably.
stability_adversarial(overlapping_fill ran tests/regression/dpd_fluid_small.prm
  --set "DPD fluid/Density=9" --set Shear/Enabled=false --set "DPD fluid/Production steps=1000")
# The membrane touching its periodic box: margin 0.5 (the smallest allowed; the sphere's images
# one cutoff apart) runs; a smaller margin is bad input.
stability_adversarial(membrane_touching_box ran cases/membrane_rheology/membrane_rheology_small.prm
  --set "Membrane/Box margin=0.5")
stability_adversarial(membrane_outside_box input
  cases/membrane_rheology/membrane_rheology_small.prm --set "Membrane/Box margin=0.2")

# Limits scaled in the checked builds (cmake/CellMechTesting.cmake).
cellmech_scale_test_timeouts()
