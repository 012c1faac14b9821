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
    if (!(cone.tip_radius >= 0))
      throw ContinuumInputError("Indenter tip radius", "must not be negative");
  }

  double
  ConeIndenterBoundary::profile_height(const double r) const
  {
    const double R  = cone.tip_radius;
    const double th = cone.half_angle;
    const double rt = R * std::cos(th); // where the cap meets the flank
    if (r <= rt)
      return R - std::sqrt(R * R - r * r);
    return R * (1 - std::sin(th)) + (r - rt) / std::tan(th);
  }

  // X: reference position of the surface point, u: its displacement.
  ContactPoint
  ConeIndenterBoundary::gap(const Point<3> &X, const Tensor<1, 3> &u, const double t) const
  {
    ContactPoint   c;
    const auto     apex = cone.apex(t);
    const Point<3> a(apex[0], apex[1], apex[2]);
    const double   th = cone.half_angle;
    const double   R  = cone.tip_radius;
    if (cone.linearized)
      {
        // Small strain (Sneddon): the surface height z + u_z against the probe's height at the
        // reference radius; the obstacle pushes along -z.
        const double r = std::hypot(X[0] - a[0], X[1] - a[1]);
        const double d = X[2] + u[2] - a[2] - profile_height(r);
        if (d <= 0)
          return c;
        c.depth     = d;
        c.normal[2] = -1.0;
        return c;
      }
    const Point<3> x  = X + u;
    const double   dx = x[0] - a[0], dy = x[1] - a[1], dz = x[2] - a[2];
    const double   r = std::hypot(dx, dy);
    if (R > 0)
      {
        // The cap's part: points seen from the sphere's centre within 90 deg - alpha of -z lie
        // nearer the sphere than the flank (the flank is the sphere's tangent plane at the
        // junction), so the depth there is R - |x - centre| along the radius.
        const Tensor<1, 3> q({dx, dy, dz - R});
        const double       len = q.norm();
        if (len > 1e-14 && -q[2] >= len * std::sin(th))
          {
            const double d = R - len;
            if (d <= 0)
              return c;
            c.depth  = d;
            c.normal = q / len;
            Tensor<2, 3> identity;
            for (unsigned int k = 0; k < 3; ++k)
              identity[k][k] = 1;
            c.normal_derivative = (identity - outer_product(c.normal, c.normal)) / len;
            return c;
          }
      }
    // Signed distance into the cone (positive inside), the cone's virtual apex R (1/sin - 1)
    // below the cap's lowest point, for points closer to the flank than to that apex.
    const double dz_apex = dz + R * (1 / std::sin(th) - 1);
    const double d       = dz_apex * std::sin(th) - r * std::cos(th);
    if (d <= 0 || dz_apex < 0)
      return c;
    Tensor<1, 3> er;
    if (r > 1e-14)
      {
        er[0] = dx / r;
        er[1] = dy / r;
        // d e_r / dx = (I_xy - e_r e_r) / r: the normal turns about the axis with the point.
        Tensor<2, 3> turn;
        turn[0][0]          = 1;
        turn[1][1]          = 1;
        c.normal_derivative = std::cos(th) * (turn - outer_product(er, er)) / r;
      }
    c.depth     = d;
    c.normal    = std::cos(th) * er;
    c.normal[2] = -std::sin(th);
    return c;
  }
} // namespace cellmech::continuum
