#include "cases/cytoskeleton_rheology/oscillatory_shear.h"

#include "cases/common/run_checkpoint.h"
#include "particles/core/region.h"
#include "particles/cytoskeleton/angle_harmonic.h"
#include "particles/cytoskeleton/bond_harmonic.h"
#include "particles/cytoskeleton/dihedral_torsion.h"
#include "particles/forces/external_field.h"
#include "particles/io/hdf5_file.h"
#include "particles/plugins/step_callback.h"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace cellmech::rheology
{
  using namespace cellmech::particles;

  ShearPlates
  make_shear_plates(Engine &engine, double fraction, double wall_force)
  {
    if (!(fraction > 0 && fraction < 0.5))
      throw std::invalid_argument("shear plates: the plate fraction must lie in (0, 0.5)");
    ParticleSystem &system = engine.system();
    const auto      L      = engine.box().lengths();
    const double    height = L[1];
    const double    y_low = fraction * height, y_high = (1 - fraction) * height;
    ShearPlates     plates;
    plates.area = L[0] * L[2];

    // The cut: a tuple whose members lie on both sides of the periodic y boundary would, in the
    // open box, join the bottom to the top of the slab across the whole height.
    const auto in_plate = [&](double y) { return y < y_low || y >= y_high; };
    const auto crosses  = [&](const auto &ids) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      bool   free_member = false;
      for (const auto id : ids)
        {
          const double y = system.y[system.index(id)];
          lo             = std::min(lo, y);
          hi             = std::max(hi, y);
          free_member    = free_member || !in_plate(y);
        }
      const bool crossing = hi - lo > 0.5 * height;
      if (crossing && free_member)
        ++plates.cut_with_free_members;
      return crossing;
    };
    for (const auto &term : engine.force_terms())
      {
        if (auto *b = dynamic_cast<cytoskeleton::BondHarmonic *>(term.get()))
          plates.cut_bonds +=
              b->remove_bonds_if([&](std::size_t k) { return crosses(b->bonds().ids(k)); });
        else if (auto *a = dynamic_cast<cytoskeleton::AngleHarmonic *>(term.get()))
          plates.cut_angles +=
              a->remove_angles_if([&](std::size_t k) { return crosses(a->angles().ids(k)); });
        else if (auto *d = dynamic_cast<cytoskeleton::DihedralTorsion *>(term.get()))
          plates.cut_dihedrals +=
              d->remove_dihedrals_if([&](std::size_t k) { return crosses(d->dihedrals().ids(k)); });
      }
    const auto &periodic = engine.box().periodic();
    engine.box()         = Box(L, {{periodic[0], false, periodic[2]}});

    double bottom_sum = 0, top_sum = 0;
    for (std::size_t i = 0; i < system.size(); ++i)
      if (system.y[i] < y_low)
        {
          plates.bottom_ids.push_back(system.id[i]);
          bottom_sum += system.y[i];
        }
      else if (system.y[i] >= y_high)
        {
          plates.top_ids.push_back(system.id[i]);
          top_sum += system.y[i];
        }
    if (plates.bottom_ids.empty() || plates.top_ids.empty())
      throw std::invalid_argument("shear plates: a plate would hold no particle (fraction too "
                                  "small for the sample)");
    plates.bottom_height = bottom_sum / static_cast<double>(plates.bottom_ids.size());
    plates.top_height    = top_sum / static_cast<double>(plates.top_ids.size());
    plates.gap           = plates.top_height - plates.bottom_height;
    engine.add_rigid_body(RigidBody(ShearPlates::bottom_name,
                                    plates.bottom_ids,
                                    system,
                                    PrescribedMotion::fixed(),
                                    Eigen::Vector3d(0.5 * L[0], plates.bottom_height, 0.5 * L[2])));
    engine.add_rigid_body(RigidBody(ShearPlates::top_name,
                                    plates.top_ids,
                                    system,
                                    PrescribedMotion::fixed(),
                                    Eigen::Vector3d(0.5 * L[0], plates.top_height, 0.5 * L[2])));

    if (wall_force > 0)
      {
        const std::vector<bool> all(system.species_table().size(), true);
        const double            far = 1e9;
        engine.add_force_term(std::make_unique<ExternalField>(
            all,
            Region::block(Eigen::Vector3d(-far, -far, -far), Eigen::Vector3d(far, y_low, far)),
            ExternalField::Shape::uniform,
            Eigen::Vector3d(0, wall_force, 0),
            Eigen::Vector3d::UnitY(),
            0.0));
        engine.add_force_term(std::make_unique<ExternalField>(
            all,
            Region::block(Eigen::Vector3d(-far, y_high, -far), Eigen::Vector3d(far, far, far)),
            ExternalField::Shape::uniform,
            Eigen::Vector3d(0, -wall_force, 0),
            Eigen::Vector3d::UnitY(),
            0.0));
      }
    engine.setup();
    return plates;
  }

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
                const std::function<void(unsigned long long, unsigned long long)> &on_step,
                RunCheckpoint                                                     *checkpoint)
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

    ParticleSystem    &system = engine.system();
    const ShearPlates *plates = protocol.plates;
    const double       omega  = 2 * M_PI * frequency;
    system.time               = 0;
    if (plates)
      {
        // The top plate's path: gap * gamma(t) along x, the ramps included, held at its last
        // point (zero displacement after the stop ramp) once the run is over.
        const double spacing = 1.0 / (frequency * protocol.plate_path_points_per_cycle);
        const auto   n_points =
            static_cast<std::size_t>(std::ceil(static_cast<double>(total) * dt / spacing)) + 2;
        std::vector<double>          times;
        std::vector<Eigen::Vector3d> points;
        times.reserve(n_points);
        points.reserve(n_points);
        for (std::size_t k = 0; k < n_points; ++k)
          {
            const double t = static_cast<double>(k) * spacing;
            times.push_back(t);
            points.emplace_back(plates->gap * amplitude(t) * std::sin(omega * t), 0.0, 0.0);
          }
        const auto &L = engine.box().lengths();
        engine.set_body_motion(ShearPlates::top_name,
                               PrescribedMotion::path(std::move(times), std::move(points)),
                               Eigen::Vector3d(0.5 * L[0], plates->top_height, 0.5 * L[2]),
                               0.0);
      }
    else
      engine.box().set_lees_edwards(LeesEdwardsMode::oscillatory, 0, amplitude(0), frequency);
    engine.setup();

    FrequencyResult r;
    r.frequency                  = frequency;
    const double volume          = engine.box().volume();
    const double at_rest         = plates ? plates->bottom_height : protocol.profile_origin;
    double       temperature_sum = 0;
    // Plates: the top plate's x-force of every step since the last sample, and their times.
    double       force_sum = 0, time_sum = 0;
    unsigned int summed = 0;
    // The amplitude of the coming step at its midpoint (the box is read at both ends of it): set
    // before the first step and after each one.
    auto set_amplitude = [&]() {
      if (!plates)
        engine.box().set_lees_edwards(
            LeesEdwardsMode::oscillatory, 0, amplitude(system.time + 0.5 * dt), frequency);
    };
    auto sample_step = [&](PluginContext &ctx, const unsigned long long s) {
      const bool sample = s <= driven && s % static_cast<unsigned long long>(sample_every) == 0;
      if (plates)
        {
          force_sum += engine.rigid_body(ShearPlates::top_name).force()[0];
          time_sum += system.time;
          ++summed;
        }
      if (!sample)
        {
          if (on_step)
            on_step(s, total);
          return;
        }
      double t = system.time, strain = 0, stress = 0, rate = 0;
      if (plates)
        {
          t         = time_sum / summed;
          strain    = engine.rigid_body(ShearPlates::top_name).displacement(t)[0] / plates->gap;
          stress    = -force_sum / summed / plates->area;
          rate      = amplitude(t) * omega * std::cos(omega * t);
          force_sum = time_sum = 0;
          summed               = 0;
        }
      else
        {
          strain = engine.box().shear_strain(t);
          stress = -ctx.observables->total.pressure_tensor(volume)[3];
          rate   = engine.box().shear_strain_rate(t);
        }
      if (t >= t_fit)
        {
          r.time.push_back(t);
          r.strain.push_back(strain);
          r.stress.push_back(stress);
          double      ekin = 0;
          std::size_t n    = 0;
          for (std::size_t i = 0; i < system.size(); ++i)
            if (system.mobility[i] == Mobility::dynamic)
              {
                const double ux = system.vx[i] - rate * (system.y[i] - at_rest);
                ekin += (ux * ux + system.vy[i] * system.vy[i] + system.vz[i] * system.vz[i]) /
                        system.inverse_mass(i);
                ++n;
              }
          temperature_sum += n ? ekin / (3.0 * n) : 0.0;
        }
      if (on_step)
        on_step(s, total);
    };
    auto *sampler = engine.attach(
        std::make_unique<StepCallback>("oscillatory shear sampling",
                                       plates ? 0u : static_cast<unsigned int>(sample_every),
                                       sample_step));
    // The box's oscillation is not in the engine's checkpoint: a snapshot is read into the box
    // of its time, so that the neighbour list is rebuilt with the images the run had.
    if (checkpoint)
      checkpoint->set_state(
          [&engine](const std::filesystem::path &prefix) {
            engine.write_checkpoint(prefix.string() + "_particles.h5");
          },
          [&](const std::filesystem::path &prefix) {
            const std::string file = prefix.string() + "_particles.h5";
            if (!plates)
              {
                const double t =
                    io::Hdf5File(file, io::Hdf5File::Mode::read).read_double_attribute("time");
                engine.box().set_lees_edwards(
                    LeesEdwardsMode::oscillatory, 0, amplitude(t + 0.5 * dt), frequency);
              }
            engine.read_checkpoint(file);
          });
    const std::array<RunCheckpoint::Tracked, 4> kept{
        track(
            checkpoint,
            "oscillation_sums",
            [&] {
              return std::vector<double>{temperature_sum, force_sum, time_sum, double(summed)};
            },
            [&](const std::vector<double> &v) {
              temperature_sum = v.at(0), force_sum = v.at(1), time_sum = v.at(2);
              summed = static_cast<unsigned int>(v.at(3));
            }),
        track(checkpoint, "oscillation_time", r.time),
        track(checkpoint, "oscillation_strain", r.strain),
        track(checkpoint, "oscillation_stress", r.stress)};
    run_phase(checkpoint,
              "oscillation at f = " + std::to_string(frequency),
              total,
              [&](auto done, auto steps, const auto &hook) {
                // Before the first step: of a fresh phase, or of one continued from a checkpoint.
                set_amplitude();
                unsigned long long taken = done;
                return engine.run(steps - done, [&](Engine &) {
                  set_amplitude();
                  hook(++taken);
                });
              });
    engine.remove_plugin(sampler);
    if (checkpoint)
      checkpoint->set_engine(engine);
    r.steps = total;
    if (r.time.size() < 8)
      throw std::invalid_argument("oscillatory shear: fewer than 8 samples in the fitted cycles");
    r.temperature = temperature_sum / r.time.size();
    r.fit         = analysis::fit_sinusoid(r.time, r.stress, omega, true);
    r.modulus     = analysis::complex_modulus(r.fit, protocol.strain_amplitude);
    // Leave the box at rest for whatever follows (the top plate is at the end of its path, at
    // rest).
    if (!plates)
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
