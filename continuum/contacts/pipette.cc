#include "continuum/contacts/pipette.h"

#include <algorithm>
#include <cmath>

namespace cellmech::continuum
{
  using namespace dealii;

  LipGap
  rounded_lip_gap(const Pipette &pipette, const double r, const double z)
  {
    const double a  = 0.5 * pipette.wall_thickness;
    const double qr = pipette.inner_radius + a;
    const double z0 = pipette.mouth_z + a;
    const double z1 = pipette.mouth_z + std::max(a, pipette.wall_length);
    const double qz = std::clamp(z, z0, z1);
    const double dr = r - qr, dz = z - qz;
    const double d = std::hypot(dr, dz);
    LipGap       g;
    g.gap     = d - a;
    g.on_wall = qz > z0;
    if (d > 1e-14 * a)
      {
        g.normal_r = dr / d;
        g.normal_z = dz / d;
        if (qz != z) // nearest to an end of the segment: the normal turns about it
          g.in_plane_curvature = 1.0 / d;
      }
    else
      g.normal_r = -1.0; // on the segment itself, a full half-wall deep: push towards the axis
    return g;
  }

  PipetteBoundary::PipetteBoundary(const Pipette &p)
      : ContactBoundary("pipette", p.boundary_ids)
      , pip(p)
  {
    if (!(pip.inner_radius > 0))
      throw ContinuumInputError("Pipette radius", "must be positive");
    if (!(pip.penalty > 0))
      throw ContinuumInputError("Contact penalty", "must be positive");
    if (!(pip.wall_thickness > 0))
      throw ContinuumInputError("Pipette wall thickness", "must be positive");
    if (pip.lip == Pipette::Lip::rounded && !(pip.wall_length >= 0.5 * pip.wall_thickness))
      throw ContinuumInputError("Pipette wall length", "must be at least half the wall thickness");
  }

  ContactPoint
  PipetteBoundary::gap(const Point<3> &X, const Tensor<1, 3> &u, double) const
  {
    ContactPoint   c;
    const Point<3> x  = pip.linearized ? X : X + u;
    const double   dx = x[0] - pip.axis_point[0], dy = x[1] - pip.axis_point[1];
    double         r = std::hypot(dx, dy);
    const double   z = X[2] + u[2];
    if (pip.lip == Pipette::Lip::rounded)
      {
        // One capsule (lip and inner wall) with a smooth normal. The radial position: reference
        // radius plus the radial displacement (small strain) or the displaced radius.
        Tensor<1, 3> er;
        if (r > 1e-14)
          {
            er[0] = dx / r;
            er[1] = dy / r;
          }
        if (pip.linearized)
          r += u * er;
        const LipGap g = rounded_lip_gap(pip, r, z);
        if (g.gap >= 0)
          return c;
        c.depth     = -g.gap;
        c.normal    = g.normal_r * er;
        c.normal[2] = g.normal_z;
        c.on_wall   = g.on_wall;
        // dn/dx: the normal turns in the (r, z) plane about the lip's end (its tangent t there),
        // and, for the displaced radius, with e_r about the axis (hoop direction, 1 / r).
        Tensor<1, 3> tangent = g.normal_z * er;
        tangent[2]           = -g.normal_r;
        c.normal_derivative  = g.in_plane_curvature * outer_product(tangent, tangent);
        if (!pip.linearized && r > 1e-14)
          {
            const Tensor<1, 3> hoop({-er[1], er[0], 0.0});
            c.normal_derivative += (g.normal_r / r) * outer_product(hoop, hoop);
          }
        return c;
      }
    const double dz = z - pip.mouth_z;
    const double dr = r - pip.inner_radius;
    // Flat rim: only the rim face (the annulus R_p < r < R_p + wall at the mouth) pushes back,
    // along -z. Choosing between rim and inner wall by the shallower penetration made the normal
    // jump at the inner edge and Newton chatter; the rounded lip replaces that.
    if (dz <= 0 || dr <= 0 || r > pip.inner_radius + pip.wall_thickness)
      return c;
    c.depth     = dz;
    c.normal[2] = -1.0;
    return c;
  }

  bool
  PipetteBoundary::add_surface_traction(const Point<3>     &X,
                                        const Tensor<1, 3> &N,
                                        const double        t,
                                        Tensor<1, 3>       &traction) const
  {
    // Suction: the pressure drop acts on the surface inside the mouth, pulling outward along the
    // surface normal (into the pipette). Where it acts is decided in the reference configuration
    // (small strain): a region that moved with the iterate would make Newton chatter.
    const double r = std::hypot(X[0] - pip.axis_point[0], X[1] - pip.axis_point[1]);
    if (!(r < pip.inner_radius && N[2] > 0))
      return false;
    traction += pip.suction_pressure(t) * N;
    return true;
  }
} // namespace cellmech::continuum
