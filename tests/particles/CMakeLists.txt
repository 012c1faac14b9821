# Tests of the particle room, mirroring particles/.
set(particle_test_definitions CELLMECH_TEST_REFERENCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/reference")

cellmech_add_gtest(test_particles_core
  SOURCES core/test_random.cc core/test_neighbour_list.cc core/test_box_observables.cc
          core/test_units.cc
  LIBRARIES cellmech_particles)

cellmech_add_gtest(test_particles_forces
  SOURCES forces/test_pair_dpd.cc forces/test_pair_dpd_weights.cc forces/test_langevin_thermostat.cc
          forces/test_suction_force.cc forces/test_anchor_springs.cc
  LIBRARIES cellmech_particles)
target_compile_definitions(test_particles_forces PRIVATE ${particle_test_definitions})

cellmech_add_gtest(test_particles_engine
  SOURCES test_engine.cc test_engine_faults.cc test_engine_hooks.cc test_engine_plugins.cc
  LIBRARIES cellmech_particles)

# Physics validation of the engine (thermostat, equation of state, viscosity); a few minutes.
cellmech_add_gtest(test_particles_dpd_physics
  SOURCES test_dpd_fluid_physics.cc
  LIBRARIES cellmech_particles
  LABELS regression
  TIMEOUT 1200)

foreach(room membrane cytoskeleton)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${room}/CMakeLists.txt)
    add_subdirectory(${room})
  endif()
endforeach()
add_subdirectory(builders)
