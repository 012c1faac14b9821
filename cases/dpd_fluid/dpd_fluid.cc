// The Groot-Warren DPD fluid (rho = 3, a = 25, gamma = 4.5, kBT = 1, rc = 1): the engine's
// validation case. Equilibrium run -> temperature and pressure with block-average errors (and the
// split of the pressure into kinetic, conservative, dissipative and random parts); optional
// time-step study; Lees-Edwards shear run -> velocity profile and viscosity.

#include "cases/common/block_average.h"
#include "cases/common/errors.h"
#include "cases/common/experiment.h"
#include "cases/common/plotting.h"
#include "cases/common/progress.h"
#include "cases/common/result_sink.h"
#include "cases/common/run_checkpoint.h"
#include "particles/builders/fluid_fill.h"
#include "particles/engine.h"
#include "particles/forces/pair_dpd.h"
#include "particles/io/particle_output.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/timer.h>
#include <deal.II/base/utilities.h>

#include <chrono>
#include <cmath>
#include <sstream>

#ifndef CELLMECH_SOURCE_DIR
#define CELLMECH_SOURCE_DIR "."
#endif

namespace cellmech
{
  namespace
  {
    using namespace particles;

    /// A value that Patterns::List(Patterns::Double()) accepted, as numbers.
    std::vector<double>
    doubles(const std::string &list)
    {
      return dealii::Utilities::string_to_double(dealii::Utilities::split_string_list(list));
    }
  } // namespace

  class DpdFluidExperiment : public Experiment
  {
  public:
    struct Parameters
    {
      std::array<double, 3> box_size{{20, 20, 20}};
      double                density                   = 3;
      double                mass                      = 1;
      unsigned int          equilibration_steps       = 1000;
      unsigned int          production_steps          = 5000;
      unsigned int          sample_interval           = 10;
      unsigned int          blocks                    = 10;
      bool                  shear                     = true;
      double                shear_rate                = 0.2;
      unsigned int          shear_equilibration_steps = 1000;
      unsigned int          shear_production_steps    = 5000;
      unsigned int          profile_bins              = 20;
      std::vector<double>   study_time_steps;
      unsigned int          study_equilibration_steps = 1000;
      unsigned int          study_production_steps    = 4000;
      bool                  write_particles           = true;
      bool                  write_checkpoint          = true;

      Engine::Parameters  engine;
      PairDpd::Parameters pair;

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
    };

    void
    declare_parameters(dealii::ParameterHandler &prm) const override
    {
      Parameters::declare_parameters(prm);
    }

    void
    parse_parameters(dealii::ParameterHandler &prm) override;

    void
    run(RunContext &context) override;

  private:
    struct EquilibriumResult
    {
      MeanWithError temperature, pressure, p_kinetic, p_conservative, p_dissipative, p_random;
      double        particle_steps_per_second = 0;
      double        seconds                   = 0;
      std::size_t   n_particles               = 0;
    };

    /// A fresh fluid in `box` with time step dt.
    std::unique_ptr<Engine>
    make_fluid(ParticleSystem &system, const Box &box, double dt, const ResultSink &results) const;

    EquilibriumResult
    run_equilibrium(RunContext        &context,
                    double             dt,
                    unsigned int       equilibration,
                    unsigned int       production,
                    const std::string &label,
                    CsvTable          *thermo,
                    bool               keep_state);

    void
    run_shear(RunContext &context);

    Parameters                      prm_values;
    std::unique_ptr<ParticleSystem> final_system;
    unsigned long long              total_steps = 0;
  };

  void
  DpdFluidExperiment::Parameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("DPD fluid");
    prm.declare_entry("Box size",
                      "20, 20, 20",
                      dealii::Patterns::List(dealii::Patterns::Double(0.0), 3, 3),
                      "[length] Edges of the periodic box.");
    prm.declare_entry(
        "Density", "3", dealii::Patterns::Double(0.0), "[1/length^3] Number density rho.");
    prm.declare_entry("Mass", "1", dealii::Patterns::Double(0.0), "[mass] Particle mass.");
    prm.declare_entry("Equilibration steps",
                      "1000",
                      dealii::Patterns::Integer(0),
                      "[steps] Steps discarded before sampling.");
    prm.declare_entry("Production steps",
                      "5000",
                      dealii::Patterns::Integer(1),
                      "[steps] Steps sampled for temperature and pressure.");
    prm.declare_entry("Sample interval",
                      "10",
                      dealii::Patterns::Integer(1),
                      "[steps] Steps between two samples of the observables.");
    prm.declare_entry("Blocks",
                      "10",
                      dealii::Patterns::Integer(2, 1000),
                      "[-] Blocks for the block-average standard errors.");
    prm.leave_subsection();

