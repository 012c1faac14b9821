#pragma once
// Thermodynamic observables of one step: kinetic temperature and the pressure tensor from the
// virial, with conservative, dissipative and random parts kept apart, and potential energy per
// force term; for the whole system and per bin (species or region).

#include "particles/core/box.h"
#include "particles/core/particle_system.h"
#include "particles/core/region.h"
#include "particles/forces/force_term.h"

#include <map>
#include <string>
#include <vector>

namespace cellmech::particles
{
  /// A partition of the particles into named bins (at most 255): the whole system, by species, or
  /// inside/outside a region. The bin of each particle is worked out at each observation (particles
  /// move and are reordered).
  class ObservationBins
  {
  public:
    static ObservationBins
    whole_system();
    static ObservationBins
    by_species(const ParticleSystem &system);
    /// Bin 1 = inside the region, bin 0 = outside.
    static ObservationBins
    by_region(const Region &region, const std::string &name);

    std::size_t
    size() const
    {
      return names.size();
    }
    const std::string &
    name(std::size_t b) const
    {
      return names[b];
    }
    bool
    is_whole_system() const
    {
      return kind == Kind::whole;
    }

    /// The bin of every particle in the current order.
    void
    assign(const ParticleSystem &system, std::vector<std::uint8_t> &bin_of) const;

  private:
    enum class Kind
    {
      whole,
      species,
      region
    };
    Kind                     kind = Kind::whole;
    Region                   region;
    std::vector<std::string> names;
  };

  struct BinObservables
  {
    std::string     name;
    std::size_t     n_particles = 0;
    double          temperature = 0;
    SymmetricTensor kinetic{};   ///< sum m v_a v_b (peculiar velocities under Lees-Edwards)
    VirialTally     potential{}; ///< virial parts and potential energy of all terms
    /// Pressure tensor: (kinetic + conservative + dissipative + random) / V, V = box volume.
    SymmetricTensor
    pressure_tensor(double volume) const;
    double
    pressure(double volume) const;
  };

  struct Observables
  {
    double                        time   = 0;
    std::uint64_t                 step   = 0;
    double                        volume = 0;
    std::vector<BinObservables>   bins;
    std::map<std::string, double> term_energy; ///< potential energy per force term (whole system)

    /// The whole system (sum over bins; the temperature uses the system's degrees of freedom).
    BinObservables total;

    /// Sum of term_energy: the potential energy of every force term.
    double
    potential_energy() const;
  };

  /// Kinetic parts (temperature, kinetic tensor) of the bins; the potential parts are filled by the
  /// engine from the force terms' tallies.
  void
  compute_kinetic_observables(const ParticleSystem            &system,
                              const Box                       &box,
                              const ObservationBins           &bins,
                              const std::vector<std::uint8_t> &bin_of,
                              bool                             momentum_conserved,
                              Observables                     &out);
} // namespace cellmech::particles
