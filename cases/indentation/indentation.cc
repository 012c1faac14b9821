// AFM indentation of the whole cell (paper sections 2.2.1 and 3.3, Figures 3-4): the linked
// membrane + cytoskeleton rests on a substrate of frozen particles; it relaxes until its potential
// energy and its height plateau (criterion in the scene, reported); a rigid cone of about 3000
// particles (half-angle 18 deg) then moves down at constant speed. The force is the engine's
// rigid-body force on the probe, averaged over each sample interval (the dissipative and random
// pair forces of a single step are far larger than the elastic signal). The contact point is found
// from the force-travel curve, and Sneddon's cone model gives Young's modulus on the depth window
// (least squares and the paper's two-point estimate).

#include "cases/analysis/shell_indentation.h"
#include "cases/analysis/sneddon_fit.h"
#include "cases/common/continuum_setup.h"
#include "cases/common/coupled_cell.h"
#include "cases/common/errors.h"
#include "cases/common/experiment.h"
#include "cases/common/plateau_criterion.h"
#include "cases/common/plotting.h"
#include "cases/common/progress.h"
#include "cases/common/rest_shape_cache.h"
#include "cases/common/result_sink.h"
#include "cases/common/scene_units.h"
#include "cases/common/whole_cell_case.h"
#include "continuum/mpi_environment.h"
#include "particles/builders/cone_probe.h"
#include "particles/builders/substrate.h"
#include "particles/core/region.h"
#include "particles/forces/anchor_springs.h"
#include "particles/forces/external_field.h"
#include "particles/forces/external_force_helpers.h"
#include "particles/membrane/membrane_observables.h"
#include "particles/membrane/membrane_rupture.h"
#include "particles/plugins/rigid_body_force_sampler.h"
#include "particles/plugins/step_callback.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/timer.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numeric>
#include <optional>
#include <sstream>

#ifndef CELLMECH_SOURCE_DIR
#define CELLMECH_SOURCE_DIR "."
#endif

namespace cellmech
{
  namespace
  {
    using namespace particles;

    /// force_travel.csv, the same for every model (tip_winding: the puncture test, 0 where
    /// there is none).
    const std::vector<std::string> force_travel_columns{"time",
                                                        "travel",
                                                        "force",
                                                        "substrate_force",
                                                        "travel_um",
                                                        "force_nN",
                                                        "substrate_force_nN",
                                                        "tip_winding"};

    /// Spearman rank correlation (ties broken by order): the "force grows with depth" figure.
    double
    rank_correlation(const std::vector<double> &a, const std::vector<double> &b)
    {
      const std::size_t n = a.size();
      if (n < 3)
        return 0;
      auto ranks = [n](const std::vector<double> &v) {
        std::vector<std::size_t> order(n);
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(
            order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return v[i] < v[j]; });
        std::vector<double> r(n);
        for (std::size_t k = 0; k < n; ++k)
          r[order[k]] = static_cast<double>(k);
        return r;
      };
      const auto   ra = ranks(a), rb = ranks(b);
      const double mean = (n - 1) / 2.0;
      double       sab = 0, saa = 0, sbb = 0;
      for (std::size_t k = 0; k < n; ++k)
        {
          sab += (ra[k] - mean) * (rb[k] - mean);
          saa += (ra[k] - mean) * (ra[k] - mean);
          sbb += (rb[k] - mean) * (rb[k] - mean);
        }
      return sab / std::sqrt(saa * sbb);
    }

    /// The highest of `ids` within `radius` of the vertical axis through `tip` (the cell's top
    /// under the probe; the highest of all of them if none is that close).
    double
    highest_point_near_axis(const ParticleSystem             &s,
                            const std::vector<std::uint32_t> &ids,
                            const Eigen::Vector3d            &tip,
                            double                            radius)
    {
      double near = -1e300, any = -1e300;
      for (const auto id : ids)
        {
          const auto   i  = s.index(id);
          const double dx = s.x[i] - tip.x(), dy = s.y[i] - tip.y();
          any = std::max(any, s.z[i]);
          if (dx * dx + dy * dy <= radius * radius)
            near = std::max(near, s.z[i]);
        }
      return near > -1e300 ? near : any;
    }

    /// Height (z extent) of the membrane; with `bottom` (a coupled run, whose membrane particles
    /// are only the cap under the probe) from that height to the highest membrane particle.
    double
    cell_height(const ParticleSystem             &s,
                const std::vector<std::uint32_t> &ids,
                const std::optional<double>       bottom = std::nullopt)
    {
      double lo = 1e300, hi = -1e300;
      for (const auto id : ids)
        {
          const double z = s.z[s.index(id)];
          lo             = std::min(lo, z);
          hi             = std::max(hi, z);
        }
      return hi - bottom.value_or(lo);
    }

    /// The relaxation checks whose heights give the cell's drift at the end of the relaxation.
    constexpr std::size_t drift_checks = 8;
    /// A drift above this fraction of the probe's speed (and above three standard errors) is
    /// reported in the headlines.
    constexpr double drift_warning = 0.1;

    struct HeightDrift
    {
      double      slope;          ///< length/time, least squares over the last drift_checks checks
      double      standard_error; ///< of the slope, from the residuals (thermal flicker)
      std::size_t checks;
    };

