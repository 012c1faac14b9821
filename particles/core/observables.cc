#include "particles/core/observables.h"

#include <stdexcept>

namespace cellmech::particles
{
  ObservationBins
  ObservationBins::whole_system()
  {
    ObservationBins b;
    b.names = {"all"};
    return b;
  }

  ObservationBins
  ObservationBins::by_species(const ParticleSystem &system)
  {
    ObservationBins b;
    b.kind = Kind::species;
    for (std::size_t s = 0; s < system.species_table().size(); ++s)
      b.names.push_back(system.species_table().name(static_cast<SpeciesIndex>(s)));
    return b;
  }

  ObservationBins
  ObservationBins::by_region(const Region &region, const std::string &name)
  {
    ObservationBins b;
    b.kind   = Kind::region;
    b.region = region;
    b.names  = {"outside " + name, name};
    return b;
  }

  void
  ObservationBins::assign(const ParticleSystem &system, std::vector<std::uint8_t> &bin_of) const
  {
    switch (kind)
      {
        case Kind::whole:
          bin_of.clear();
          return;
        case Kind::species:
          bin_of.assign(system.species.begin(), system.species.end());
          return;
        case Kind::region:
          bin_of.resize(system.size());
          for (std::size_t i = 0; i < system.size(); ++i)
            bin_of[i] = region.contains(system.x[i], system.y[i], system.z[i]) ? 1 : 0;
          return;
      }
  }

  SymmetricTensor
  BinObservables::pressure_tensor(double volume) const
  {
    SymmetricTensor p{};
    for (unsigned int c = 0; c < 6; ++c)
      p[c] = (kinetic[c] + potential.conservative[c] + potential.dissipative[c] +
              potential.random[c]) /
             volume;
    return p;
  }

  double
  Observables::potential_energy() const
  {
    double e = 0;
    for (const auto &t : term_energy)
      e += t.second;
    return e;
  }

  double
  BinObservables::pressure(double volume) const
  {
    const auto p = pressure_tensor(volume);
    return (p[0] + p[1] + p[2]) / 3.0;
  }

  void
  compute_kinetic_observables(const ParticleSystem            &s,
                              const Box                       &box,
                              const ObservationBins           &bins,
                              const std::vector<std::uint8_t> &bin_of,
                              bool                             momentum_conserved,
                              Observables                     &out)
  {
    const std::size_t nb = bins.size();
    out.bins.resize(nb);
    std::vector<double> twice_kinetic(nb, 0.0);
    const bool          le         = box.lees_edwards_mode() != LeesEdwardsMode::none;
    const double        shear_rate = le ? box.shear_strain_rate(out.time) : 0.0;
    const double        y_center   = 0.5 * box.lengths()[1];
    for (std::size_t b = 0; b < nb; ++b)
      {
        out.bins[b].name        = bins.name(b);
        out.bins[b].n_particles = 0;
        out.bins[b].kinetic     = {};
      }
    std::size_t n_dynamic = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
      {
        if (s.mobility[i] != Mobility::dynamic)
          continue;
        ++n_dynamic;
        const std::size_t b = bin_of.empty() ? 0 : bin_of[i];
        const double      m = 1.0 / s.inverse_mass(i);
        // Under shear the temperature is that of the motion relative to the imposed linear profile.
        const double u = s.vx[i] - shear_rate * (s.y[i] - y_center);
        const double v = s.vy[i], w = s.vz[i];
        auto        &k = out.bins[b].kinetic;
        k[0] += m * u * u;
        k[1] += m * v * v;
        k[2] += m * w * w;
        k[3] += m * u * v;
        k[4] += m * u * w;
        k[5] += m * v * w;
        ++out.bins[b].n_particles;
      }
    out.total             = BinObservables{};
    out.total.name        = "all";
    out.total.n_particles = n_dynamic;
    for (auto &bin : out.bins)
      {
        for (unsigned int c = 0; c < 6; ++c)
          out.total.kinetic[c] += bin.kinetic[c];
        const double dof = 3.0 * static_cast<double>(bin.n_particles);
        bin.temperature  = dof > 0 ? (bin.kinetic[0] + bin.kinetic[1] + bin.kinetic[2]) / dof : 0.0;
      }
    // Total momentum is conserved in a periodic box with pair forces only: three fewer free
    // degrees.
    const double dof = 3.0 * static_cast<double>(n_dynamic) - (momentum_conserved ? 3.0 : 0.0);
    out.total.temperature =
        dof > 0 ? (out.total.kinetic[0] + out.total.kinetic[1] + out.total.kinetic[2]) / dof : 0.0;
    out.volume = box.volume();
  }
} // namespace cellmech::particles
