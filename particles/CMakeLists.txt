# The particle half: DPD engine, force terms, bodies, kinetics, builders, I/O.
add_library(cellmech_particles
  bodies/rigid_body.cc
  builders/fluid_fill.cc
  core/box.cc
  core/cpu_features.cc
  core/neighbour_filter.cc
  core/neighbour_filter_avx512.cc
  core/neighbour_list.cc
  core/observables.cc
  core/particle_system.cc
  core/region.cc
  core/species.cc
  engine.cc
  forces/external_field.cc
  forces/force_term.cc
  forces/langevin_thermostat.cc
  forces/suction_force.cc
  forces/pair_dpd.cc
  forces/pair_dpd_kernel_generic.cc
  forces/pair_dpd_kernel_avx512.cc
  integrate/velocity_verlet.cc
  io/hdf5_file.cc
  io/particle_output.cc
)
target_include_directories(cellmech_particles PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(cellmech_particles SYSTEM PUBLIC ${RANDOM123_INCLUDE_DIR})
target_link_libraries(cellmech_particles
  PUBLIC cellmech_dealii Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE cellmech_warnings)

# The SIMD kernel is compiled for AVX-512 and selected at run time (cpuid), so the library still runs
# on CPUs without it through the portable kernel. GCC 12's own avx512fintrin.h trips
# -Wmaybe-uninitialized through _mm512_undefined_* (GCC bug 105593), not our code.
set_source_files_properties(forces/pair_dpd_kernel_avx512.cc core/neighbour_filter_avx512.cc PROPERTIES
  COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512vl;-mavx512bw;-mfma;-ffp-contract=off;-Wno-maybe-uninitialized")

# Sub-rooms with their own force terms, builders and kinetics add their sources to this library.
foreach(room membrane cytoskeleton)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${room}/CMakeLists.txt)
    add_subdirectory(${room})
  endif()
endforeach()

# Whole-cell builders: cone probe, pipettes, substrate, the linked membrane and cytoskeleton.
target_sources(cellmech_particles PRIVATE
  builders/cone_probe.cc
  builders/pipette.cc
  builders/substrate.cc
  builders/whole_cell.cc
)
