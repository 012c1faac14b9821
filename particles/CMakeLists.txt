# The particle half: DPD engine, force terms, bodies, kinetics, builders, I/O.
add_library(cellmech_particles
  bodies/rigid_body.cc
  builders/fluid_fill.cc
  core/box.cc
  core/neighbour_filter.cc
  core/neighbour_list.cc
  core/observables.cc
  core/particle_system.cc
  core/region.cc
  core/simd_target.cc
  core/species.cc
  core/units.cc
  engine.cc
  forces/external_field.cc
  forces/anchor_springs.cc
  forces/external_particle_forces.cc
  forces/force_term.cc
  forces/langevin_thermostat.cc
  forces/suction_force.cc
  forces/pair_dpd.cc
  forces/pair_dpd_kernel.cc
  integrate/velocity_verlet.cc
  io/hdf5_file.cc
  io/particle_output.cc
  plugins/rigid_body_force_sampler.cc
)
target_include_directories(cellmech_particles PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(cellmech_particles SYSTEM PUBLIC ${RANDOM123_INCLUDE_DIR})
target_link_libraries(cellmech_particles
  PUBLIC cellmech_dealii Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE cellmech_warnings)

# The SIMD kernels are written once with Google Highway and compiled for every target it can
# build (HWY_COMPILE_ALL_ATTAINABLE: AVX-512, AVX2, SSE4, SSSE3 and scalar code on x86;
# NEON and SVE on ARM); the best one the CPU has is chosen at run time (core/simd_target.h).
find_package(hwy 1.0 REQUIRED)
target_link_libraries(cellmech_particles PRIVATE hwy::hwy)
target_compile_definitions(cellmech_particles PRIVATE HWY_COMPILE_ALL_ATTAINABLE)
# -ffp-contract=off keeps a multiply and an add from being fused wherever FMA is enabled: in the
# Highway targets and in the integrator's target_clones("arch=x86-64-v4") loops, which GCC would
# otherwise contract on AVX-512 CPUs only. Every CPU and target must round the same way.
target_compile_options(cellmech_particles PRIVATE -ffp-contract=off)

# Sub-rooms with their own force terms, builders and kinetics add their sources to this library.
foreach(room membrane cytoskeleton)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${room}/CMakeLists.txt)
    add_subdirectory(${room})
  endif()
endforeach()

# Whole-cell builders: cone probe, pipettes, substrate, the linked membrane and cytoskeleton, and
# the particle patch of a coupled run.
target_sources(cellmech_particles PRIVATE
  builders/cell_patch.cc
  builders/relaxed_cell_shape.cc
  builders/cone_probe.cc
  builders/pipette.cc
  builders/substrate.cc
  builders/whole_cell.cc
)
