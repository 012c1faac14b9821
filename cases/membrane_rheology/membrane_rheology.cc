// Particle-tracking rheology of a free membrane (paper §2.1.4 and §3.1, Figure 1): a triangulated
// sphere with every membrane term (WLC-POW, bending, area, volume, viscous bonds; Table 1
// constants) and the Table 2 membrane-membrane DPD pair at kBT = 1, no cytoskeleton and no solvent.
// After equilibration, tracked membrane particles are recorded; their MSD with every time origin
// (eq 11) gives G*(s) by the generalized Stokes-Einstein relation (eqs 12-14), a quadratic log-log
// fit at high frequency the power-law exponent, and G' = G'' the crossover.

#include "cases/analysis/msd_gser.h"
#include "cases/common/errors.h"
#include "cases/common/experiment.h"
#include "cases/common/plotting.h"
#include "cases/common/progress.h"
#include "cases/common/result_sink.h"
#include "cases/common/run_checkpoint.h"
#include "cases/common/scene_units.h"
#include "particles/core/units.h"
#include "particles/engine.h"
#include "particles/forces/pair_dpd.h"
#include "particles/membrane/membrane_area.h"
#include "particles/membrane/membrane_bending_juelicher.h"
#include "particles/membrane/membrane_bending_kantor.h"
#include "particles/membrane/membrane_mesh.h"
#include "particles/membrane/membrane_observables.h"
#include "particles/membrane/membrane_rupture.h"
#include "particles/membrane/membrane_viscous_bonds.h"
#include "particles/membrane/membrane_volume.h"
#include "particles/membrane/membrane_wlc_pow.h"
#include "particles/plugins/step_callback.h"

#include <Eigen/Dense>
#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/timer.h>

#include <array>
#include <cmath>
#include <random>
#include <sstream>

#ifndef CELLMECH_SOURCE_DIR
#define CELLMECH_SOURCE_DIR "."
#endif

namespace cellmech
{
  namespace
  {
    using namespace particles;
  }

  class MembraneRheologyExperiment : public Experiment
  {
  public:
    struct Parameters
    {
      double       radius     = 8;
      unsigned int vertices   = 1500;
      double       mass       = 1;
      double       box_margin = 3;
      // The membrane terms' own parameters (entries of `Membrane`, declared by each term).
      MembraneWlcPow::Parameters           wlc{1.0, 100, 0.45, 2};
      std::string                          bending_model = "kantor";
      MembraneBendingKantor::Parameters    kantor{65};
      MembraneBendingJuelicher::Parameters juelicher{56.29};
      MembraneArea::Parameters             area;
      MembraneVolume::Parameters           volume;
      MembraneViscousBonds::Parameters     viscous{1.0, 5, 1.0 / 3.0};
      bool                                 rupture = true;
      MembraneRupture::Parameters          rupture_parameters;
      unsigned int                         tracked           = 40;
      unsigned int                         equilibration     = 2000;
      unsigned int                         production        = 20000;
      unsigned int                         sample_interval   = 5;
      unsigned int                         observe_interval  = 100;
      double                               max_lag_fraction  = 0.3;
      unsigned int                         points_per_decade = 12;
      double                               probe_radius      = 0.25;
      double                               slope_half_width  = 0.15;
      double                               fit_decades       = 1.0;
      bool                                 remove_drift      = true;
      unsigned int                         histogram_bins    = 40;

      Engine::Parameters  engine;
      PairDpd::Parameters pair;
      particles::Units    units;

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
    void
    run_scene(RunContext &context);

    Parameters p;
  };

