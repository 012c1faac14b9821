# The triangulated viscoelastic membrane: mesh builders, its force terms, rupture and observables.
target_sources(cellmech_particles PRIVATE
  membrane_area.cc
  membrane_bending_juelicher.cc
  membrane_bending_kantor.cc
  membrane_mesh.cc
  membrane_observables.cc
  membrane_penetration.cc
  membrane_rupture.cc
  membrane_viscous_bonds.cc
  membrane_volume.cc
  membrane_wlc_pow.cc
)
