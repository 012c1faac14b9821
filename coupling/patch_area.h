#pragma once
// The area constraint of a coupled cell (coupling/patch_constraint.h): the cap's part of the
// membrane's total area, A_p = sum_t alpha_t A_t, held with the membrane's global k_a together
// with the ball's part under one tension. The local k_d of the cap's triangles is the weighted
// membrane area term's (particles/membrane/membrane_area.h); the ball's surface membrane carries
// it there (2 mu0 + k_d, docs/coupling.md).

#include "coupling/patch_constraint.h"
#include "particles/membrane/membrane_geometry.h"

namespace cellmech::coupling
{
  class PatchArea : public PatchConstraint
  {
  public:
    PatchArea(const std::vector<std::array<std::uint32_t, 3>> &triangles,
              const particles::ParticleSystem                 &system,
              const particles::Box                            &box,
              const HandshakeZone                             &zone,
              const Eigen::Vector3d                           &origin,
              double                                           ka,
              particles::Blending blending = particles::Blending::energy)
        : PatchConstraint(triangles, system, box, zone, origin, ka, "coupled_area", blending)
    {
    }

    std::string
    name() const override
    {
      return "coupled area";
    }
    /// Each triangle's area gradient sums to zero and has no moment: the forces conserve
    /// momentum, unlike the volume's pressure across an open cap, unless force blending weighs
    /// the corners apart.
    bool
    conserves_momentum() const override
    {
      return blending() == particles::Blending::energy;
    }

  protected:
    double
    triangle_measure(const std::array<Eigen::Vector3d, 3> &r,
                     std::array<Eigen::Vector3d, 3>       *grad) const override
    {
      return particles::membrane::triangle_area(r, grad);
    }
  };
} // namespace cellmech::coupling