    std::optional<HeightDrift>
    height_drift(const std::vector<double> &times, const std::vector<double> &heights)
    {
      const std::size_t n = std::min(times.size(), drift_checks);
      if (n < 3)
        return std::nullopt;
      // The stiffness fit's least-squares line with its slope's error, over the last n checks.
      const auto line =
          analysis::fit_linear_stiffness(times, heights, times[times.size() - n], times.back());
      return HeightDrift{line.stiffness, line.stiffness_stderr, line.points_used};
    }
  } // namespace

  class Indentation : public Experiment
  {
  public:
    void
    declare_parameters(dealii::ParameterHandler &prm) const override;
    void
    parse_parameters(dealii::ParameterHandler &prm) override;
    void
    run(RunContext &context) override;

  private:
    /// Positions of cell, probe and substrate in the box (from the parameters alone).
    void
    lay_out();

    /// What one run carries from phase to phase.
    struct Run : WholeCellRun
    {
      using WholeCellRun::WholeCellRun;
      std::vector<std::uint32_t>   probe_ids, membrane_ids;
      Eigen::Vector3d              pivot = Eigen::Vector3d::Zero(); ///< of the probe
      std::vector<double>          travel, force;                   ///< the sampled curve
      double                       puncture_travel = std::numeric_limits<double>::quiet_NaN();
      std::unique_ptr<CoupledCell> coupled; ///< Model = coupled: the ball and the handshake
      AnchorSprings               *adhesion = nullptr; ///< the footprint's springs to the dish
    };

    // The phases of a run, in order.
    void
    set_up(Run &run) const;
    void
    relax(Run &run) const;
    void
    adhere(Run &run) const;
    void
    approach(Run &run) const;
    void
    indent(Run &run) const;
    void
    analyse(Run &run) const;
    /// Contact, Sneddon fit, stiffness and the force-depth figures of a sampled force-travel
    /// curve (simulation units), the same for every model.
    void
    analyse_curve(ResultSink                &results,
                  const std::vector<double> &travel,
                  const std::vector<double> &force,
                  double                     puncture_travel,
                  std::size_t                bonds_broken) const;
    /// `Model = continuum`: the whole cell a finite-element ball on the dish, the probe a rigid
    /// rounded cone pressing on its surface membrane by penalty contact; no particle at all.
    void
    run_continuum(RunContext &context) const;

    /// `Continuum model`: what only a whole-cell continuum run needs.
    struct ContinuumModel
    {
      unsigned int tip_refinements       = 2;
      double       tip_refinement_radius = 1.5;
      double       penalty_factor        = 20;
      unsigned int samples               = 80;
      bool         linearized            = true;
    };

    WholeCellScene                    scene;
    CellModel                         model = CellModel::particles;
    CoupledCellScene                  coupled_scene;
    ConeProbeGeometry                 probe;
    SubstrateGeometry                 substrate;
    double                            gap = 0.5, speed = 0.05, max_depth = 1.2;
    double                            substrate_side  = 13;
    double                            settling_force  = 1e-3;
    unsigned int                      sample_interval = 50;
    RestShapeRecipe                   rest_shape_recipe;
    PlateauCriterion                  relaxation{2000, 20000, 500, 3};
    double                            energy_tolerance = 1e-3, shape_tolerance = 1e-2;
    bool                              relaxation_only = false;
    particles::CellAssemblyParameters assembly;
    double                            adhesion_radius    = 0.3;
    double                            adhesion_stiffness = 1000;
    // Analysis.
    double                poisson = 0.5, window_min = 0.4, window_max = 0.8;
    double                contact_force          = 20;
    bool                  contact_at_first_touch = false;
    unsigned int          contact_samples        = 5;
    std::array<double, 3> box_lengths{{1, 1, 1}};
    ContinuumModel        continuum_model;
  };

  void
  Indentation::declare_parameters(dealii::ParameterHandler &prm) const
  {
    using dealii::Patterns::Double;
    using dealii::Patterns::Integer;
    WholeCellScene::declare_parameters(
        prm,
        {{"probe", "100/65/0.25", "100/65/0.25", "100/65/0.25"},
         {"substrate", "100/65/0.25", "100/65/0.25", "100/65/0.25"}});

    declare_cell_model(prm);
    CoupledCellScene::declare_parameters(prm);
    RestShapeRecipe::declare_parameters(prm);
    prm.enter_subsection("Probe");
    prm.declare_entry("Half angle", "18", Double(0.0, 90.0), "[deg] Half-angle of the cone.");
    prm.declare_entry("Height",
                      "5.8",
                      Double(0.0),
                      "[length] Tip-to-base height (5.8 at spacing 0.2: about 3000 particles).");
    prm.declare_entry("Tip radius",
                      "0",
                      Double(0.0),
                      "[length] Radius of a spherical cap blunting the tip (0: sharp, Sneddon's "
                      "model; a sharp tip slips between membrane vertices when the edge is "
                      "longer than about 2 x 0.25 / sqrt(3), the scenes use 0.5).");
    prm.declare_entry("Spacing", "0.2", Double(0.0), "[length] Particle spacing of the probe.");
    prm.declare_entry("Gap",
                      "0.5",
                      dealii::Patterns::Double(),
                      "[length] Distance from the tip to the top of the cell: of the built cell "
                      "at the start (must leave the probe outside it), then of the relaxed cell, "
                      "which the probe approaches after the relaxation (the cell settles).");
    prm.declare_entry(
        "Speed", "0.05", Double(0.0), "[length/time] Constant approach speed of the probe.");
    prm.declare_entry("Max depth",
                      "1.2",
                      Double(0.0),
                      "[length] The probe stops after travelling Gap + Max depth.");
    prm.declare_entry("Sample interval",
                      "50",
                      Integer(1),
                      "[steps] The probe force is averaged over this many steps per sample.");
    prm.leave_subsection();

    prm.enter_subsection("Continuum model");
    prm.declare_entry("Tip refinements",
                      "2",
                      Integer(0, 6),
                      "[count] Model = continuum only: levels of refinement, beyond the Continuum "
                      "section's, of the ball's cells within Tip refinement radius of its top, "
                      "where the probe touches (the contact radius is about 0.45 at depth 1; "
                      "docs/coupling.md has the refinement study).");
    prm.declare_entry("Tip refinement radius",
                      "1.5",
                      Double(0.0),
                      "[length] Model = continuum only: radius of the tip refinement around the "
                      "cell's top.");
    prm.declare_entry("Contact penalty factor",
                      "20",
                      Double(0.0),
                      "[-] Model = continuum only: the probe's penalty is this times the bulk's "
                      "instantaneous Young's modulus over the finest cell's edge.");
    prm.declare_entry("Samples",
                      "80",
                      Integer(10),
                      "[count] Model = continuum only: force samples over the probe's travel "
                      "(Gap + Max depth); the continuum's force has no thermal noise to average.");
    continuum::declare_contact_gap_parameter(prm);
    prm.leave_subsection();

    prm.enter_subsection("Substrate");
    prm.declare_entry("Side",
                      "13",
                      Double(0.0),
                      "[length] Side of the square substrate under the cell (at least the cell "
                      "radius).");
    prm.declare_entry("Layers", "2", Integer(1), "[count] Particle layers of the substrate.");
    prm.declare_entry("Settling force",
                      "1e-3",
                      Double(0.0),
                      "[force] Downward force on every cell particle (sedimentation): keeps the "
                      "cell resting on the substrate instead of drifting off it within the "
                      "cutoff of the substrate's repulsion (0: none). The substrate carries it; "
                      "the probe force does not contain it. Keep it small: 0.5 per particle "
                      "(2.9 nN on the default cell, more than any probe force) flattened a bare "
                      "5000-vertex membrane from height 16 to 11.");
    prm.declare_entry("Spacing", "0.2", Double(0.0), "[length] Particle spacing of the substrate.");
    prm.declare_entry(
        "Adhesion radius",
        "0.3",
        Double(0.0, 1.0),
        "[-] Radius of the cell's footprint that adheres to the substrate, over the cell radius: "
        "after the relaxation the membrane particles of the lower half within this distance of "
        "the cell's vertical axis are tied to where they are by springs (an adhered cell, as the "
        "coupled cell's clamped flat face of the same radius). The dish then carries the probe's "
        "load; a cell that only rests on the soft repulsion of the substrate is pushed down as a "
        "whole, its inertia carrying the load (docs/wholecell.md). 0: no adhesion.");
    prm.declare_entry("Adhesion stiffness",
                      "1000",
                      Double(0.0),
                      "[energy/length^2] Spring constant of each adhered membrane particle's tie.");
    prm.leave_subsection();

    prm.enter_subsection("Relaxation");
    relaxation.declare_parameters(prm);
    prm.declare_entry("Energy tolerance",
                      "1e-3",
                      Double(0.0),
                      "[-] A check passes when the potential energy changed by less than this "
                      "fraction of its value since the last check...");
    prm.declare_entry("Shape tolerance",
                      "1e-2",
                      Double(0.0),
                      "[-] ...and the cell's height by less than this fraction (the height is "
                      "the membrane's z extent; its thermal noise on the default cell is about "
                      "6e-3 of it).");
    prm.declare_entry("Only",
                      "false",
                      dealii::Patterns::Bool(),
                      "true: the run ends after the relaxation, with relaxed_state.h5 written "
                      "(the relaxed cell, as a reference or as the rest shape of a coupled "
                      "cell; Coupling/Rest shape = auto runs the particles-only scene so).");
    CellAssemblyParameters::declare_parameters(prm);
    prm.leave_subsection();

    prm.enter_subsection("Analysis");
    prm.declare_entry("Poisson ratio", "0.5", Double(0.0, 0.5), "[-] nu of Sneddon's model.");
    prm.declare_entry("Depth min",
                      "0.4",
                      Double(0.0),
                      "[length] Start of the fit window (paper: 0.4 um, which is 0.4 under the "
                      "mechanical mapping; in simulation units, so that the fit and every *_sim "
                      "result are the same under any Units/Mapping).");
    prm.declare_entry("Depth max",
                      "0.8",
                      Double(0.0),
                      "[length] End of the fit window (paper: 0.8 um, 0.8 under the mechanical "
                      "mapping).");
    prm.declare_entry("Contact force",
                      "20",
                      Double(0.0),
                      "[force] Contact: the sampled force exceeds this (and the noise of the "
                      "first samples)...");
    prm.declare_entry(
        "Contact samples", "5", Integer(1), "[count] ...for this many samples in a row.");
    prm.declare_entry(
        "Contact point",
        "threshold",
        dealii::Patterns::Selection("threshold|first touch"),
        "threshold: the first sample of the Contact samples above the threshold. first touch: "
        "the sample after the last one before that crossing whose force is within the noise of "
        "the first samples (their mean plus one standard deviation). On a hard contact the "
        "crossing lies sqrt(Contact force / k) past the touch and raises the least-squares E; "
        "on the particle cell the first touch also counts the travel through the soft "
        "probe-membrane repulsion (cutoff 0.25), about 0.2 on the bare shell of "
        "shell_reissner.prm, which lowers the stiffness there by 2x (docs/analysis.md).");
    prm.leave_subsection();
  }

  void
  Indentation::parse_parameters(dealii::ParameterHandler &prm)
  {
    scene.tool_species = {"probe", "substrate"};
    scene.parse_parameters(prm);
    model = parse_cell_model(prm);
    coupled_scene.parse_parameters(prm);
    rest_shape_recipe.parse_parameters(prm);
    rest_shape_recipe.relaxation_length_entries = {"Relaxation/Min steps", "Relaxation/Max steps"};
    rest_shape_recipe.entries_after_relaxation  = {
         "Analysis/", "Probe/Speed", "Probe/Max depth", "Probe/Sample interval"};
    prm.enter_subsection("Continuum model");
    continuum_model.tip_refinements       = prm.get_integer("Tip refinements");
    continuum_model.tip_refinement_radius = prm.get_double("Tip refinement radius");
    continuum_model.penalty_factor        = prm.get_double("Contact penalty factor");
    continuum_model.samples               = prm.get_integer("Samples");
    continuum_model.linearized            = continuum::contact_gap_is_linearized(prm);
    prm.leave_subsection();
    if (model == CellModel::continuum && !(continuum_model.penalty_factor > 0))
      throw InputError("Continuum model/Contact penalty factor: must be positive");
    coupled_scene.patch.centre_direction = Eigen::Vector3d::UnitZ();
    if (model == CellModel::coupled)
      coupled_scene.patch.validate(scene.cell.radius);
    prm.enter_subsection("Probe");
    probe.half_angle = prm.get_double("Half angle") * M_PI / 180;
    probe.height     = prm.get_double("Height");
    probe.tip_radius = prm.get_double("Tip radius");
    probe.spacing    = prm.get_double("Spacing");
    probe.axis       = Eigen::Vector3d::UnitZ();
    gap              = prm.get_double("Gap");
    speed            = prm.get_double("Speed");
    max_depth        = prm.get_double("Max depth");
    sample_interval  = prm.get_integer("Sample interval");
    prm.leave_subsection();
    prm.enter_subsection("Substrate");
    substrate_side     = prm.get_double("Side");
    substrate.layers   = prm.get_integer("Layers");
    settling_force     = prm.get_double("Settling force");
    substrate.spacing  = prm.get_double("Spacing");
    adhesion_radius    = prm.get_double("Adhesion radius");
    adhesion_stiffness = prm.get_double("Adhesion stiffness");
    prm.leave_subsection();
    if (adhesion_radius > 0 && !(adhesion_stiffness > 0))
      throw InputError("Substrate/Adhesion stiffness: must be positive when Substrate/Adhesion "
                       "radius is not 0");
    prm.enter_subsection("Relaxation");
    relaxation.parse_parameters(prm, "Relaxation");
    energy_tolerance = prm.get_double("Energy tolerance");
    shape_tolerance  = prm.get_double("Shape tolerance");
    relaxation_only  = prm.get_bool("Only");
    assembly.parse_parameters(prm);
    prm.leave_subsection();
    prm.enter_subsection("Analysis");
    poisson                = prm.get_double("Poisson ratio");
    window_min             = prm.get_double("Depth min");
    window_max             = prm.get_double("Depth max");
    contact_force          = prm.get_double("Contact force");
    contact_samples        = prm.get_integer("Contact samples");
    contact_at_first_touch = prm.get("Contact point") == "first touch";
    prm.leave_subsection();

    if (model == CellModel::continuum && relaxation_only)
      throw InputError("Relaxation/Only: Model = continuum has no relaxation (the ball starts "
                       "stress-free)");
    if (!(window_max > window_min))
      throw InputError("Analysis/Depth max: must exceed Analysis/Depth min");
    if (max_depth < window_max)
      throw InputError("Probe/Max depth: " + format_double(max_depth) +
                       " is shallower than Analysis/Depth max");
    if (!(substrate_side >= scene.cell.radius))
      throw InputError("Substrate/Side: must be at least Cell/Radius, the cell would roll off");
    if (adhesion_radius > 0 && model == CellModel::particles)
      {
        // A footprint narrower than the membrane's edge may hold no particle at all, and that
        // would show only after the relaxation: refused here, from the edge of a sphere of
        // Cell/Membrane vertices equilateral triangles (2 N faces).
        const double R    = scene.cell.radius;
        const double edge = std::sqrt(8 * M_PI * R * R /
                                      (std::sqrt(3.0) * static_cast<double>(scene.cell.vertices)));
        if (adhesion_radius * R < edge)
          throw InputError("Substrate/Adhesion radius: " + format_double(adhesion_radius) +
                           " x Cell/Radius = " + format_double(adhesion_radius * R) +
                           " is shorter than the membrane's edge (about " +
                           format_double(std::round(edge * 100) / 100) +
                           "), the footprint would hold almost no particle (raise it or set 0)");
      }
    {
      probe.validate("Probe/");
      substrate.validate("Substrate/");
      const PairDpd check(scene.pair, scene.species());
    }
    lay_out();
    // Bad geometry: the probe must start outside the cell (with a cutoff of clearance).
    const auto   points    = cone_probe_points(probe);
    const double clearance = min_distance(points, scene.cell.centre) - scene.cell.radius;
    if (!(clearance > 0.25))
      throw InputError("Probe/Gap: the probe starts inside or touching the cell (closest probe "
                       "particle " +
                       format_double(clearance) +
                       " from the membrane; it must be more than the probe-membrane cutoff 0.25)");
  }

  void
  Indentation::lay_out()
  {
    // z: substrate slab, then the cell resting on it one cutoff (0.25) above, then the probe.
    const double margin = 2.0;
    const double half   = 0.5 * std::max(substrate_side, 2 * scene.cell.radius) + margin;
    const double bottom = margin + 0.5 * substrate.spacing * substrate.layers;
    substrate.top       = bottom;
    substrate.lower     = Eigen::Vector2d(half - 0.5 * substrate_side, half - 0.5 * substrate_side);
    substrate.upper     = Eigen::Vector2d(half + 0.5 * substrate_side, half + 0.5 * substrate_side);
    scene.cell.centre   = Eigen::Vector3d(half, half, bottom + 0.25 + scene.cell.radius);
    probe.tip           = scene.cell.centre + Eigen::Vector3d(0, 0, scene.cell.radius + gap);
    box_lengths         = {{2 * half, 2 * half, probe.tip.z() + probe.height + margin}};
  }

  void
  Indentation::run(RunContext &context)
  {
    if (model == CellModel::continuum)
      {
        run_continuum(context);
        return;
      }
    const RestShapeStart start =
        model == CellModel::coupled
            ? start_in_rest_shape(context, rest_shape_recipe, coupled_scene.patch)
            : RestShapeStart{};
    if (start.relaxation_steps)
      relaxation.min_steps = relaxation.max_steps = *start.relaxation_steps;
    Run run(context, scene, model == CellModel::coupled ? &coupled_scene.patch : nullptr);
    report_rest_shape(context.results, start);
    // What the steps change beyond the engine's state: in the checkpoints.
    const std::array<RunCheckpoint::Tracked, 3> tracked{
        run.track("travel", run.travel),
        run.track("force", run.force),
        run.track("puncture_travel", run.puncture_travel)};
    run_reporting_instability([&] {
      set_up(run);
      relax(run);
      if (relaxation_only)
        return;
      approach(run);
      indent(run);
      analyse(run);
    });
    // A relaxation alone has no force curve to draw.
    run.finish(relaxation_only ? std::filesystem::path()
                               : std::filesystem::path(CELLMECH_SOURCE_DIR) /
                                     "cases/indentation/plot_indentation.py");
  }

  void
  Indentation::set_up(Run &run) const
  {
    // Coupled: the finite-element ball's clamped flat bottom is the dish, and the ball holds
    // the cell's shape (no substrate particles, no settling force).
    const bool coupled      = model == CellModel::coupled;
    const auto probe_points = cone_probe_points(probe);
    run.probe_ids           = run.add_tool("probe", probe_points);
    const auto slab_ids     = coupled ? std::vector<std::uint32_t>{}
                                      : run.add_tool("substrate", substrate_points(substrate));
    run.membrane_ids        = run.cell().membrane_ids();
    Engine &eng             = run.start_engine(
        box_lengths, assembly, coupled ? coupled_scene.coupling.patch_friction : 0.0);
    if (settling_force > 0 && !coupled)
      eng.add_force_term(std::make_unique<ExternalField>(whole_cell_mask(run.species()),
                                                         Region::everywhere(),
                                                         ExternalField::Shape::uniform,
                                                         Eigen::Vector3d(0, 0, -settling_force),
                                                         Eigen::Vector3d::UnitZ(),
                                                         0.0));
    if (adhesion_radius > 0 && !coupled)
      {
        auto springs = std::make_unique<AnchorSprings>("substrate adhesion", adhesion_stiffness);
        run.adhesion = springs.get();
        eng.add_force_term(std::move(springs));
      }
    for (const auto &p : probe_points)
      run.pivot += p / static_cast<double>(probe_points.size());
    ParticleSystem &system = run.system();
    eng.add_rigid_body(
        RigidBody("probe", run.probe_ids, system, PrescribedMotion::fixed(), run.pivot));
    if (!coupled)
      eng.add_rigid_body(RigidBody("substrate",
                                   slab_ids,
                                   system,
                                   PrescribedMotion::fixed(),
                                   Eigen::Vector3d(substrate.lower.x(), substrate.lower.y(), 0)));
    auto &results = run.context().results;
    results.set_particle_count(system.size());
    results.set_result("probe_particles", static_cast<double>(run.probe_ids.size()));
    set_sim_result(results, scene.units, "mean_edge_length", run.cell().mean_edge_length, "um");
    if (coupled)
      run.coupled = std::make_unique<CoupledCell>(coupled_scene, scene.cell, run);
  }

  void
  Indentation::relax(Run &run) const
  {
    // Until the potential energy and the cell's height plateau, with the cell assembled; a broken
    // membrane bond ends it (and the run).
    Engine               &eng       = run.engine();
    const ParticleSystem &system    = run.system();
    WholeCell            &wc        = run.cell();
    auto                 &results   = run.context().results;
    CsvTable              relax_csv = results.open_csv(
        "relaxation.csv", {"step", "time", "potential_energy", "cell_height", "acp_bonds"});
    double last_energy = 0, last_height = 0;
    // The heights of the checks, for the drift the cell still has when the probe comes.
    std::vector<double>                         check_times, check_heights;
    const std::array<RunCheckpoint::Tracked, 4> tracked{run.track("last_energy", last_energy),
                                                        run.track("last_height", last_height),
                                                        run.track("check_times", check_times),
                                                        run.track("check_heights", check_heights)};
    const auto                                  start = system.step;
    wc.rupture->set_stop(true);
    auto assembly_plugin =
        std::make_unique<CellAssembly>(wc, scene.cell, assembly.shrink_rate, false);
    PlateauWatch::Hooks hooks;
    hooks.observables = true;
    // A coupled run's membrane particles are the cap under the probe: its z extent (about 2) is
    // no cell height, and its thermal flicker alone exceeds the shape tolerance, so the plateau
    // was never reached. The height of the cell is its top over the ball's lowest point.
    const std::optional<double> bottom =
        run.coupled ? std::optional<double>(scene.cell.centre.z() - scene.cell.radius)
                    : std::nullopt;
    hooks.start = [&](PluginContext &ctx) {
      last_energy = ctx.observables->potential_energy();
      last_height = cell_height(system, run.membrane_ids, bottom);
    };
    hooks.check = [&](PluginContext &ctx) {
      const double energy = ctx.observables->potential_energy();
      const double height = cell_height(system, run.membrane_ids, bottom);
      relax_csv.add_row({static_cast<double>(ctx.step - start),
                         system.time,
                         energy,
                         height,
                         wc.acp_bonds ? static_cast<double>(wc.acp_bonds->bonds().size()) : 0.0});
      check_times.push_back(system.time);
      check_heights.push_back(height);
      const bool ok =
          std::abs(energy - last_energy) <= energy_tolerance * std::max(1.0, std::abs(energy)) &&
          std::abs(height - last_height) <= shape_tolerance * height;
      last_energy = energy;
      last_height = height;
      return ok;
    };
    hooks.ready = [cell_assembly = assembly_plugin.get()] { return cell_assembly->assembled(); };
    // The plateau is checked before the assembly acts on a step, as the energy it compares is
    // that of the step's forces.
    auto *plateau       = eng.attach(std::make_unique<PlateauWatch>(relaxation, hooks));
    auto *cell_assembly = eng.attach(std::move(assembly_plugin));
    eng.setup();
    const auto phase          = run.run_phase("relaxation", relaxation.max_steps);
    const auto s              = phase.steps;
    const bool assembled      = cell_assembly->assembled();
    const auto assembled_step = cell_assembly->assembled_at_step() - start;
    const bool reached        = plateau->reached();
    eng.remove_plugin(plateau);
    eng.remove_plugin(cell_assembly);
    wc.rupture->set_stop(false);
    relax_csv.close();
    if (assembled)
      results.set_result("assembled_at_step", static_cast<double>(assembled_step));
    results.set_result("relaxation_steps", static_cast<double>(s));
    results.set_result("relaxation_plateau", reached ? 1.0 : 0.0);
    results.set_result("membrane_links", static_cast<double>(wc.links.size()));
    set_sim_result(results, scene.units, "relaxed_cell_height", last_height, "um");
    const std::optional<HeightDrift> drift = height_drift(check_times, check_heights);
    if (drift)
      {
        set_sim_result(results, scene.units, "relaxation_height_drift", drift->slope, "um_per_s");
        set_sim_result(results,
                       scene.units,
                       "relaxation_height_drift_error",
                       drift->standard_error,
                       "um_per_s");
        results.set_result("relaxation_drift_over_probe_speed", drift->slope / speed);
      }
    {
      std::ostringstream line;
      line << "relaxation: " << s << " steps, "
           << (reached ? "plateau reached" : "NO plateau within Relaxation/Max steps")
           << " (energy and height changes below " << energy_tolerance << " and " << shape_tolerance
           << " for " << relaxation.consecutive_checks << " checks of " << relaxation.check_interval
           << " steps); " << wc.links.size() << " membrane links";
      if (assembly.shrink_rate > 0)
        line << ", made when the network had contracted (step " << assembled_step << ")";
      results.add_headline(line.str());
    }
    if (drift && std::abs(drift->slope) > drift_warning * speed &&
        std::abs(drift->slope) > 3 * drift->standard_error)
      {
        std::ostringstream line;
        line << std::setprecision(2) << "the cell's height still changes at "
             << drift->slope / speed << " of the probe's speed (+- "
             << drift->standard_error / speed << ") when the probe comes (the slope over the "
             << drift->checks << " last relaxation checks): a settling cell comes to rest "
             << "with a longer relaxation or a lower Relaxation/Friction; under thermal noise a "
                "slow shape fluctuation reads the same (cases/indentation/README.md)";
        results.add_headline(line.str());
      }
    if (wc.rupture->count() > 0)
      {
        run.save_state("rupture_state.h5");
        throw RunFailure("a membrane bond broke during the relaxation: " +
                         wc.rupture->describe_first() + " (state saved: rupture_state.h5)");
      }
    if (!assembled)
      throw RunFailure("Relaxation/Max steps: the as-built ACP bonds had not shrunk to their "
                       "rest length after " +
                       std::to_string(s) +
                       " steps, so the membrane was never linked to the network (raise it or "
                       "Relaxation/Rest length shrink rate)");
    run.end_relaxation();
    if (run.adhesion)
      adhere(run);
    // The relaxed cell, the reference a user compares the indented state with.
    run.save_state("relaxed_state.h5");
    if (run.coupled)
      run.coupled->output(
          results.directory().string(), "relaxed", "relaxed_state.h5", run.system().size());
  }

  void
  Indentation::adhere(Run &run) const
  {
    // The footprint: membrane particles of the lower half within Adhesion radius x R of the
    // membrane's vertical axis, tied where the relaxation left them.
    const ParticleSystem &s         = run.system();
    Eigen::Vector3d       centroid  = Eigen::Vector3d::Zero();
    auto                  unwrapped = [&](const std::size_t i) {
      const auto x = unwrapped_position(s, run.engine().box(), s.time, i);
      return Eigen::Vector3d(x[0], x[1], x[2]);
    };
    for (const auto id : run.membrane_ids)
      centroid += unwrapped(s.index(id)) / static_cast<double>(run.membrane_ids.size());
    const double                 reach = adhesion_radius * scene.cell.radius;
    std::vector<std::uint32_t>   ids;
    std::vector<Eigen::Vector3d> anchors;
    for (const auto id : run.membrane_ids)
      {
        const Eigen::Vector3d x = unwrapped(s.index(id));
        const Eigen::Vector3d d = x - centroid;
        if (d.z() < 0 && d.x() * d.x() + d.y() * d.y() <= reach * reach)
          {
            ids.push_back(id);
            anchors.push_back(x);
          }
      }
    if (ids.empty())
      throw RunFailure("Substrate/Adhesion radius: " + format_double(adhesion_radius) +
                       " held no membrane particle of the relaxed cell (raise it or set 0)");
    run.context().results.set_result("adhered_particles", static_cast<double>(ids.size()));
    run.adhesion->set_anchors(std::move(ids), std::move(anchors));
  }

  void
  Indentation::approach(Run &run) const
  {
    // The probe moves (fast, the cell out of its reach) to Gap above the relaxed cell's top under
    // the tip, so the indentation starts where the scene says.
    Engine      &eng = run.engine();
    const double top = highest_point_near_axis(
        run.system(), run.membrane_ids, probe.tip, std::max(0.5, run.cell().mean_edge_length));
    const double approach       = probe.tip.z() - (top + gap);
    const double approach_speed = std::max(speed, 1.0);
    const auto   approach_steps = static_cast<unsigned long long>(
        std::ceil(std::abs(approach) / approach_speed / eng.time_step()));
    if (approach_steps > 0)
      {
        eng.set_body_motion(
            "probe",
            PrescribedMotion::constant_velocity(Eigen::Vector3d(
                0, 0, -approach / (static_cast<double>(approach_steps) * eng.time_step()))),
            run.pivot);
        run.run_phase("approach", approach_steps);
        run.pivot.z() -= approach;
      }
    set_sim_result(run.context().results, scene.units, "probe_approach", approach, "um");
  }

  void
  Indentation::indent(Run &run) const
  {
    // The probe moves down at constant speed; its force is averaged over each sample interval.
    Engine               &eng    = run.engine();
    const ParticleSystem &system = run.system();
    const WholeCell      &wc     = run.cell();
    eng.set_body_motion(
        "probe", PrescribedMotion::constant_velocity(Eigen::Vector3d(0, 0, -speed)), run.pivot);
    const double t0 = system.time;
    const auto   total_steps =
        static_cast<unsigned long long>(std::ceil((gap + max_depth) / speed / eng.time_step()));
    CsvTable curve_csv = run.context().results.open_csv("force_travel.csv", force_travel_columns);
    // The footprint's springs are part of the dish: their reaction is averaged over the same
    // steps as the substrate's load, summed before the sampler reads it (attached first).
    double                                      adhesion_sum   = 0;
    unsigned long long                          adhesion_steps = 0;
    const std::array<RunCheckpoint::Tracked, 2> tracked_adhesion{
        run.track("adhesion_reaction_sum", adhesion_sum),
        run.track("adhesion_reaction_steps", adhesion_steps)};
    EnginePlugin *adhesion_sampler = nullptr;
    if (run.adhesion)
      adhesion_sampler = eng.attach(std::make_unique<StepCallback>(
          "adhesion reaction", 0, [&](PluginContext &, unsigned long long) {
            adhesion_sum += run.adhesion->reaction().z();
            ++adhesion_steps;
          }));
    // Whether the probe went through the membrane instead of indenting it: the generalised
    // winding number of the membrane at a point 0.5 above the probe's lowest particle (inside
    // the probe, beyond the cutoff and the sag of a triangle over the tip).
    std::uint32_t apex = run.probe_ids.front();
    for (const auto id : run.probe_ids)
      if (system.z[system.index(id)] < system.z[system.index(apex)])
        apex = id;
    auto sample = [&](PluginContext &ctx, const std::vector<Eigen::Vector3d> &mean) {
      // Travel at the middle of the averaging window.
      const double d = speed * (system.time - t0 - 0.5 * (sample_interval - 1) * ctx.time_step);
      run.travel.push_back(d);
      run.force.push_back(mean[0].z());
      // An open membrane patch has no inside: no puncture test in a coupled run.
      const auto   a = ctx.system.index(apex);
      const double w =
          run.coupled
              ? 0.0
              : membrane_winding_numbers(
                    wc.mesh,
                    ctx.system,
                    ctx.box,
                    {Eigen::Vector3d(system.x[a], system.y[a], system.z[a]) + 0.5 * probe.axis})
                    .front();
      // The dish's reaction: the substrate's particles, or the ball's clamped face.
      double dish = run.coupled ? -run.coupled->solid().boundary_reaction(1)[2] : mean[1].z();
      if (run.adhesion)
        {
          dish += adhesion_sum / static_cast<double>(std::max(adhesion_steps, 1ull));
          adhesion_sum   = 0;
          adhesion_steps = 0;
        }
      if (w > 0.5 && std::isnan(run.puncture_travel))
        run.puncture_travel = d;
      curve_csv.add_row({system.time,
                         d,
                         mean[0].z(),
                         dish,
                         scene.units.length_um(d),
                         scene.units.force_nN(mean[0].z()),
                         scene.units.force_nN(dish),
                         w});
    };
    auto *sampler = eng.attach(std::make_unique<RigidBodyForceSampler>(
        run.coupled ? std::vector<std::string>{"probe"}
                    : std::vector<std::string>{"probe", "substrate"},
        sample_interval,
        sample));
    run.run_phase("indentation", total_steps);
    eng.remove_plugin(sampler);
    if (adhesion_sampler)
      eng.remove_plugin(adhesion_sampler);
    curve_csv.close();
    // The cell at the deepest indentation: where the membrane and the network carry the load.
    run.save_state("indented_state.h5");
    if (run.coupled)
      run.coupled->output(run.context().results.directory().string(),
                          "indented",
                          "indented_state.h5",
                          run.system().size());
  }

  void
  Indentation::analyse(Run &run) const
  {
    auto &results = run.context().results;
    analyse_curve(results, run.travel, run.force, run.puncture_travel, run.cell().rupture->count());
    if (run.coupled)
      {
        Observables o;
        run.engine().observe_now(o);
        run.coupled->report(results, o.potential_energy());
        std::ostringstream c;
        c << "coupled: " << run.system().size() << " particles ("
          << run.coupled->tether().ids().size() << " in the handshake, "
          << run.coupled->particles_per_fe_cell() << " per FE cell), "
          << run.coupled->solid().n_dofs() << " FE dofs, " << run.coupled->driver().windows()
          << " windows";
        results.add_headline(c.str());
      }
  }

  void
  Indentation::analyse_curve(ResultSink                &results,
                             const std::vector<double> &travel,
                             const std::vector<double> &force,
                             const double               puncture_travel,
                             const std::size_t          bonds_broken) const
  {
    const auto &units = scene.units;
    // Contact: the samples before the nominal contact (the gap) give the noise baseline.
    std::size_t baseline = 0;
    while (baseline < travel.size() && travel[baseline] < 0.5 * gap)
      ++baseline;
    double threshold = contact_force, baseline_level = 0;
    if (baseline >= 2)
      {
        threshold      = std::max(threshold, analysis::baseline_noise_threshold(force, baseline));
        baseline_level = analysis::baseline_noise_threshold(force, baseline, 1.0);
      }
    const auto crossing = analysis::detect_contact(travel, force, threshold, contact_samples);
    if (!crossing)
      throw RunFailure("the probe never touched the cell (force below " + format_double(threshold) +
                       " over the whole travel)");
    const auto contact = contact_at_first_touch
                             ? analysis::first_touch(travel, force, *crossing, baseline_level)
                             : *crossing;
    set_sim_result(results, units, "contact_threshold_travel", crossing->travel, "um");
    // The fit is made in simulation units (the window is, too), so that E and every *_sim
    // figure are the same under any unit mapping; the SI figures are these times the mapping's
    // units.
    const auto          curve = analysis::indentation_curve(travel, force, contact);
    const auto         &depth = curve.depth;
    std::vector<double> depth_um, force_nN;
    for (std::size_t k = 0; k < depth.size(); ++k)
      {
        depth_um.push_back(units.length_um(depth[k]));
        force_nN.push_back(units.force_nN(curve.force[k]));
      }
    analysis::SneddonFit fit;
    try
      {
        fit = analysis::fit_sneddon_cone(
            depth, curve.force, probe.half_angle, poisson, window_min, window_max);
      }
    catch (const std::invalid_argument &e)
      {
        throw RunFailure(std::string("Sneddon fit: ") + e.what());
      }
    CsvTable out = results.open_csv(
        "force_indentation.csv",
        {"depth", "force", "depth_um", "force_nN", "sneddon_fit", "sneddon_fit_nN", "in_window"});
    for (std::size_t k = 0; k < depth.size(); ++k)
      {
        const double fitted =
            analysis::sneddon_cone_force(depth[k], fit.young_modulus, probe.half_angle, poisson);
        out.add_row({depth[k],
                     curve.force[k],
                     depth_um[k],
                     force_nN[k],
                     fitted,
                     units.force_nN(fitted),
                     (depth[k] >= window_min && depth[k] <= window_max) ? 1.0 : 0.0});
      }
    out.close();

    // The slope of the curve over the same window and samples as the Sneddon fit, next to
    // what the membrane alone carries as a thin elastic shell (Reissner, both poles in
    // series): the analytic check of the scale. A force per length is a tension (N/m).
    double stiffness        = std::numeric_limits<double>::quiet_NaN();
    double stiffness_stderr = std::numeric_limits<double>::quiet_NaN();
    try
      {
        const auto line =
            analysis::fit_linear_stiffness(depth, curve.force, window_min, window_max);
        stiffness        = line.stiffness;
        stiffness_stderr = line.stiffness_stderr;
      }
    catch (const std::invalid_argument &)
      {
        // Too few samples for a line (the Sneddon fit needs two): reported as null, the
        // modulus above stands.
      }
    const double shell_stiffness = analysis::membrane_shell_stiffness_on_substrate(
        scene.cell.wlc.mu0, scene.cell.area.kd, scene.cell.bending.kb, scene.cell.radius);
    set_sim_result(results, units, "stiffness", stiffness, "N_per_m");
    set_sim_result(results, units, "stiffness_stderr", stiffness_stderr, "N_per_m");
    set_sim_result(results, units, "shell_stiffness_reissner", shell_stiffness, "N_per_m");
    const double stiffness_N_per_m       = units.tension_N_per_m(stiffness);
    const double shell_stiffness_N_per_m = units.tension_N_per_m(shell_stiffness);

    const double max_force = *std::max_element(curve.force.begin(), curve.force.end());
    set_sim_result(results, units, "young_modulus", fit.young_modulus, "kPa");
    set_sim_result(results, units, "young_modulus_stderr", fit.young_modulus_stderr, "kPa");
    set_sim_result(results, units, "young_modulus_two_point", fit.young_modulus_two_point, "kPa");
    results.set_result("fit_points", static_cast<double>(fit.points_used));
    set_sim_result(results, units, "max_force", max_force, "nN");
    set_sim_result(results, units, "max_depth", depth.back(), "um");
    set_sim_result(results, units, "contact_travel", contact.travel, "um");
    results.set_result("force_depth_rank_correlation", rank_correlation(depth, curve.force));
    // 2 for Sneddon's half-space, 1 for a thin shell: whether the Sneddon E describes the curve.
    results.set_result("force_depth_exponent",
                       analysis::force_depth_exponent(depth, curve.force, window_min, window_max));
    set_sim_result(results, units, "probe_speed", speed, "um_per_s");
    results.set_result("membrane_bonds_broken", static_cast<double>(bonds_broken));
    const double puncture_depth = puncture_travel - contact.travel;
    results.set_result("probe_punctured", std::isnan(puncture_travel) ? 0.0 : 1.0);
    set_sim_result(results, units, "probe_puncture_depth", puncture_depth, "um");
    const double       E_kPa = units.pressure_kPa(fit.young_modulus);
    std::ostringstream line;
    line << "Young's modulus (Sneddon cone, " << units.length_um(window_min) << "-"
         << units.length_um(window_max) << " um): " << E_kPa << " +- "
         << units.pressure_kPa(fit.young_modulus_stderr) << " kPa least squares ("
         << fit.young_modulus << " in simulation units), ";
    if (std::isnan(fit.young_modulus_two_point))
      line << "no two-point estimate (the force does not grow across the window)";
    else
      line << units.pressure_kPa(fit.young_modulus_two_point) << " kPa two-point";
    line << " (paper: 17.96 simulated, 17.63 +- 5.10 measured)";
    results.add_headline(line.str());
    std::ostringstream line2;
    line2 << "max force " << units.force_nN(max_force) << " nN at depth " << depth_um.back()
          << " um; contact at probe travel " << units.length_um(contact.travel) << " um";
    results.add_headline(line2.str());
    std::ostringstream line_stiffness;
    line_stiffness << "stiffness over the window " << stiffness_N_per_m << " +- "
                   << units.tension_N_per_m(stiffness_stderr)
                   << " N/m; the bare membrane as a thin shell on the substrate (Reissner) "
                   << shell_stiffness_N_per_m << " N/m";
    results.add_headline(line_stiffness.str());
    if (!std::isnan(puncture_travel))
      {
        std::ostringstream line3;
        line3 << "the probe went through the membrane at depth " << units.length_um(puncture_depth)
              << " um (tip inside the membrane's surface): beyond it the force is not that of "
                 "an indentation";
        if (puncture_depth < window_max)
          line3 << ", and the Sneddon window reaches past it";
        results.add_headline(line3.str());
      }
  }

  void
  Indentation::run_continuum(RunContext &context) const
  {
    // The ball is the coupled run's (same Continuum section, dish and flattening, the same
    // refinement around the top), refined further under the tip; its whole surface carries the
    // membrane's continuum moduli, the cell's volume and total area are held as in the coupled
    // run (the other body's part zero). The probe starts Gap above the ball's top.
    continuum::ensure_mpi_initialized();
    auto                 &results = context.results;
    const auto           &cell    = scene.cell;
    const Eigen::Vector3d top     = cell.centre + cell.radius * Eigen::Vector3d::UnitZ();
    continuum::Parameters p       = continuum_cell_parameters(
        coupled_scene, cell, top, coupled_scene.coupling.zone.outer_radius() + 1.0);
    for (unsigned int level = 0; level < continuum_model.tip_refinements; ++level)
      p.geometry.nested_refinements.push_back(
          {{top.x(), top.y(), top.z()}, continuum_model.tip_refinement_radius});
    // The run's timer: its sections are summary.json's "timers", as the engine's are.
    dealii::TimerOutput         &timer = context.timer;
    continuum::ViscoelasticSolid ball(p, MPI_COMM_WORLD);
    ball.set_failure_state_path((results.directory() / "last_good_continuum.h5").string());
    clamp_on_dish(ball);
    // The Coupling section's switches mean the same here: the cell's volume and the
    // membrane's total area held (otherwise k_a acts locally in the surface membrane).
    const bool hold_volume = coupled_scene.coupling.volume_constraint && cell.volume.kv > 0;
    const bool hold_area   = coupled_scene.coupling.area_constraint && cell.area.ka > 0;
    ball.set_surface_membrane(0, cell.wlc.mu0, surface_membrane_area_modulus(cell, hold_area), {});
    continuum::ConeIndenter cone;
    cone.half_angle    = probe.half_angle;
    cone.tip_radius    = probe.tip_radius;
    cone.linearized    = continuum_model.linearized;
    cone.penalty       = continuum_setup::contact_penalty(p, continuum_model.penalty_factor);
    cone.boundary_ids  = {0};
    const double start = top.z() + gap;
    cone.apex          = [x = top.x(), y = top.y(), start, v = speed](double t) {
      return std::array<double, 3>{x, y, start - v * t};
    };
    ball.set_indenter(cone);
    {
      const dealii::TimerOutput::Scope section(timer, "continuum setup");
      set_up_cell_ball(ball);
    }
    const continuum::Vec3 origin{cell.centre.x(), cell.centre.y(), cell.centre.z()};
    const auto            whole = [](const continuum::Vec3 &) { return 1.0; };
    double                V0 = 0, A0 = 0;
    if (hold_volume)
      {
        ball.set_volume_coupling(whole, origin, cell.volume.kv);
        V0 = ball.coupled_volume().first;
        ball.set_volume_coupling_state(0, V0);
      }
    if (hold_area)
      {
        ball.set_area_coupling(whole, cell.area.ka);
        A0 = ball.coupled_area().first;
        ball.set_area_coupling_state(0, A0);
      }

    CsvTable            curve_csv = results.open_csv("force_travel.csv", force_travel_columns);
    std::vector<double> travel, force;
    const double        t_end = (gap + max_depth) / speed;
    context.progress.begin_phase("indentation", continuum_model.samples);
    {
      const dealii::TimerOutput::Scope section(timer, "continuum indentation");
      ball.advance_to(t_end, t_end / continuum_model.samples, [&](const double t) {
        const double f    = -ball.indenter_force()[2];
        const double dish = -ball.boundary_reaction(1)[2];
        travel.push_back(speed * t);
        force.push_back(f);
        curve_csv.add_row({t,
                           speed * t,
                           f,
                           dish,
                           scene.units.length_um(speed * t),
                           scene.units.force_nN(f),
                           scene.units.force_nN(dish),
                           0.0});
        context.progress.update(travel.size(), t);
      });
    }
    curve_csv.close();
    {
      const dealii::TimerOutput::Scope section(timer, "continuum output");
      ball.output_results(results.directory().string(), "indented_continuum");
    }

    analyse_curve(results, travel, force, std::numeric_limits<double>::quiet_NaN(), 0);
    results.set_result("continuum_fe_dofs", static_cast<double>(ball.n_dofs()));
    set_sim_result(
        results, scene.units, "continuum_finest_cell", p.geometry.finest_cell_size(), "um");
    if (hold_volume)
      results.set_result("coupled_volume_change", (ball.coupled_volume().first - V0) / V0);
    if (hold_area)
      results.set_result("coupled_area_change", (ball.coupled_area().first - A0) / A0);
    std::ostringstream c;
    c << "continuum: " << ball.n_dofs() << " FE dofs, finest cell " << p.geometry.finest_cell_size()
      << ", " << travel.size() << " samples";
    results.add_headline(c.str());
    draw_plots(std::filesystem::path(CELLMECH_SOURCE_DIR) / "cases/indentation/plot_indentation.py",
               results.directory(),
               context.quiet);
  }

  CELLMECH_REGISTER_EXPERIMENT(Indentation,
                               "indentation",
                               "AFM indentation of the whole cell (membrane + cytoskeleton) on a "
                               "substrate by a rigid 18-degree cone: force-indentation curve, "
                               "Sneddon Young's modulus.")
} // namespace cellmech
