#pragma once
// The suction of a holding micropipette: a pressure difference dP across the membrane cap in the
// bore pulls it in with dP * pi R^2 in all, whatever the cap's shape, shared equally by the chosen
// particles inside the bore region (the bore and `reach` in front of its mouth), along the axis.
// A field of dP a_p on every particle in the bore (a_p the area per membrane particle) would pull
// with a force that grows with the aspirated tongue's area, 2 pi R L dP more for a tongue of
// length L, and so never lets the aspiration settle; this term keeps the total at the pressure's.
// Not conservative (the share depends on how many particles are inside): it tallies no energy.
#include "particles/core/region.h"
#include "particles/forces/force_term.h"

#include <Eigen/Core>

#include <vector>

namespace cellmech::particles
{
  class SuctionForce : public ForceTerm
  {
  public:
    /// The bore: radius `radius`, from `mouth` along `axis` (into the pipette) for `length`; the
    /// region starts `reach` in front of the mouth. `total_force` = dP pi radius^2.
    SuctionForce(std::vector<bool>      acts_on_species,
                 const Eigen::Vector3d &mouth,
                 const Eigen::Vector3d &axis,
                 double                 radius,
                 double                 length,
                 double                 reach,
                 double                 total_force);

    bool
    conserves_momentum() const override
    {
      return false; // the pipette pulls from outside
    }

    std::string
    name() const override
    {
      return "suction";
    }
    void
    compute(const ForceContext &context, ForceBuffer &forces) override;

    /// Particles pulled and the force on each, at the last computed step.
    std::size_t
    particles_pulled() const
    {
      return pulled;
    }
    double
    force_per_particle() const
    {
      return pulled > 0 ? total / static_cast<double>(pulled) : 0.0;
    }
    double
    total_force() const
    {
      return total;
    }

  private:
    std::vector<bool> species_mask;
    Region            bore;
    Eigen::Vector3d   direction;
    double            total;
    std::size_t       pulled = 0;
    std::vector<char> inside;
  };
} // namespace cellmech::particles