    prm.enter_subsection("Shear");
    prm.declare_entry(
        "Enabled",
        "true",
        dealii::Patterns::Bool(),
        "Run a Lees-Edwards shear flow (flow x, gradient y) and measure the viscosity.");
    prm.declare_entry(
        "Shear rate", "0.2", dealii::Patterns::Double(0.0), "[1/time] Imposed shear rate.");
    prm.declare_entry("Equilibration steps",
                      "1000",
                      dealii::Patterns::Integer(0),
                      "[steps] Steps of shear before sampling (start-up transient).");
    prm.declare_entry("Production steps",
                      "5000",
                      dealii::Patterns::Integer(1),
                      "[steps] Steps sampled for the shear stress and velocity profile.");
    prm.declare_entry("Profile bins",
                      "20",
                      dealii::Patterns::Integer(2, 1000),
                      "[-] Slabs in y for the velocity profile.");
    prm.leave_subsection();

    prm.enter_subsection("Time step study");
    prm.declare_entry("Time steps",
                      "",
                      dealii::Patterns::List(dealii::Patterns::Double(0.0)),
                      "[time] Comma-separated time steps at which temperature and pressure are "
                      "measured again (empty: no study), e.g. '0.005, 0.01, 0.02, 0.04'.");
    prm.declare_entry(
        "Equilibration steps", "1000", dealii::Patterns::Integer(0), "[steps] Per time step.");
    prm.declare_entry(
        "Production steps", "4000", dealii::Patterns::Integer(1), "[steps] Per time step.");
    prm.leave_subsection();

    prm.enter_subsection("Output");
    prm.declare_entry(
        "Particle states",
        "true",
        dealii::Patterns::Bool(),
        "Write the final particle state as particles.h5 + particles.xdmf (ParaView).");
    prm.declare_entry("Checkpoint",
                      "true",
                      dealii::Patterns::Bool(),
                      "Write checkpoint.h5 at the end of the equilibrium run (restartable state).");
    prm.leave_subsection();

