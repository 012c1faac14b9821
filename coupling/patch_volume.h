#pragma once
// The volume constraint of a coupled cell (coupling/patch_constraint.h): the cap's part of the
// enclosed volume over the cell centre o,
//
//   V_p = sum_t alpha_t (x_a - o) . ((x_b - o) x (x_c - o)) / 6,
//
// held with the membrane's k_v together with the ball's part under one pressure.

#include "coupling/patch_constraint.h"

namespace cellmech::coupling
{
  class PatchVolume : public PatchConstraint
  {
  public:
    PatchVolume(const std::vector<std::array<std::uint32_t, 3>> &triangles,
                const particles::ParticleSystem                 &system,
                const particles::Box                            &box,
                const HandshakeZone                             &zone,
                const Eigen::Vector3d                           &origin,
                double                                           kv,
                particles::Blending blending = particles::Blending::energy)
        : PatchConstraint(triangles, system, box, zone, origin, kv, "coupled_volume", blending)
    {
    }

    std::string
    name() const override
    {
      return "coupled volume";
    }
    /// The pressure acts across an open cap: the forces on the particles alone do not sum to
    /// zero (the ball takes the rest).
    bool
    conserves_momentum() const override
    {
      return false;
    }

  protected:
    double
    triangle_measure(const std::array<Eigen::Vector3d, 3> &r,
                     std::array<Eigen::Vector3d, 3>       *grad) const override
    {
      if (grad)
        {
          (*grad)[0] = r[1].cross(r[2]) / 6;
          (*grad)[1] = r[2].cross(r[0]) / 6;
          (*grad)[2] = r[0].cross(r[1]) / 6;
        }
      return r[0].dot(r[1].cross(r[2])) / 6;
    }
  };
} // namespace cellmech::coupling
