#include "continuum/contacts/cone_indenter.h"

#include <cmath>

namespace cellmech::continuum
{
  using namespace dealii;

  ConeIndenterBoundary::ConeIndenterBoundary(const ConeIndenter &c)
      : ContactBoundary("indenter", c.boundary_ids)
      , cone(c)
  {
    if (!(cone.half_angle > 0 && cone.half_angle < M_PI / 2))
      throw ContinuumInputError("Indenter half angle", "must lie in (0, 90) degrees");
    if (!(cone.penalty > 0))
      throw ContinuumInputError("Contact penalty", "must be positive");
  }

  // X: reference position of the surface point, u: its displacement.
  ContactPoint
  ConeIndenterBoundary::gap(const Point<3> &X, const Tensor<1, 3> &u, const double t) const
  {
    ContactPoint   c;
    const auto     apex = cone.apex(t);
    const Point<3> a(apex[0], apex[1], apex[2]);
    const double   th = cone.half_angle;
    if (cone.linearized)
      {
        // Small strain (Sneddon): the surface height z + u_z against the flank height at the
        // reference radius, a_z + r cot(alpha); the obstacle pushes along -z.
        const double r = std::hypot(X[0] - a[0], X[1] - a[1]);
        const double d = X[2] + u[2] - a[2] - r / std::tan(th);
        if (d <= 0)
          return c;
        c.depth     = d;
        c.normal[2] = -1.0;
        return c;
      }
    const Point<3> x  = X + u;
    const double   dx = x[0] - a[0], dy = x[1] - a[1], dz = x[2] - a[2];
    const double   r = std::hypot(dx, dy);
    // Signed distance into the cone (positive inside) for points closer to the flank than to
    // the apex; below the apex nothing touches.
    const double d = dz * std::sin(th) - r * std::cos(th);
    if (d <= 0 || dz < 0)
      return c;
    Tensor<1, 3> er;
    if (r > 1e-14)
      {
        er[0] = dx / r;
        er[1] = dy / r;
      }
    c.depth     = d;
    c.normal    = std::cos(th) * er;
    c.normal[2] = -std::sin(th);
    return c;
  }
} // namespace cellmech::continuum
