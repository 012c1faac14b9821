#pragma once
// Geometry shared by the membrane terms: dihedral angles and triangle areas with their gradients.
// Separations, tuple positions and the tally of energy and virial are every term's
// (particles/forces/tally.h).

#include "particles/forces/force_term.h"
#include "particles/forces/tally.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstdint>

namespace cellmech::particles::membrane
{
  inline Eigen::Vector3d
  position(const ParticleSystem &s, std::uint32_t i)
  {
    return {s.x[i], s.y[i], s.z[i]};
  }

  /// Signed angle between the outward normals of triangles (a, b, c) and (d, c, b), positive
  /// where the surface is convex (a sphere), and its gradient with respect to a, b, c, d. The
  /// gradient is the torsion gradient of Blondel & Karplus (J. Comput. Chem. 17, 1996), which
  /// stays finite for flat quads.
  inline double
  dihedral_angle(const std::array<Eigen::Vector3d, 4> &r, std::array<Eigen::Vector3d, 4> *grad)
  {
    const Eigen::Vector3d F = r[0] - r[1], G = r[1] - r[2], H = r[3] - r[2];
    const Eigen::Vector3d A = F.cross(G), B = H.cross(G);
    const double          A2 = A.squaredNorm(), B2 = B.squaredNorm(), g = G.norm();
    // theta = pi - phi, phi the torsion angle of (a, b, c, d).
    const double sin_phi = B.cross(A).dot(G) / g;
    const double cos_phi = A.dot(B);
    const double theta   = std::atan2(sin_phi, -cos_phi);
    if (grad)
      {
        const double fg = F.dot(G) / (A2 * g), hg = H.dot(G) / (B2 * g);
        (*grad)[0] = g / A2 * A;
        (*grad)[3] = -g / B2 * B;
        (*grad)[1] = -(g / A2 * A + fg * A - hg * B);
        (*grad)[2] = -(hg * B - fg * A - g / B2 * B);
      }
    return theta;
  }

  /// Area of triangle (a, b, c) and its gradient with respect to the three vertices.
  inline double
  triangle_area(const std::array<Eigen::Vector3d, 3> &r, std::array<Eigen::Vector3d, 3> *grad)
  {
    const Eigen::Vector3d N    = (r[1] - r[0]).cross(r[2] - r[0]);
    const double          norm = N.norm();
    if (grad)
      {
        const Eigen::Vector3d n = N / norm;
        (*grad)[0]              = 0.5 * n.cross(r[2] - r[1]);
        (*grad)[1]              = 0.5 * n.cross(r[0] - r[2]);
        (*grad)[2]              = 0.5 * n.cross(r[1] - r[0]);
      }
    return 0.5 * norm;
  }

  template <std::size_t N>
  void
  add_forces(ForceBuffer                          &forces,
             const std::array<std::uint32_t, N>   &idx,
             const std::array<Eigen::Vector3d, N> &f)
  {
    for (std::size_t k = 0; k < N; ++k)
      forces.add(idx[k], f[k][0], f[k][1], f[k][2]);
  }
} // namespace cellmech::particles::membrane
