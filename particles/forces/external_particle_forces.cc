#include "particles/forces/external_particle_forces.h"

#include <algorithm>
#include <stdexcept>

namespace cellmech::particles
{
  ExternalParticleForces::ExternalParticleForces(std::string name)
      : term_name(std::move(name))
  {
  }

  void
  ExternalParticleForces::set(std::vector<std::uint32_t> ids,
                              std::vector<double>        forces,
                              std::vector<double>        energies)
  {
    if (forces.size() != 3 * ids.size())
      throw std::invalid_argument(term_name + ": " + std::to_string(forces.size()) +
                                  " force components for " + std::to_string(ids.size()) +
                                  " particles (3 each expected)");
    if (!energies.empty() && energies.size() != ids.size())
      throw std::invalid_argument(term_name + ": " + std::to_string(energies.size()) +
                                  " energies for " + std::to_string(ids.size()) + " particles");
    std::vector<std::uint32_t> sorted = ids;
    std::sort(sorted.begin(), sorted.end());
    if (const auto twice = std::adjacent_find(sorted.begin(), sorted.end()); twice != sorted.end())
      throw std::invalid_argument(term_name + ": particle " + std::to_string(*twice) +
                                  " given twice");
    particle_ids      = std::move(ids);
    particle_forces   = std::move(forces);
    particle_energies = std::move(energies);
  }

  void
  ExternalParticleForces::clear()
  {
    particle_ids.clear();
    particle_forces.clear();
    particle_energies.clear();
  }

  void
  ExternalParticleForces::compute(const ForceContext &context, ForceBuffer &forces)
  {
    const ParticleSystem &s        = context.system;
    const auto           &L        = context.box.lengths();
    const double          le       = context.box.lees_edwards_mode() != LeesEdwardsMode::none
                                         ? context.box.image_offset(context.time)
                                         : 0.0;
    const int             ab[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
    for (std::size_t k = 0; k < particle_ids.size(); ++k)
      {
        if (particle_ids[k] >= s.size())
          throw std::invalid_argument(term_name + ": no particle with id " +
                                      std::to_string(particle_ids[k]) + " (the system has " +
                                      std::to_string(s.size()) + ")");
        const std::size_t i = s.index(particle_ids[k]);
        const double     *f = particle_forces.data() + 3 * k;
        forces.add(i, f[0], f[1], f[2]);
        if (!context.tallies)
          continue;
        // Unwrapped: the virial of a force from outside depends on where the particle is, not on
        // which image of the box holds it.
        const double x[3] = {s.x[i] + s.image_x[i] * L[0] + s.image_y[i] * le,
                             s.y[i] + s.image_y[i] * L[1],
                             s.z[i] + s.image_z[i] * L[2]};
        VirialTally &t    = (*context.tallies)[context.bin_of ? (*context.bin_of)[i] : 0];
        if (!particle_energies.empty())
          t.energy += particle_energies[k];
        for (int c = 0; c < 6; ++c)
          t.conservative[c] += x[ab[c][0]] * f[ab[c][1]];
      }
  }

  void
  ExternalParticleForces::write_state(io::Hdf5File &file, const std::string &group) const
  {
    file.write(group + "ids", particle_ids);
    file.write(group + "forces", particle_forces);
    file.write(group + "energies", particle_energies);
  }

  void
  ExternalParticleForces::read_state(const io::Hdf5File &file, const std::string &group)
  {
    set(file.read<std::uint32_t>(group + "ids"),
        file.read<double>(group + "forces"),
        file.read<double>(group + "energies"));
  }
} // namespace cellmech::particles