  void
  MembraneRheologyExperiment::Parameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using dealii::Patterns::Bool;
    using dealii::Patterns::Double;
    using dealii::Patterns::Integer;
    using dealii::Patterns::Selection;
    prm.enter_subsection("Membrane");
    prm.declare_entry("Radius",
                      "8",
                      Double(0.5),
                      "[length] Radius of the spherical membrane "
                      "(Table 1: cell radius 8).");
    prm.declare_entry("Vertices",
                      "1500",
                      Integer(12, 200000),
                      "[-] Vertex (particle) count of the mesh: 10*4^k+2 gives the icosphere, "
                      "other counts a relaxed mesh.");
    prm.declare_entry("Mass", "1", Double(0.0), "[mass] Mass of a membrane particle.");
    prm.declare_entry("Box margin",
                      "3",
                      Double(0.5),
                      "[length] Free space between the sphere and the periodic box's faces.");
    prm.declare_entry("Stress free",
                      "true",
                      Bool(),
                      "Each edge's initial length is its WLC-POW rest length (else the mean edge "
                      "length).");
    prm.declare_entry("Bending model",
                      "kantor",
                      Selection("kantor|juelicher"),
                      "Dihedral (Kantor, eq 8: Bending stiffness) or discrete mean-curvature "
                      "(Juelicher: Bending rigidity) bending.");
    MembraneWlcPow::Parameters::declare_parameters(prm);
    MembraneBendingKantor::Parameters::declare_parameters(prm);
    MembraneBendingJuelicher::Parameters::declare_parameters(prm);
    MembraneArea::Parameters::declare_parameters(prm);
    MembraneVolume::Parameters::declare_parameters(prm);
    MembraneViscousBonds::Parameters::declare_parameters(prm);
    MembraneRupture::Parameters::declare_parameters(prm);
    prm.leave_subsection();

    prm.enter_subsection("Rupture");
    prm.declare_entry(
        "Enabled", "true", Bool(), "Break bonds longer than Membrane/Rupture threshold x l0.");
    prm.declare_entry("Stop at rupture",
                      "false",
                      Bool(),
                      "End the run at the first broken bond (else continue and count).");
    prm.leave_subsection();

    prm.enter_subsection("Rheology");
    prm.declare_entry("Tracked particles",
                      "40",
                      Integer(1),
                      "[-] Membrane particles whose MSD is recorded (paper: 40).");
    prm.declare_entry("Equilibration steps", "2000", Integer(0), "[steps] Before tracking.");
    prm.declare_entry("Production steps", "20000", Integer(10), "[steps] Tracked steps.");
    prm.declare_entry("Sample interval",
                      "5",
                      Integer(1),
                      "[steps] Steps between two recorded positions (MSD frame interval).");
    prm.declare_entry(
        "Observe interval", "100", Integer(1), "[steps] Steps between area/volume/energy samples.");
    prm.declare_entry("Max lag fraction",
                      "0.3",
                      Double(0.01, 0.9),
                      "[-] Longest MSD lag as a fraction of the tracked time.");
    prm.declare_entry("Points per decade", "12", Integer(2, 100), "[-] MSD lags per decade.");
    prm.declare_entry("Probe radius",
                      "0.25",
                      Double(0.0),
                      "[length] Particle radius a in eq 12 (default: half the membrane DPD "
                      "cutoff).");
    prm.declare_entry("Slope half width",
                      "0.15",
                      Double(0.01, 2.0),
                      "[decades] Half width of the local log-log fit for chi (eq 13).");
    prm.declare_entry("Fit decades",
                      "1",
                      Double(0.1, 10.0),
                      "[decades] High-frequency window of the quadratic power-law fit.");
    prm.declare_entry("Remove drift",
                      "true",
                      Bool(),
                      "Track positions relative to the membrane's centre of mass and in the frame "
                      "co-rotating with it (best-fit rotation, Kabsch): the free vesicle's own "
                      "translation and rotation are not membrane rheology.");
    prm.declare_entry("Histogram bins",
                      "40",
                      Integer(2, 10000),
                      "[-] Bins of the final bond-length histogram (0 to l_max).");
    prm.leave_subsection();

    Engine::Parameters::declare_parameters(prm);
    PairDpd::Parameters::declare_parameters(prm);
    prm.enter_subsection("Pair DPD");
    prm.set("Interactions", "membrane-membrane: 100/45/0.5");
    prm.leave_subsection();
  }

