# The handshake coupling depends on both halves; neither half depends on it.
add_library(cellmech_coupling
  coarse_projection.cc
  coupled_checkpoint.cc
  coupled_driver.cc
  handshake_tether.cc
  handshake_zone.cc
  patch_constraint.cc
)
target_link_libraries(cellmech_coupling
  PUBLIC cellmech_particles cellmech_continuum
  PRIVATE cellmech_warnings)
