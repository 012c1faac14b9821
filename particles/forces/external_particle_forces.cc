#include "particles/forces/external_particle_forces.h"

#include "particles/forces/external_force_helpers.h"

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
    require_distinct_ids(ids, term_name);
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
    const ParticleSystem &s = context.system;
    for (std::size_t k = 0; k < particle_ids.size(); ++k)
      {
        require_particle(s, particle_ids[k], term_name);
        const std::size_t i = s.index(particle_ids[k]);
        const double     *f = particle_forces.data() + 3 * k;
        forces.add(i, f[0], f[1], f[2]);
        if (!context.tallies)
          continue;
        VirialTally &t = (*context.tallies)[context.bin_of ? (*context.bin_of)[i] : 0];
        if (!particle_energies.empty())
          t.energy += particle_energies[k];
        tally_external_virial(t, unwrapped_position(context, i), f);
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