    Engine::Parameters::declare_parameters(prm);
    PairDpd::Parameters::declare_parameters(prm);
    // The fluid's own default table: the Groot-Warren state point.
    prm.enter_subsection("Pair DPD");
    prm.set("Interactions", "fluid-fluid: 25/4.5/1");
    prm.leave_subsection();
  }

  void
  DpdFluidExperiment::Parameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("DPD fluid");
    const auto size = doubles(prm.get("Box size"));
    for (unsigned int d = 0; d < 3; ++d)
      box_size[d] = size[d];
    density             = prm.get_double("Density");
    mass                = prm.get_double("Mass");
    equilibration_steps = prm.get_integer("Equilibration steps");
    production_steps    = prm.get_integer("Production steps");
    sample_interval     = prm.get_integer("Sample interval");
    blocks              = prm.get_integer("Blocks");
    prm.leave_subsection();

    prm.enter_subsection("Shear");
    shear                     = prm.get_bool("Enabled");
    shear_rate                = prm.get_double("Shear rate");
    shear_equilibration_steps = prm.get_integer("Equilibration steps");
    shear_production_steps    = prm.get_integer("Production steps");
    profile_bins              = prm.get_integer("Profile bins");
    prm.leave_subsection();

    prm.enter_subsection("Time step study");
    study_time_steps          = doubles(prm.get("Time steps"));
    study_equilibration_steps = prm.get_integer("Equilibration steps");
    study_production_steps    = prm.get_integer("Production steps");
    prm.leave_subsection();

    prm.enter_subsection("Output");
    write_particles  = prm.get_bool("Particle states");
    write_checkpoint = prm.get_bool("Checkpoint");
    prm.leave_subsection();

    engine.parse_parameters(prm);
    pair.parse_parameters(prm);
  }

  void
  DpdFluidExperiment::parse_parameters(dealii::ParameterHandler &prm)
  {
    Parameters &p = prm_values;
    p.parse_parameters(prm);
    SpeciesTable species;
    species.add("fluid", p.mass);
    const PairDpd   pair(p.pair, species);
    PairCutoffTable table(1);
    pair.request_cutoffs(table);
    const double reach = table.max_cutoff() + p.engine.skin;
    for (unsigned int d = 0; d < 3; ++d)
      if (p.box_size[d] < 2 * reach)
        throw InputError(
            "DPD fluid/Box size: every edge must be at least two cutoffs plus skins (" +
            std::to_string(2 * reach) + "), got " + std::to_string(p.box_size[d]));
    for (const double dt : p.study_time_steps)
      if (!(dt > 0))
        throw InputError("Time step study/Time steps: time steps must be positive");
    if (p.production_steps / p.sample_interval < p.blocks)
      throw InputError("DPD fluid/Blocks: fewer samples (" +
                       std::to_string(p.production_steps / p.sample_interval) + ") than blocks (" +
                       std::to_string(p.blocks) + ")");
    if (p.shear && p.shear_production_steps / p.sample_interval < p.blocks)
      throw InputError("Shear/Production steps: fewer samples than DPD fluid/Blocks");
  }

  std::unique_ptr<Engine>
  DpdFluidExperiment::make_fluid(ParticleSystem   &system,
                                 const Box        &box,
                                 double            dt,
                                 const ResultSink &results) const
  {
    const Parameters &p = prm_values;
    const auto       &L = box.lengths();
    fill_block(system,
               0,
               Eigen::Vector3d::Zero(),
               Eigen::Vector3d(L[0], L[1], L[2]),
               p.density,
               p.pair.noise_kBT(),
               p.engine.seed);
    // Under Lees-Edwards shear, start from the imposed linear profile: from rest, momentum would
    // need ~L^2 / (pi^2 nu) (over 100 time units in a box of 20) to diffuse across the box.
    if (box.lees_edwards_mode() != LeesEdwardsMode::none)
      {
        const double rate = box.shear_strain_rate(system.time);
        for (std::size_t i = 0; i < system.size(); ++i)
          system.vx[i] += rate * (system.y[i] - 0.5 * L[1]);
      }
    Engine::Parameters ep = p.engine;
    ep.time_step          = dt;
    auto engine           = std::make_unique<Engine>(system, box, ep);
    engine->add_force_term(std::make_unique<PairDpd>(p.pair, system.species_table()));
    engine->set_failure_state_path(results.directory() / "last_good_state.h5");
    engine->setup();
    return engine;
  }

  DpdFluidExperiment::EquilibriumResult
  DpdFluidExperiment::run_equilibrium(RunContext        &context,
                                      double             dt,
                                      unsigned int       equilibration,
                                      unsigned int       production,
                                      const std::string &label,
                                      CsvTable          *thermo,
                                      bool               keep_state)
  {
    const Parameters &p = prm_values;
    SpeciesTable      species;
    species.add("fluid", p.mass);
    auto      system = std::make_unique<ParticleSystem>(species);
    const Box box(p.box_size, {{true, true, true}});
    auto      engine = make_fluid(*system, box, dt, context.results);
    engine->set_timer(&context.timer);

    std::vector<double> temperature, pressure, p_kin, p_con, p_dis, p_ran;
    const double        volume = box.volume();
    Observables         obs;
    const auto          start = std::chrono::steady_clock::now();
    // The series in the run's checkpoints; a resumed run continues the loop where it stopped.
    RunCheckpoint *checkpoint = context.checkpoint;
    if (checkpoint)
      checkpoint->set_engine(*engine);
    const auto tracked = track(checkpoint,
                               {{"temperature", &temperature},
                                {"pressure", &pressure},
                                {"p_kinetic", &p_kin},
                                {"p_conservative", &p_con},
                                {"p_dissipative", &p_dis},
                                {"p_random", &p_ran}});
    const auto steps   = static_cast<unsigned long long>(equilibration) + production;
    run_phase(checkpoint, label, steps, [&](auto done, auto total, const auto &hook) {
      context.progress.begin_phase(label, total);
      for (unsigned long long s = done + 1; s <= total; ++s)
        {
          const bool sample = s > equilibration && s % p.sample_interval == 0;
          engine->step(sample ? &obs : nullptr);
          if (sample)
            {
              const auto  &t     = obs.total;
              const double kin   = (t.kinetic[0] + t.kinetic[1] + t.kinetic[2]) / (3 * volume);
              auto         trace = [&](const SymmetricTensor &w) {
                return (w[0] + w[1] + w[2]) / (3 * volume);
              };
              temperature.push_back(t.temperature);
              pressure.push_back(t.pressure(volume));
              p_kin.push_back(kin);
              p_con.push_back(trace(t.potential.conservative));
              p_dis.push_back(trace(t.potential.dissipative));
              p_ran.push_back(trace(t.potential.random));
              if (thermo)
                thermo->add_row({static_cast<double>(obs.step),
                                 obs.time,
                                 t.temperature,
                                 pressure.back(),
                                 kin,
                                 p_con.back(),
                                 p_dis.back(),
                                 p_ran.back(),
                                 t.potential.energy / system->size()});
            }
          context.progress.update(s, system->time);
          hook(s);
        }
      context.progress.end_phase();
      return Engine::RunResult{total - done, std::nullopt};
    });
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    total_steps += equilibration + production;

    EquilibriumResult r;
    r.temperature    = block_average(temperature, p.blocks);
    r.pressure       = block_average(pressure, p.blocks);
    r.p_kinetic      = block_average(p_kin, p.blocks);
    r.p_conservative = block_average(p_con, p.blocks);
    r.p_dissipative  = block_average(p_dis, p.blocks);
    r.p_random       = block_average(p_ran, p.blocks);
    r.seconds        = seconds;
    r.n_particles    = system->size();
    r.particle_steps_per_second =
        static_cast<double>(system->size()) * (equilibration + production) / seconds;
    if (keep_state)
      {
        if (p.write_checkpoint)
          {
            engine->write_checkpoint(context.results.temporary_path("checkpoint.h5"));
            context.results.commit_file("checkpoint.h5");
          }
        final_system = std::move(system);
      }
    return r;
  }

  void
  DpdFluidExperiment::run_shear(RunContext &context)
  {
    const Parameters &p = prm_values;
    SpeciesTable      species;
    species.add("fluid", p.mass);
    ParticleSystem system(species);
    Box            box(p.box_size, {{true, true, true}});
    box.set_lees_edwards(LeesEdwardsMode::steady, p.shear_rate, 0, 0);
    auto engine = make_fluid(system, box, p.engine.time_step, context.results);
    engine->set_timer(&context.timer);

    const double        volume = box.volume();
    const double        Ly     = p.box_size[1];
    std::vector<double> stress_xy, temperature;
    std::vector<double> profile_sum(p.profile_bins, 0.0), profile_count(p.profile_bins, 0.0);
    CsvTable            shear_csv = context.results.open_csv("shear.csv",
                                                  {"step",
                                                              "time",
                                                              "P_xy",
                                                              "P_xy_kinetic",
                                                              "P_xy_conservative",
                                                              "P_xy_dissipative",
                                                              "P_xy_random",
                                                              "temperature"});
    Observables         obs;
    const auto          total      = p.shear_equilibration_steps + p.shear_production_steps;
    RunCheckpoint      *checkpoint = context.checkpoint;
    if (checkpoint)
      checkpoint->set_engine(*engine);
    const auto tracked = track(checkpoint,
                               {{"stress_xy", &stress_xy},
                                {"temperature", &temperature},
                                {"profile_sum", &profile_sum},
                                {"profile_count", &profile_count}});
    run_phase(checkpoint, "shear", total, [&](auto done, auto steps, const auto &hook) {
      context.progress.begin_phase("shear", steps);
      for (unsigned long long s = done + 1; s <= steps; ++s)
        {
          const bool sample = s > p.shear_equilibration_steps && s % p.sample_interval == 0;
          engine->step(sample ? &obs : nullptr);
          if (sample)
            {
              const auto  &t   = obs.total;
              const double pxy = t.pressure_tensor(volume)[3];
              stress_xy.push_back(pxy);
              temperature.push_back(t.temperature);
              shear_csv.add_row({static_cast<double>(obs.step),
                                 obs.time,
                                 pxy,
                                 t.kinetic[3] / volume,
                                 t.potential.conservative[3] / volume,
                                 t.potential.dissipative[3] / volume,
                                 t.potential.random[3] / volume,
                                 t.temperature});
              for (std::size_t i = 0; i < system.size(); ++i)
                {
                  const auto b = std::min<std::size_t>(
                      p.profile_bins - 1,
                      static_cast<std::size_t>(system.y[i] / Ly * p.profile_bins));
                  profile_sum[b] += system.vx[i];
                  profile_count[b] += 1;
                }
            }
          context.progress.update(s, system.time);
          hook(s);
        }
      context.progress.end_phase();
      return Engine::RunResult{steps - done, std::nullopt};
    });
    shear_csv.close();
    total_steps += total;

    // Velocity profile and its least-squares slope.
    CsvTable profile = context.results.open_csv("velocity_profile.csv", {"y", "vx", "vx_imposed"});
    double   sy = 0, sv = 0, syy = 0, syv = 0, n = 0;
    for (unsigned int b = 0; b < p.profile_bins; ++b)
      {
        const double y  = (b + 0.5) * Ly / p.profile_bins;
        const double vx = profile_sum[b] / std::max(1.0, profile_count[b]);
        profile.add_row({y, vx, p.shear_rate * (y - 0.5 * Ly)});
        sy += y, sv += vx, syy += y * y, syv += y * vx, n += 1;
      }
    profile.close();
    const double slope = (n * syv - sy * sv) / (n * syy - sy * sy);

    const MeanWithError pxy = block_average(stress_xy, p.blocks);
    const MeanWithError t   = block_average(temperature, p.blocks);
    context.results.set_result("shear_rate", p.shear_rate);
    context.results.set_result("velocity_profile_slope", slope);
    context.results.set_result("viscosity", -pxy.mean / p.shear_rate);
    context.results.set_result("viscosity_stderr", pxy.stderr_ / p.shear_rate);
    context.results.set_result("shear_temperature", t.mean);
    std::ostringstream line;
    line << "viscosity = " << -pxy.mean / p.shear_rate << " +- " << pxy.stderr_ / p.shear_rate
         << " at shear rate " << p.shear_rate << " (velocity-profile slope " << slope << ")";
    context.results.add_headline(line.str());
  }

  void
  DpdFluidExperiment::run(RunContext &context)
  {
    const Parameters &p = prm_values;
    try
      {
        CsvTable   thermo = context.results.open_csv("thermo.csv",
                                                   {"step",
                                                      "time",
                                                      "temperature",
                                                      "pressure",
                                                      "pressure_kinetic",
                                                      "pressure_conservative",
                                                      "pressure_dissipative",
                                                      "pressure_random",
                                                      "potential_energy_per_particle"});
        const auto eq     = run_equilibrium(context,
                                        p.engine.time_step,
                                        p.equilibration_steps,
                                        p.production_steps,
                                        "equilibrium",
                                        &thermo,
                                        true);
        thermo.close();
        context.results.set_particle_count(eq.n_particles);
        context.results.set_result("temperature", eq.temperature.mean);
        context.results.set_result("temperature_stderr", eq.temperature.stderr_);
        context.results.set_result("pressure", eq.pressure.mean);
        context.results.set_result("pressure_stderr", eq.pressure.stderr_);
        context.results.set_result("pressure_kinetic", eq.p_kinetic.mean);
        context.results.set_result("pressure_conservative", eq.p_conservative.mean);
        context.results.set_result("pressure_dissipative", eq.p_dissipative.mean);
        context.results.set_result("pressure_random", eq.p_random.mean);
        context.results.set_result("particle_steps_per_second", eq.particle_steps_per_second);
        std::ostringstream line;
        line << "T = " << eq.temperature.mean << " +- " << eq.temperature.stderr_
             << ", P = " << eq.pressure.mean << " +- " << eq.pressure.stderr_ << " ("
             << eq.particle_steps_per_second / 1e6 << " M particle-steps/s)";
        context.results.add_headline(line.str());

        if (!p.study_time_steps.empty())
          {
            CsvTable study = context.results.open_csv(
                "time_step_study.csv",
                {"time_step", "temperature", "temperature_stderr", "pressure", "pressure_stderr"});
            for (const double dt : p.study_time_steps)
              {
                const auto r = run_equilibrium(context,
                                               dt,
                                               p.study_equilibration_steps,
                                               p.study_production_steps,
                                               "dt " + std::to_string(dt),
                                               nullptr,
                                               false);
                study.add_row({dt,
                               r.temperature.mean,
                               r.temperature.stderr_,
                               r.pressure.mean,
                               r.pressure.stderr_});
                std::ostringstream key;
                key << "dt_" << dt;
                context.results.set_result("temperature_" + key.str(), r.temperature.mean);
                context.results.set_result("pressure_" + key.str(), r.pressure.mean);
                context.results.set_result("pressure_stderr_" + key.str(), r.pressure.stderr_);
              }
            study.close();
          }

        if (p.shear)
          run_shear(context);

        if (p.write_particles && final_system)
          {
            const std::filesystem::path   h5 = context.results.directory() / "particles.h5";
            particles::io::ParticleOutput out(h5, context.results.directory() / "particles.xdmf");
            out.write_frame(*final_system);
            out.finish();
          }
      }
    catch (const InstabilityError &e)
      {
        throw RunFailure(e.what());
      }
    context.results.set_steps(total_steps);
    draw_plots(std::filesystem::path(CELLMECH_SOURCE_DIR) / "cases/dpd_fluid/plot_dpd_fluid.py",
               context.results.directory(),
               context.quiet);
  }

  CELLMECH_REGISTER_EXPERIMENT(DpdFluidExperiment,
                               "dpd_fluid",
                               "Groot-Warren DPD fluid: temperature, pressure (equation of state), "
                               "time-step study and Lees-Edwards viscosity.")
} // namespace cellmech
