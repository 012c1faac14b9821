// The energy and temperature studies of docs/accuracy.md ("Stability"): each particle model of
// the project, built from the library as its case builds it and with the parameters of its small
// scene, run without the cases' protocols:
//
//   fluid     tests/regression/dpd_fluid_small.prm: the Groot-Warren fluid, 6^3 box, 648 particles
//   membrane  cases/indentation/indentation_small.prm's membrane without the cytoskeleton (R 4,
//             300 vertices: WLC-POW, Kantor bending, area, volume, viscous bonds)
//   network   cases/cytoskeleton_rheology/tiny.prm: 300 beads, 110 ACPs, periodic box 6.2
//   cell      cases/indentation/indentation_small.prm's whole cell (membrane + network + links)
//
// Usage:
//   stability_study nve MODEL STEPS [DT]
//       5000 steps under the model's thermostat, then gamma = sigma = 0 in every pair and viscous
//       bond (NVE), no kinetics: total energy E = U + K every STEPS/100 steps. Prints the drift
//       (least- squares slope of E per particle per time unit), the largest |E - E0| per particle
//       and the rms of K per particle (the scale the drift is measured against).
//   stability_study temperature MODEL DT STEPS bonded|pairs
//       The model's thermostat (its DPD pairs and viscous bonds) on; the mean kinetic temperature
//       over the second half of STEPS against kBT. `pairs` drops every bonded term (the same
//       particles interacting by their DPD pairs only).
//   stability_study check-nve STEPS MODEL:BOUND...
//       nve for each MODEL; fails (exit 1) if the largest |E - E0| per particle exceeds BOUND
//       (in kBT), or on an InstabilityError.
// Default DT: the model's scene (0.01, 5e-4, 5e-4, 5e-4).

#include "cases/common/whole_cell_case.h"
#include "particles/builders/fluid_fill.h"
#include "particles/builders/whole_cell.h"
#include "particles/cytoskeleton/network_generator.h"
#include "particles/engine.h"
#include "particles/forces/pair_dpd.h"

#include <deal.II/base/parameter_handler.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <memory>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

using namespace cellmech::particles;

namespace
{
  const std::string source_dir = CELLMECH_SOURCE_DIR;

  enum class Thermostat
  {
    on,
    off
  };

  enum class Bonds
  {
    kept,
    dropped
  };

  /// A model ready to step: its system, engine and the temperature its thermostat holds.
  struct Model
  {
    std::string                     name;
    std::unique_ptr<ParticleSystem> system;
    std::unique_ptr<Engine>         engine;
    double                          kBT = 1;
  };

  /// "A-B: a/gamma/rc; ..." with every gamma 0 (sigma follows gamma: no random force either).
  std::string
  without_friction(const std::string &interactions)
  {
    return std::regex_replace(
        interactions, std::regex(R"(([-0-9.eE+]+)/([-0-9.eE+]+)/([-0-9.eE+]+))"), "$1/0/$3");
  }

  /// Reads `scene` into `prm` (declared by the caller), skipping what only the case declares.
  void
  read_scene(dealii::ParameterHandler &prm, const std::string &scene)
  {
    prm.parse_input(source_dir + "/" + scene, "", true);
  }

