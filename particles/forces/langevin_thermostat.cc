#include "particles/forces/langevin_thermostat.h"

#include "particles/core/random.h"

#include <Random123/philox.h>

#include <cmath>
#include <deal.II/base/parameter_handler.h>
#include <stdexcept>

namespace cellmech::particles
{
  void
  LangevinThermostat::Parameters::declare_parameters(dealii::ParameterHandler &prm,
                                                     const std::string        &default_friction,
                                                     const std::string        &role)
  {
    prm.declare_entry("Friction",
                      default_friction,
                      dealii::Patterns::Double(0.0),
                      "[mass/time] Langevin friction zeta (kBT of Pair DPD; 0: none) " + role);
  }

  void
  LangevinThermostat::Parameters::parse_parameters(const dealii::ParameterHandler &prm)
  {
    friction = prm.get_double("Friction");
  }

  LangevinThermostat::LangevinThermostat(std::vector<bool> acts_on_species,
                                         const Parameters &parameters)
      : species_mask(std::move(acts_on_species))
      , prm(parameters)
  {
    set_friction(prm.friction);
    if (!(prm.kBT >= 0))
      throw std::invalid_argument("langevin thermostat: kBT must not be negative");
  }

  void
  LangevinThermostat::set_friction(double friction)
  {
    if (!(friction >= 0))
      throw std::invalid_argument("langevin thermostat: the friction must not be negative");
    prm.friction = friction;
  }

  void
  LangevinThermostat::compute(const ForceContext &context, ForceBuffer &forces)
  {
    if (prm.friction == 0)
      return;
    const ParticleSystem &s = context.system;
    const KernelState    &k = context.kernel_state;
    // The random force of one step has variance 2 zeta kBT / dt per component (fluctuation-
    // dissipation for a force held constant over the step).
    const double sigma = std::sqrt(2 * prm.friction * prm.kBT / context.time_step);
    const r123::Philox4x32::key_type key = {
        {stream_key(context.seed, context.step, RandomStream::langevin), 0x4C414E47u}};
    const std::size_t n = s.size();
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i)
      {
        if (!species_mask[s.species[i]] || s.mobility[i] != Mobility::dynamic)
          continue;
        // Keyed on the particle's id, so the draw is the same for any thread count or ordering.
        const r123::Philox4x32::ctr_type c    = {{s.id[i], 0, 0, 0}};
        const auto                       bits = r123::Philox4x32()(c, key);
        // The velocity the other dissipative forces see (Groot-Warren prediction).
        const float *u = k.velocity(i);
        forces.add(i,
                   -prm.friction * u[0] + sigma * unit_variance_uniform(bits[0]),
                   -prm.friction * u[1] + sigma * unit_variance_uniform(bits[1]),
                   -prm.friction * u[2] + sigma * unit_variance_uniform(bits[2]));
      }
  }
} // namespace cellmech::particles
