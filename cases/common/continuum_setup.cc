#include "cases/common/continuum_setup.h"

#include "cases/common/errors.h"

namespace cellmech::continuum_setup
{
  void
  parse_solid(dealii::ParameterHandler &prm, continuum::Parameters &solid)
  {
    try
      {
        solid.parse_parameters(prm);
      }
    catch (const continuum::ContinuumInputError &e)
      {
        throw InputError("Continuum/" + e.parameter() + ": " + e.reason());
      }
  }

  continuum::Vec3
  top_apex(const continuum::Parameters &solid)
  {
    const auto &g    = solid.geometry;
    const bool  ball = g.shape == "ball";
    return {ball ? g.ball_center[0] : 0.5 * (g.block_min[0] + g.block_max[0]),
            ball ? g.ball_center[1] : 0.5 * (g.block_min[1] + g.block_max[1]),
            ball ? g.ball_center[2] + g.ball_radius : g.block_max[2]};
  }

  unsigned int
  loaded_boundary(const continuum::Parameters &solid)
  {
    return solid.geometry.shape == "ball" ? 0u : 5u;
  }

  void
  hold_body(continuum::ViscoelasticSolid &body, const continuum::Parameters &solid)
  {
    auto zero = [](const continuum::Vec3 &, double) { return continuum::Vec3{0, 0, 0}; };
    if (solid.geometry.shape != "ball")
      {
        body.add_dirichlet(4, {true, true, true}, zero);
        return;
      }
    if (!(solid.geometry.flattening_fraction > 0))
      throw InputError("Continuum/Geometry/Flattening fraction: a ball needs a flat contact "
                       "patch (> 0) to rest on");
    body.add_dirichlet(1, {true, true, true}, zero);
  }

  double
  contact_penalty(const continuum::Parameters &solid, const double factor)
  {
    return factor * solid.material.instantaneous_young_modulus() /
           solid.geometry.finest_cell_size();
  }
} // namespace cellmech::continuum_setup