  /// Maxwell-Boltzmann velocities at kBT (unit masses), zero total momentum.
  void
  thermal_velocities(ParticleSystem &system, double kBT, std::uint32_t seed)
  {
    std::mt19937_64                  rng(seed);
    std::normal_distribution<double> normal(0.0, std::sqrt(kBT));
    Eigen::Vector3d                  total = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < system.size(); ++i)
      {
        system.vx[i] = normal(rng), system.vy[i] = normal(rng), system.vz[i] = normal(rng);
        total += Eigen::Vector3d(system.vx[i], system.vy[i], system.vz[i]);
      }
    total /= static_cast<double>(system.size());
    for (std::size_t i = 0; i < system.size(); ++i)
      system.vx[i] -= total[0], system.vy[i] -= total[1], system.vz[i] -= total[2];
  }

  Model
  fluid(double dt, Thermostat thermostat)
  {
    dealii::ParameterHandler prm;
    Engine::Parameters::declare_parameters(prm);
    PairDpd::Parameters::declare_parameters(prm);
    read_scene(prm, "tests/regression/dpd_fluid_small.prm");
    Engine::Parameters engine;
    engine.parse_parameters(prm);
    PairDpd::Parameters pair;
    pair.parse_parameters(prm);
    if (thermostat == Thermostat::off)
      pair.interactions = without_friction(pair.interactions);
    engine.time_step = dt > 0 ? dt : engine.time_step;

    Model        m{"fluid", nullptr, nullptr, pair.kBT};
    SpeciesTable species;
    species.add("fluid", 1.0);
    m.system       = std::make_unique<ParticleSystem>(species);
    const double L = 6;
    fill_block(*m.system,
               0,
               Eigen::Vector3d::Zero(),
               Eigen::Vector3d(L, L, L),
               3.0,
               pair.kBT,
               engine.seed);
    m.engine = std::make_unique<Engine>(*m.system, Box({{L, L, L}}, {{true, true, true}}), engine);
    m.engine->add_force_term(std::make_unique<PairDpd>(pair, species));
    return m;
  }

  Model
  network(double dt, Thermostat thermostat, Bonds bonds)
  {
    dealii::ParameterHandler prm;
    prm.enter_subsection("Network");
    cytoskeleton::NetworkParameters::declare_parameters(prm);
    prm.leave_subsection();
    Engine::Parameters::declare_parameters(prm);
    prm.enter_subsection("Integrator");
    prm.set("Time step", "5e-4");
    prm.leave_subsection();
    PairDpd::Parameters::declare_parameters(prm);
    prm.enter_subsection("Pair DPD"); // cytoskeleton_rheology's Table 2 rows
    prm.set("Interactions",
            "actin-actin: 100/65/0.25; actin-acp: 100/65/0.25; acp-acp: 100/65/0.25");
    prm.leave_subsection();
    read_scene(prm, "cases/cytoskeleton_rheology/tiny.prm");
    cytoskeleton::NetworkParameters parameters;
    prm.enter_subsection("Network");
    parameters.parse_parameters(prm);
    prm.leave_subsection();
    Engine::Parameters engine;
    engine.parse_parameters(prm);
    PairDpd::Parameters pair;
    pair.parse_parameters(prm);
    if (thermostat == Thermostat::off)
      pair.interactions = without_friction(pair.interactions);
    engine.time_step = dt > 0 ? dt : engine.time_step;

    Model        m{"network", nullptr, nullptr, pair.kBT};
    SpeciesTable species;
    species.add("actin", 1.0);
    species.add("acp", 1.0);
    m.system         = std::make_unique<ParticleSystem>(species);
    const double L   = std::cbrt(parameters.n_beads / 1.2578); // the case's default bead density
    const auto   net = cytoskeleton::generate_network(
        *m.system, 0, 1, parameters, cytoskeleton::NetworkDomain::box({{L, L, L}}));
    thermal_velocities(*m.system, pair.kBT, engine.seed);
    m.engine = std::make_unique<Engine>(*m.system, Box({{L, L, L}}, {{true, true, true}}), engine);
    m.engine->add_force_term(std::make_unique<PairDpd>(pair, species));
    if (bonds == Bonds::kept)
      {
        auto terms = cytoskeleton::make_network_terms(net, parameters, 1.0);
        m.engine->add_force_term(std::move(terms.filament_bonds));
        m.engine->add_force_term(std::move(terms.filament_angles));
        m.engine->add_force_term(std::move(terms.acp_bonds));
        m.engine->add_force_term(std::move(terms.acp_angles));
        m.engine->add_force_term(std::move(terms.torsion));
      }
    return m;
  }

  /// The small indentation scene's cell, with or without its cytoskeleton, alone in a closed box.
  Model
  cell(bool with_cytoskeleton, double dt, Thermostat thermostat, Bonds bonds)
  {
    dealii::ParameterHandler prm;
    WholeCellParameters::declare_parameters(prm);
    Engine::Parameters::declare_parameters(prm);
    prm.enter_subsection("Integrator");
    prm.set("Time step", "5e-4");
    prm.leave_subsection();
    PairDpd::Parameters::declare_parameters(prm);
    prm.enter_subsection("Pair DPD");
    prm.set("Interactions", cellmech::table2_interactions({}));
    prm.leave_subsection();
    read_scene(prm, "cases/indentation/indentation_small.prm");
    WholeCellParameters parameters;
    parameters.parse_parameters(prm);
    Engine::Parameters engine;
    engine.parse_parameters(prm);
    PairDpd::Parameters pair;
    pair.parse_parameters(prm);
    parameters.kBT          = pair.kBT;
    parameters.cytoskeleton = with_cytoskeleton;
    // No binding kinetics: they change the bonds, so no energy is conserved across them.
    parameters.acp_kinetics = parameters.link_kinetics = false;
    if (thermostat == Thermostat::off)
      {
        pair.interactions        = without_friction(pair.interactions);
        parameters.viscous.eta_m = 0;
      }
    engine.time_step = dt > 0 ? dt : engine.time_step;

    Model              m{with_cytoskeleton ? "cell" : "membrane", nullptr, nullptr, pair.kBT};
    const SpeciesTable species = whole_cell_species({});
    m.system                   = std::make_unique<ParticleSystem>(species);
    const double L             = 2 * parameters.radius + 4;
    parameters.centre          = Eigen::Vector3d(L / 2, L / 2, L / 2);
    WholeCell wc               = build_whole_cell(*m.system, parameters);
    thermal_velocities(*m.system, pair.kBT, engine.seed);
    m.engine =
        std::make_unique<Engine>(*m.system, Box({{L, L, L}}, {{false, false, false}}), engine);
    m.engine->add_force_term(std::make_unique<PairDpd>(pair, species));
    if (bonds == Bonds::kept)
      install(wc, *m.engine, parameters);
    return m;
  }

  Model
  make_model(const std::string &name, double dt, Thermostat thermostat, Bonds bonds)
  {
    if (name == "fluid")
      return fluid(dt, thermostat);
    if (name == "membrane")
      return cell(false, dt, thermostat, bonds);
    if (name == "network")
      return network(dt, thermostat, bonds);
    if (name == "cell")
      return cell(true, dt, thermostat, bonds);
    throw std::invalid_argument("unknown model '" + name + "' (fluid, membrane, network, cell)");
  }

  double
  kinetic_energy(const Observables &o)
  {
    const auto &k = o.total.kinetic;
    return 0.5 * (k[0] + k[1] + k[2]);
  }

  struct Drift
  {
    double      dt = 0, slope = 0, max_deviation = 0, kinetic_rms = 0, e0 = 0;
    std::size_t n = 0;
  };

  /// Positions, velocities and images of `from` into `to`, particle by particle (same ids).
  void
  copy_state(const ParticleSystem &from, ParticleSystem &to)
  {
    for (std::size_t k = 0; k < from.size(); ++k)
      {
        const std::size_t i = to.index(from.id[k]);
        to.x[i] = from.x[k], to.y[i] = from.y[k], to.z[i] = from.z[k];
        to.vx[i] = from.vx[k], to.vy[i] = from.vy[k], to.vz[i] = from.vz[k];
        to.image_x[i] = from.image_x[k], to.image_y[i] = from.image_y[k];
        to.image_z[i] = from.image_z[k];
      }
  }

  /// Steps under the model's thermostat before an NVE run: the as-built states (a random fluid
  /// fill, stretched cross-links) hold potential energy that would otherwise heat the NVE run
  /// to tens of kBT.
  constexpr std::uint64_t equilibration_steps = 5000;

  /// NVE: total energy per particle sampled 100 times over `steps`, from the state the model's
  /// thermostat reached in `equilibration_steps` (the same model built again without friction;
  /// generation is deterministic, so the ids match).
  Drift
  nve(const std::string &name, std::uint64_t steps, double dt)
  {
    Model warm = make_model(name, dt, Thermostat::on, Bonds::kept);
    warm.engine->setup();
    for (std::uint64_t s = 0; s < equilibration_steps; ++s)
      warm.engine->step();
    Model m = make_model(name, dt, Thermostat::off, Bonds::kept);
    copy_state(*warm.system, *m.system);
    m.engine->setup();
    const double        n = static_cast<double>(m.system->size());
    std::vector<double> t, e;
    double              k2    = 0;
    const std::uint64_t every = std::max<std::uint64_t>(1, steps / 100);
    for (std::uint64_t s = 0; s <= steps; ++s)
      {
        if (s % every == 0)
          {
            Observables o;
            m.engine->observe_now(o);
            const double k = kinetic_energy(o) / n;
            t.push_back(m.system->time);
            e.push_back(o.potential_energy() / n + k);
            k2 += k * k;
          }
        if (s < steps)
          m.engine->step();
      }
    Drift d;
    d.dt      = m.engine->time_step();
    d.n       = m.system->size();
    d.e0      = e.front();
    double tm = 0, em = 0;
    for (std::size_t k = 0; k < t.size(); ++k)
      tm += t[k] / t.size(), em += e[k] / t.size();
    double stt = 0, ste = 0;
    for (std::size_t k = 0; k < t.size(); ++k)
      {
        stt += (t[k] - tm) * (t[k] - tm);
        ste += (t[k] - tm) * (e[k] - em);
        d.max_deviation = std::max(d.max_deviation, std::abs(e[k] - e.front()));
      }
    d.slope       = ste / stt;
    d.kinetic_rms = std::sqrt(k2 / t.size());
    return d;
  }

  void
  print(const std::string &name, std::uint64_t steps, const Drift &d)
  {
    std::cout << std::setprecision(3) << name << ": " << d.n << " particles, dt " << d.dt << ", "
              << steps << " steps: E0 " << d.e0 << " per particle, drift " << d.slope
              << " per particle per time unit, max |E - E0| " << d.max_deviation
              << " per particle (kinetic energy " << d.kinetic_rms << " per particle)\n";
  }

  /// Mean temperature of the second half of `steps`, and its standard error from 10 blocks.
  void
  temperature(const std::string &name, double dt, std::uint64_t steps, Bonds bonds)
  {
    Model m = make_model(name, dt, Thermostat::on, bonds);
    m.engine->setup();
    std::vector<double> samples;
    for (std::uint64_t s = 1; s <= steps; ++s)
      {
        if (s > steps / 2 && s % 10 == 0)
          {
            Observables o;
            m.engine->step(&o);
            samples.push_back(o.total.temperature);
          }
        else
          m.engine->step();
      }
    const std::size_t   blocks = 10, per = samples.size() / blocks;
    std::vector<double> means(blocks, 0.0);
    double              mean = 0;
    for (std::size_t b = 0; b < blocks; ++b)
      {
        for (std::size_t k = 0; k < per; ++k)
          means[b] += samples[b * per + k] / per;
        mean += means[b] / blocks;
      }
    double var = 0;
    for (const double x : means)
      var += (x - mean) * (x - mean) / (blocks - 1);
    std::cout << std::setprecision(4) << name << (bonds == Bonds::kept ? " bonded" : " pairs")
              << ": dt " << m.engine->time_step() << ", " << steps << " steps: T " << mean << " +- "
              << std::sqrt(var / blocks) << " (kBT " << m.kBT << ", " << 100 * (mean / m.kBT - 1)
              << " %)\n";
  }
} // namespace

