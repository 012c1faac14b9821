#pragma once
// Forces on chosen particles that are set from outside between steps: the tether and reaction
// forces of a particle-continuum coupling, a user's prescribed loads (LAMMPS's fix setforce /
// fix addforce with per-atom values). Whoever sets them may give each particle's energy too (a
// tether's spring energy); the virial is W_ab = x_a F_b with the unwrapped position x, as LAMMPS
// tallies an external force. The forces act from outside, so the term does not conserve momentum.
// The set forces are term state: a checkpoint holds them and a restart continues with them.

#include "particles/forces/force_term.h"

#include <cstdint>
#include <string>
#include <vector>

namespace cellmech::particles
{
  class ExternalParticleForces : public ForceTerm
  {
  public:
    explicit ExternalParticleForces(std::string term_name = "external particle forces");

    std::string
    name() const override
    {
      return term_name;
    }

    bool
    conserves_momentum() const override
    {
      return false;
    }

    /// Replaces the forces: particle `ids[k]` gets (forces[3k], forces[3k + 1], forces[3k + 2])
    /// and, if `energies` is not empty, the energy energies[k]. Throws std::invalid_argument on
    /// sizes that do not match or an id given twice.
    void
    set(std::vector<std::uint32_t> ids,
        std::vector<double>        forces,
        std::vector<double>        energies = {});

    /// No forces until the next set().
    void
    clear();

    const std::vector<std::uint32_t> &
    ids() const
    {
      return particle_ids;
    }
    const std::vector<double> &
    forces() const
    {
      return particle_forces;
    }

    void
    compute(const ForceContext &context, ForceBuffer &forces) override;

    void
    write_state(io::Hdf5File &file, const std::string &group) const override;
    void
    read_state(const io::Hdf5File &file, const std::string &group) override;

  private:
    std::string                term_name;
    std::vector<std::uint32_t> particle_ids;
    std::vector<double>        particle_forces;   ///< 3 per id
    std::vector<double>        particle_energies; ///< 1 per id, or empty
  };
} // namespace cellmech::particles
