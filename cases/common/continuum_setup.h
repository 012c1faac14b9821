#pragma once
// What the continuum cases (indentation, aspiration) set up alike: reading the `Continuum`
// section, holding the body, the point on its top where probe or pipette act, and the contact
// penalty scaled with the finest cells.
#include "continuum/viscoelastic_solid.h"

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::continuum_setup
{
  /// Reads `Continuum`; a ContinuumInputError becomes an InputError naming Continuum/<parameter>.
  void
  parse_solid(dealii::ParameterHandler &prm, continuum::Parameters &solid);
  /// Top of the body on its vertical axis: ball centre + R e_z, or the middle of the block's top.
  continuum::Vec3
  top_apex(const continuum::Parameters &solid);
  /// The boundary the obstacle acts on: the ball's surface (0) or the block's top face (5).
  unsigned int
  loaded_boundary(const continuum::Parameters &solid);
  /// Clamps a block at its bottom face (4) or a flattened ball at its flat patch (1); throws
  /// InputError for a ball without a flat patch, which no face could hold.
  void
  hold_body(continuum::ViscoelasticSolid &body, const continuum::Parameters &solid);
  /// factor * E_instantaneous / h with h the finest cell edge (around the refinement centre).
  double
  contact_penalty(const continuum::Parameters &solid, double factor);
} // namespace cellmech::continuum_setup