int
main(int argc, char **argv)
{
  const std::vector<std::string> args(argv + 1, argv + argc);
  try
    {
      if (args.size() >= 3 && args[0] == "nve")
        {
          const std::uint64_t steps = std::stoull(args[2]);
          print(args[1], steps, nve(args[1], steps, args.size() > 3 ? std::stod(args[3]) : 0));
          return 0;
        }
      if (args.size() == 5 && args[0] == "temperature")
        {
          temperature(args[1],
                      std::stod(args[2]),
                      std::stoull(args[3]),
                      args[4] == "pairs" ? Bonds::dropped : Bonds::kept);
          return 0;
        }
      if (args.size() >= 3 && args[0] == "check-nve")
        {
          const std::uint64_t steps = std::stoull(args[1]);
          bool                ok    = true;
          for (std::size_t k = 2; k < args.size(); ++k)
            {
              const auto        colon = args[k].find(':');
              const std::string name  = args[k].substr(0, colon);
              const double      bound = std::stod(args[k].substr(colon + 1));
              const Drift       d     = nve(name, steps, 0);
              print(name, steps, d);
              if (!(d.max_deviation <= bound))
                {
                  std::cout << "FAIL: " << name << ": max |E - E0| " << d.max_deviation
                            << " per particle above " << bound << "\n";
                  ok = false;
                }
            }
          return ok ? 0 : 1;
        }
      std::cerr << "usage: stability_study nve MODEL STEPS [DT] | temperature MODEL DT STEPS "
                   "bonded|pairs | check-nve STEPS MODEL:BOUND...\n";
      return 2;
    }
  catch (const InstabilityError &e)
    {
      std::cout << "FAIL: " << e.what() << "\n";
      return 1;
    }
}
