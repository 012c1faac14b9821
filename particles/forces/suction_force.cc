#include "particles/forces/suction_force.h"

#include <stdexcept>

namespace cellmech::particles
{
  SuctionForce::SuctionForce(std::vector<bool>      acts_on_species,
                             const Eigen::Vector3d &mouth,
                             const Eigen::Vector3d &axis,
                             double                 radius,
                             double                 length,
                             double                 reach,
                             double                 total_force)
      : species_mask(std::move(acts_on_species))
      , bore(Region::cylinder(mouth - reach * axis.normalized(),
                              axis.normalized(),
                              radius,
                              length + reach))
      , direction(axis.normalized())
      , total(total_force)
  {
    if (!(axis.norm() > 0))
      throw std::invalid_argument("suction: the pipette axis must not be zero");
    if (!(radius > 0) || !(length > 0) || !(reach >= 0))
      throw std::invalid_argument("suction: the bore needs a positive radius and length");
  }

  void
  SuctionForce::compute(const ForceContext &context, ForceBuffer &forces)
  {
    const ParticleSystem &s = context.system;
    const std::size_t     n = s.size();
    inside.assign(n, 0);
    std::size_t count = 0;
#pragma omp parallel for reduction(+ : count) schedule(static)
    for (std::size_t i = 0; i < n; ++i)
      if (species_mask[s.species[i]] && s.mobility[i] == Mobility::dynamic &&
          bore.contains(s.x[i], s.y[i], s.z[i]))
        {
          inside[i] = 1;
          ++count;
        }
    pulled = count;
    if (count == 0 || total == 0)
      return;
    const Eigen::Vector3d f = (total / static_cast<double>(count)) * direction;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i)
      if (inside[i])
        forces.add(i, f[0], f[1], f[2]);
  }
} // namespace cellmech::particles
