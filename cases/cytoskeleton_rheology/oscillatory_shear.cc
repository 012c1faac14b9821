#include "cases/cytoskeleton_rheology/oscillatory_shear.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace cellmech::rheology
{
  using namespace cellmech::particles;

  std::vector<std::uint32_t>
  immobilize_bottom(ParticleSystem &system, double fraction, double height)
  {
    std::vector<std::uint32_t> ids;
    for (std::size_t i = 0; i < system.size(); ++i)
      if (system.y[i] < fraction * height)
        {
          system.set_mobility(static_cast<std::uint32_t>(i), Mobility::driven);
          system.vx[i] = system.vy[i] = system.vz[i] = 0;
          ids.push_back(system.id[i]);
        }
    return ids;
  }

  FrequencyResult
  run_frequency(Engine                                                            &engine,
                double                                                             frequency,
                const OscillationProtocol                                         &protocol,
                const std::function<void(unsigned long long, unsigned long long)> &on_step)
  {
    if (!(frequency > 0))
      throw std::invalid_argument("oscillatory shear: the frequency must be positive");
    const double dt              = engine.time_step();
    const auto   steps_per_cycle = std::max<long long>(1, std::llround(1.0 / (frequency * dt)));
    const auto sample_every = std::max<long long>(1, steps_per_cycle / protocol.samples_per_cycle);
    if (protocol.ramp_cycles > protocol.discard_cycles)
      throw std::invalid_argument("oscillatory shear: the start-up ramp must lie within the "
                                  "discarded cycles");
    const unsigned long long driven =
        static_cast<unsigned long long>(steps_per_cycle) * protocol.cycles;
    const unsigned long long total =
        driven + static_cast<unsigned long long>(steps_per_cycle) * protocol.ramp_cycles;
    const double t_fit  = protocol.discard_cycles / frequency;
    const double t_ramp = protocol.ramp_cycles / frequency;
    const double t_stop = static_cast<double>(driven) * dt;
    // Amplitude at time t: gamma0 inside, sin^2 ramps at both ends. The box's rate omits the
    // envelope's own derivative (at most pi / (2 ramp_cycles) / (2 pi) = 25 % of the rate for one
    // ramp cycle), inside the ramps only, which are not fitted.
    const auto amplitude = [&](double t) {
      double envelope = 1;
      if (protocol.ramp_cycles > 0 && t < t_ramp)
        envelope = std::pow(std::sin(0.5 * M_PI * t / t_ramp), 2);
      else if (protocol.ramp_cycles > 0 && t > t_stop)
        envelope = std::pow(std::cos(0.5 * M_PI * std::min(1.0, (t - t_stop) / t_ramp)), 2);
      return protocol.strain_amplitude * envelope;
    };

    ParticleSystem &system = engine.system();
    system.time            = 0;
    engine.box().set_lees_edwards(LeesEdwardsMode::oscillatory, 0, amplitude(0), frequency);
    engine.setup();

    FrequencyResult r;
    r.frequency         = frequency;
    const double volume = engine.box().volume();
    Observables  obs;
    double       temperature_sum = 0;
    for (unsigned long long s = 1; s <= total; ++s)
      {
        // The amplitude of this step at its midpoint (the box is read at both ends of it).
        engine.box().set_lees_edwards(
            LeesEdwardsMode::oscillatory, 0, amplitude(system.time + 0.5 * dt), frequency);
        const bool sample = s <= driven && s % static_cast<unsigned long long>(sample_every) == 0;
        engine.step(sample ? &obs : nullptr);
        if (sample && system.time >= t_fit)
          {
            r.time.push_back(system.time);
            r.strain.push_back(engine.box().shear_strain(system.time));
            r.stress.push_back(-obs.total.pressure_tensor(volume)[3]);
            const double rate = engine.box().shear_strain_rate(system.time);
            double       ekin = 0;
            std::size_t  n    = 0;
            for (std::size_t i = 0; i < system.size(); ++i)
              if (system.mobility[i] == Mobility::dynamic)
                {
                  const double ux = system.vx[i] - rate * (system.y[i] - protocol.profile_origin);
                  ekin += (ux * ux + system.vy[i] * system.vy[i] + system.vz[i] * system.vz[i]) /
                          system.inverse_mass(i);
                  ++n;
                }
            temperature_sum += n ? ekin / (3.0 * n) : 0.0;
          }
        if (on_step)
          on_step(s, total);
      }
    r.steps = total;
    if (r.time.size() < 8)
      throw std::invalid_argument("oscillatory shear: fewer than 8 samples in the fitted cycles");
    r.temperature = temperature_sum / r.time.size();
    r.fit         = analysis::fit_sinusoid(r.time, r.stress, 2 * M_PI * frequency, true);
    r.modulus     = analysis::complex_modulus(r.fit, protocol.strain_amplitude);
    // Leave the box at rest for whatever follows.
    engine.box().set_lees_edwards(LeesEdwardsMode::none, 0, 0, 0);
    return r;
  }

  Spectrum
  analyse_spectrum(std::vector<FrequencyResult> results)
  {
    Spectrum s;
    if (results.empty())
      return s;
    std::sort(results.begin(), results.end(), [](const auto &a, const auto &b) {
      return a.frequency < b.frequency;
    });
    s.storage_low_frequency = results.front().modulus.storage;
    s.loss_low_frequency    = results.front().modulus.loss;
    s.crossover_frequency   = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t k = 0; k + 1 < results.size(); ++k)
      {
        const double d0 = results[k].modulus.loss - results[k].modulus.storage;
        const double d1 = results[k + 1].modulus.loss - results[k + 1].modulus.storage;
        if (d0 < 0 && d1 >= 0)
          {
            const double l0       = std::log(results[k].frequency),
                         l1       = std::log(results[k + 1].frequency);
            s.crossover_frequency = std::exp(l0 + (l1 - l0) * (-d0) / (d1 - d0));
            break;
          }
      }
    const std::size_t n = results.size();
    if (n >= 3)
      {
        Eigen::MatrixXd X(n, 3);
        Eigen::VectorXd y(n);
        for (std::size_t k = 0; k < n; ++k)
          {
            const double lf = std::log(results[k].frequency);
            X(k, 0) = 1, X(k, 1) = lf, X(k, 2) = lf * lf;
            y(k) = std::log(std::max(results[k].modulus.magnitude, 1e-300));
          }
        const Eigen::Vector3d c   = X.colPivHouseholderQr().solve(y);
        s.high_frequency_exponent = c(1) + 2 * c(2) * std::log(results.back().frequency);
      }
    else if (n == 2)
      s.high_frequency_exponent =
          std::log(results[1].modulus.magnitude / results[0].modulus.magnitude) /
          std::log(results[1].frequency / results[0].frequency);
    return s;
  }
} // namespace cellmech::rheology