  void
  MembraneRheologyExperiment::Parameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Membrane");
    radius     = prm.get_double("Radius");
    vertices   = prm.get_integer("Vertices");
    mass       = prm.get_double("Mass");
    box_margin = prm.get_double("Box margin");
    wlc.parse_parameters(prm);
    wlc.stress_free = prm.get_bool("Stress free");
    bending_model   = prm.get("Bending model");
    kantor.parse_parameters(prm);
    juelicher.parse_parameters(prm);
    area.parse_parameters(prm);
    volume.parse_parameters(prm);
    viscous.parse_parameters(prm);
    viscous.ratio = std::max(1.0 / 3.0, viscous.ratio);
    rupture_parameters.parse_parameters(prm);
    prm.leave_subsection();
    prm.enter_subsection("Rupture");
    rupture                 = prm.get_bool("Enabled");
    rupture_parameters.stop = prm.get_bool("Stop at rupture");
    prm.leave_subsection();
    prm.enter_subsection("Rheology");
    tracked           = prm.get_integer("Tracked particles");
    equilibration     = prm.get_integer("Equilibration steps");
    production        = prm.get_integer("Production steps");
    sample_interval   = prm.get_integer("Sample interval");
    observe_interval  = prm.get_integer("Observe interval");
    max_lag_fraction  = prm.get_double("Max lag fraction");
    points_per_decade = prm.get_integer("Points per decade");
    probe_radius      = prm.get_double("Probe radius");
    slope_half_width  = prm.get_double("Slope half width");
    fit_decades       = prm.get_double("Fit decades");
    remove_drift      = prm.get_bool("Remove drift");
    histogram_bins    = prm.get_integer("Histogram bins");
    prm.leave_subsection();
    engine.parse_parameters(prm);
    pair.parse_parameters(prm);
    units.parse_parameters(prm);
  }

  void
  MembraneRheologyExperiment::parse_parameters(dealii::ParameterHandler &prm)
  {
    p.parse_parameters(prm);
    SpeciesTable species;
    species.add("membrane", p.mass);
    {
      const PairDpd pair(p.pair, species);
    }
    if (p.tracked > p.vertices)
      throw InputError::at("",
                           0,
                           "Rheology/Tracked particles",
                           "more tracked particles (" + std::to_string(p.tracked) +
                               ") than membrane vertices (" + std::to_string(p.vertices) + ")");
    const unsigned int frames = p.production / p.sample_interval;
    if (frames < 20)
      throw InputError::at("",
                           0,
                           "Rheology/Production steps",
                           "fewer than 20 recorded frames (Production steps / Sample interval = " +
                               std::to_string(frames) + ")");
    if (!(p.wlc.x0 > 0 && p.wlc.x0 < 1))
      throw InputError::at("", 0, "Membrane/x0", "must lie strictly between 0 and 1");
    if (p.rupture && p.rupture_parameters.threshold >= 1 / p.wlc.x0)
      throw InputError::at("",
                           0,
                           "Membrane/Rupture threshold",
                           "must be below l_max / l0 = 1 / x0 = " + std::to_string(1 / p.wlc.x0) +
                               " (a bond cannot stretch to l_max)");
    if (!(p.probe_radius > 0))
      throw InputError::at("", 0, "Rheology/Probe radius", "must be positive");
  }

  void
  MembraneRheologyExperiment::run(RunContext &context)
  {
    // A bond at l_max or an unstable step is a failed run (exit 3, last good state saved).
    try
      {
        run_scene(context);
      }
    catch (const InstabilityError &e)
      {
        throw RunFailure(e.what());
      }
  }

  void
  MembraneRheologyExperiment::run_scene(RunContext &context)
  {
    SpeciesTable species;
    species.add("membrane", p.mass);
    ParticleSystem        system(species);
    const double          L = 2 * (p.radius + p.box_margin);
    const Eigen::Vector3d centre(L / 2, L / 2, L / 2);
    MembraneMesh          mesh = sphere_mesh(p.radius, p.vertices, centre);
    mesh.add_to_system(system, 0);
    const Box box({{L, L, L}}, {{true, true, true}});
    // Initial velocities at kBT (Maxwell-Boltzmann, zero total momentum), from the engine seed.
    {
      std::mt19937_64                  rng(p.engine.seed);
      std::normal_distribution<double> normal(0.0, std::sqrt(p.pair.noise_kBT() / p.mass));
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
    const MeshQuality quality = mesh_quality(mesh, box);
    if (!context.quiet)
      std::cerr << "membrane mesh: " << quality.report() << "\n";

    Engine engine(system, box, p.engine);
    engine.set_timer(&context.timer);
    engine.set_failure_state_path(context.results.directory() / "last_good_state.h5");
    engine.add_force_term(std::make_unique<PairDpd>(p.pair, system.species_table()));
    MembraneWlcPow::Parameters wp = p.wlc;
    wp.kBT                        = p.pair.kBT;
    auto  wlc_term                = std::make_unique<MembraneWlcPow>(mesh, system, box, wp);
    auto &wlc                     = *wlc_term;
    engine.add_force_term(std::move(wlc_term));
    MembraneViscousBonds::Parameters vp = p.viscous;
    vp.kBT                              = p.pair.noise_kBT();
    auto  viscous_t                     = std::make_unique<MembraneViscousBonds>(mesh, system, vp);
    auto *viscous                       = viscous_t.get();
    engine.add_force_term(std::move(viscous_t));
    if (p.bending_model == "kantor")
      engine.add_force_term(std::make_unique<MembraneBendingKantor>(mesh, system, box, p.kantor));
    else
      engine.add_force_term(std::make_unique<MembraneBendingJuelicher>(mesh, system, p.juelicher));
    auto         area_term = std::make_unique<MembraneArea>(mesh, system, box, p.area);
    const double A0        = area_term->target_area();
    engine.add_force_term(std::move(area_term));
    auto         volume_term = std::make_unique<MembraneVolume>(mesh, system, box, p.volume);
    const double V0          = volume_term->target_volume();
    engine.add_force_term(std::move(volume_term));
    MembraneRupture *rupture = nullptr;
    if (p.rupture)
      rupture =
          engine.attach(std::make_unique<MembraneRupture>(wlc, viscous, p.rupture_parameters));
    engine.setup();
    const auto start_step = system.step;

    // Tracked particles: evenly spread over the vertex numbering (the relaxed mesh numbers
    // vertices along a spiral from pole to pole, so this samples the whole sphere).
    std::vector<std::uint32_t> tracked;
    for (unsigned int k = 0; k < p.tracked; ++k)
      tracked.push_back(
          mesh.particle_id[(static_cast<std::size_t>(k) * mesh.n_vertices()) / p.tracked]);

    const auto &Lb        = box.lengths();
    auto        unwrapped = [&](std::uint32_t id) {
      const auto i = system.index(id);
      return Eigen::Vector3d(system.x[i] + system.image_x[i] * Lb[0],
                             system.y[i] + system.image_y[i] * Lb[1],
                             system.z[i] + system.image_z[i] * Lb[2]);
    };
    auto centre_of_mass = [&]() {
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (const auto id : mesh.particle_id)
        c += unwrapped(id);
      return Eigen::Vector3d(c / static_cast<double>(mesh.n_vertices()));
    };

    CsvTable                     series = context.results.open_csv("membrane.csv",
                                               {"step",
                                                                    "time",
                                                                    "time_s",
                                                                    "area",
                                                                    "volume",
                                                                    "reduced_volume",
                                                                    "area_deviation",
                                                                    "volume_deviation",
                                                                    "temperature",
                                                                    "energy_wlc_pow",
                                                                    "energy_bending",
                                                                    "energy_area",
                                                                    "energy_volume",
                                                                    "broken_bonds"});
    analysis::Trajectory         frames;
    std::vector<Eigen::Vector3d> reference_shape;
    double                       sum_dA = 0, sum_dV = 0, sum_T = 0;
    unsigned int                 n_obs  = 0;
    const unsigned long long     total  = p.equilibration + p.production;
    auto                         sample = [&](PluginContext &ctx, const unsigned long long s) {
      const bool observe = s % p.observe_interval == 0;
      if (s > p.equilibration && (s - p.equilibration) % p.sample_interval == 0)
        {
          Eigen::Vector3d c = Eigen::Vector3d::Zero();
          Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
          if (p.remove_drift)
            {
              c = centre_of_mass();
              // The vesicle's rigid rotation (thermal, and not damped by any solvent) would add
              // R^2 theta^2 to the MSD: express positions in the frame that best matches the
              // membrane's first tracked configuration (Kabsch).
              std::vector<Eigen::Vector3d> now(mesh.n_vertices());
              for (std::size_t v = 0; v < mesh.n_vertices(); ++v)
                now[v] = unwrapped(mesh.particle_id[v]) - c;
              if (reference_shape.empty())
                reference_shape = now;
              Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
              for (std::size_t v = 0; v < now.size(); ++v)
                H += now[v] * reference_shape[v].transpose();
              const Eigen::JacobiSVD<Eigen::Matrix3d> svd(
                  H, Eigen::ComputeFullU | Eigen::ComputeFullV);
              Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
              D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
              R = svd.matrixV() * D * svd.matrixU().transpose();
            }
          std::vector<std::array<double, 3>> frame;
          for (const auto id : tracked)
            {
              const Eigen::Vector3d r = R * (unwrapped(id) - c);
              frame.push_back({r[0], r[1], r[2]});
            }
          frames.push_back(std::move(frame));
        }
      if (observe)
        {
          const double A = membrane_area(mesh, system, box), V = membrane_volume(mesh, system, box);
          const double T      = membrane_temperature(mesh, system);
          auto         energy = [&](const std::string &name) {
            const auto it = ctx.observables->term_energy.find(name);
            return it == ctx.observables->term_energy.end() ? 0.0 : it->second;
          };
          series.add_row({static_cast<double>(s),
                          system.time,
                          p.units.time_seconds(system.time),
                          A,
                          V,
                          reduced_volume(A, V),
                          A / A0 - 1,
                          V / V0 - 1,
                          T,
                          energy("membrane wlc pow"),
                          energy("membrane bending kantor") + energy("membrane bending juelicher"),
                          energy("membrane area"),
                          energy("membrane volume"),
                          rupture ? static_cast<double>(rupture->count()) : 0.0});
          if (s > p.equilibration)
            {
              sum_dA += std::abs(A / A0 - 1);
              sum_dV += std::abs(V / V0 - 1);
              sum_T += T;
              ++n_obs;
            }
        }
    };
    engine.add_plugin(
        std::make_unique<StepCallback>("membrane sampling", p.observe_interval, sample));
    // What the sampling gathers, in the run's checkpoints: the sums, the frames (flattened, each
    // of 3 x tracked.size() numbers) and the reference shape of the drift removal.
    RunCheckpoint *checkpoint = context.checkpoint;
    if (checkpoint)
      checkpoint->set_engine(engine);
    const std::array<RunCheckpoint::Tracked, 3> kept{
        cellmech::track(
            checkpoint,
            "sums",
            [&] {
              return std::vector<double>{sum_dA, sum_dV, sum_T, double(n_obs)};
            },
            [&](const std::vector<double> &v) {
              sum_dA = v.at(0), sum_dV = v.at(1), sum_T = v.at(2);
              n_obs = static_cast<unsigned int>(v.at(3));
            }),
        cellmech::track(
            checkpoint,
            "frames",
            [&] {
              std::vector<double> flat;
              for (const auto &frame : frames)
                for (const auto &r : frame)
                  flat.insert(flat.end(), r.begin(), r.end());
              return flat;
            },
            [&](const std::vector<double> &flat) {
              frames.clear();
              const std::size_t per_frame = 3 * tracked.size();
              for (std::size_t k = 0; per_frame > 0 && k < flat.size(); k += per_frame)
                {
                  std::vector<std::array<double, 3>> frame;
                  for (std::size_t j = k; j < k + per_frame; j += 3)
                    frame.push_back({flat.at(j), flat.at(j + 1), flat.at(j + 2)});
                  frames.push_back(std::move(frame));
                }
            }),
        cellmech::track(
            checkpoint,
            "reference_shape",
            [&] {
              std::vector<double> flat;
              for (const auto &r : reference_shape)
                flat.insert(flat.end(), {r.x(), r.y(), r.z()});
              return flat;
            },
            [&](const std::vector<double> &flat) {
              reference_shape.clear();
              for (std::size_t k = 0; k + 2 < flat.size(); k += 3)
                reference_shape.emplace_back(flat[k], flat[k + 1], flat[k + 2]);
            })};
    const auto run =
        run_phase(checkpoint, "membrane", total, [&](auto done, auto steps, const auto &hook) {
          context.progress.begin_phase("membrane", steps);
          const auto result = engine.run(steps - done, [&](Engine &e) {
            context.progress.update(e.system().step - start_step, e.system().time);
            hook(e.system().step - start_step);
          });
          context.progress.end_phase();
          return result;
        });
    series.close();
    const unsigned long long steps_done = run.steps;
    if (run.stop_reason)
      {
        // The state the run stopped in (a ruptured membrane), next to the reason.
        context.results.set_stop_reason(*run.stop_reason);
        context.results.add_headline("stopped after " + std::to_string(run.steps) + " of " +
                                     std::to_string(total) + " steps (" + *run.stop_reason +
                                     "); the rheology below covers only the steps before it");
        engine.write_checkpoint(context.results.temporary_path("stop_state.h5"));
        context.results.commit_file("stop_state.h5");
      }
    context.results.set_steps(steps_done);
    context.results.set_particle_count(system.size());

    // Rheology.
    const double frame_dt = p.sample_interval * engine.time_step();
    const auto   msd      = analysis::mean_square_displacement(
        frames,
        frame_dt,
        static_cast<std::size_t>(p.max_lag_fraction * frames.size()),
        p.points_per_decade);
    const auto spectrum = analysis::gser(msd, p.pair.kBT, p.probe_radius, p.slope_half_width);
    const auto chi      = analysis::local_log_slope(msd.lag, msd.msd, p.slope_half_width);
    {
      CsvTable out =
          context.results.open_csv("msd.csv", {"lag", "lag_s", "msd", "msd_um2", "chi", "samples"});
      for (std::size_t k = 0; k < msd.lag.size(); ++k)
        out.add_row({msd.lag[k],
                     p.units.time_seconds(msd.lag[k]),
                     msd.msd[k],
                     std::pow(p.units.length_um(1.0), 2) * msd.msd[k],
                     chi[k],
                     static_cast<double>(msd.samples[k])});
      out.close();
    }
    // The GSER estimate holds where the MSD is between an elastic plateau and free diffusion,
    // 0 < chi < 1; at the shortest lags the motion is ballistic (chi -> 2, G' < 0) and at the
    // longest the vesicle's rotation can make it super-diffusive again. Fits and the crossover use
    // only the valid points.
    analysis::GserSpectrum valid;
    for (std::size_t k = 0; k < spectrum.s.size(); ++k)
      if (spectrum.chi[k] > 0 && spectrum.chi[k] < 1)
        {
          valid.s.push_back(spectrum.s[k]);
          valid.chi.push_back(spectrum.chi[k]);
          valid.modulus.push_back(spectrum.modulus[k]);
          valid.storage.push_back(spectrum.storage[k]);
          valid.loss.push_back(spectrum.loss[k]);
        }
    auto positive =
        [&](const std::vector<double> &g, std::vector<double> &x, std::vector<double> &y) {
          for (std::size_t k = 0; k < g.size(); ++k)
            if (g[k] > 0)
              x.push_back(valid.s[k]), y.push_back(g[k]);
        };
    std::vector<double> s_loss, g_loss, s_store, g_store;
    positive(valid.loss, s_loss, g_loss);
    positive(valid.storage, s_store, g_store);
    analysis::PowerLawFit loss_fit, storage_fit, modulus_fit;
    bool                  have_loss = false, have_storage = false;
    try
      {
        loss_fit  = analysis::high_frequency_power_law(s_loss, g_loss, p.fit_decades);
        have_loss = true;
      }
    catch (const std::invalid_argument &)
      {
      }
    try
      {
        storage_fit  = analysis::high_frequency_power_law(s_store, g_store, p.fit_decades);
        have_storage = true;
      }
    catch (const std::invalid_argument &)
      {
      }
    bool have_modulus = false;
    try
      {
        modulus_fit  = analysis::high_frequency_power_law(valid.s, valid.modulus, p.fit_decades);
        have_modulus = true;
      }
    catch (const std::invalid_argument &)
      {
      }
    auto eval = [](const analysis::PowerLawFit &f, double s) {
      const double Ls = std::log(s);
      return std::exp(f.coefficients[0] + f.coefficients[1] * Ls + f.coefficients[2] * Ls * Ls);
    };
    {
      CsvTable out = context.results.open_csv("moduli.csv",
                                              {"s",
                                               "s_Hz",
                                               "chi",
                                               "G_magnitude",
                                               "G_storage",
                                               "G_loss",
                                               "G_storage_Pa",
                                               "G_loss_Pa",
                                               "G_storage_fit",
                                               "G_loss_fit"});
      for (std::size_t k = 0; k < spectrum.s.size(); ++k)
        {
          const double sk = spectrum.s[k];
          const double fs = have_storage && sk >= storage_fit.s_min && sk <= storage_fit.s_max
                                ? eval(storage_fit, sk)
                                : std::nan("");
          const double fl = have_loss && sk >= loss_fit.s_min && sk <= loss_fit.s_max
                                ? eval(loss_fit, sk)
                                : std::nan("");
          out.add_row({sk,
                       p.units.frequency_Hz(sk),
                       spectrum.chi[k],
                       spectrum.modulus[k],
                       spectrum.storage[k],
                       spectrum.loss[k],
                       p.units.pressure_Pa(spectrum.storage[k]),
                       p.units.pressure_Pa(spectrum.loss[k]),
                       fs,
                       fl});
        }
      out.close();
    }
    {
      const auto lengths = bond_lengths(
          [&] {
            std::vector<std::array<std::uint32_t, 2>> ids;
            for (std::size_t k = 0; k < wlc.bonds().size(); ++k)
              ids.push_back(wlc.bonds().ids(k));
            return ids;
          }(),
          system,
          box);
      double l_max = 0;
      for (std::size_t k = 0; k < wlc.bonds().size(); ++k)
        l_max = std::max(l_max, wlc.constants(k).l_max);
      const auto h   = histogram(lengths, 0, l_max, p.histogram_bins);
      CsvTable   out = context.results.open_csv("bond_lengths.csv", {"length", "count"});
      for (unsigned int b = 0; b < p.histogram_bins; ++b)
        out.add_row({(b + 0.5) * l_max / p.histogram_bins, static_cast<double>(h[b])});
      out.close();
    }
    if (rupture)
      {
        CsvTable out = context.results.open_csv(
            "ruptures.csv", {"time", "step", "id_a", "id_b", "x", "y", "z", "length"});
        for (const auto &e : rupture->events())
          out.add_row({e.time,
                       static_cast<double>(e.step),
                       static_cast<double>(e.id_a),
                       static_cast<double>(e.id_b),
                       e.position[0],
                       e.position[1],
                       e.position[2],
                       e.length});
        out.close();
      }

    const double crossover = analysis::crossover_frequency(valid.s, valid.storage, valid.loss);
    auto        &r         = context.results;
    r.set_result("power_law_exponent_high_freq", have_loss ? loss_fit.exponent : std::nan(""));
    r.set_result("power_law_exponent_high_freq_storage",
                 have_storage ? storage_fit.exponent : std::nan(""));
    r.set_result("power_law_exponent_high_freq_magnitude",
                 have_modulus ? modulus_fit.exponent : std::nan(""));
    r.set_result("gser_valid_points", static_cast<double>(valid.s.size()));
    set_sim_result(r, p.units, "fit_window_s_min", modulus_fit.s_min, "Hz");
    set_sim_result(r, p.units, "fit_window_s_max", modulus_fit.s_max, "Hz");
    set_sim_result(r, p.units, "crossover_frequency", crossover, "Hz");
    r.set_result("mean_area_deviation", n_obs ? sum_dA / n_obs : std::nan(""));
    r.set_result("mean_volume_deviation", n_obs ? sum_dV / n_obs : std::nan(""));
    r.set_result("membrane_temperature", n_obs ? sum_T / n_obs : std::nan(""));
    r.set_result("broken_bonds", rupture ? static_cast<double>(rupture->count()) : 0.0);
    r.set_result("n_vertices", static_cast<double>(quality.n_vertices));
    set_sim_result(r, p.units, "mean_edge_length", quality.edge_mean, "um");
    r.set_result("edge_length_spread", quality.edge_spread());
    set_sim_result(r, p.units, "msd_plateau", msd.msd.empty() ? 0.0 : msd.msd.back(), "um2");
    std::ostringstream line;
    line << "high-frequency exponent of G'' " << (have_loss ? loss_fit.exponent : std::nan(""))
         << " (paper: G ~ s^0.85), crossover s = " << crossover << " ("
         << p.units.frequency_Hz(crossover) << " Hz), mean |A/A0 - 1| "
         << (n_obs ? sum_dA / n_obs : 0) << ", mean |V/V0 - 1| " << (n_obs ? sum_dV / n_obs : 0);
    r.add_headline(line.str());
    draw_plots(std::filesystem::path(CELLMECH_SOURCE_DIR) /
                   "cases/membrane_rheology/plot_membrane_rheology.py",
               r.directory(),
               context.quiet);
  }
  CELLMECH_REGISTER_EXPERIMENT(
      MembraneRheologyExperiment,
      "membrane_rheology",
      "Particle-tracking rheology of a free membrane: MSD, GSER G' and G'', "
      "high-frequency power law and crossover (paper §3.1, Figure 1).")
} // namespace cellmech
