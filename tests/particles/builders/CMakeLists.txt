# Builders of the whole-cell scenes: cone probe, pipettes, substrate, the linked cell.
cellmech_add_gtest(test_particles_builders
  SOURCES test_builders.cc
  LIBRARIES cellmech_particles)

# The particle patch of a whole cell (coupled runs): open meshes, the fine cap, the region's network.
cellmech_add_gtest(test_particles_cell_patch
  SOURCES test_cell_patch.cc test_relaxed_cell_shape.cc
  LIBRARIES cellmech_particles)
