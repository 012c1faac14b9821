// Microinjection of the whole cell (paper sections 2.2.2 and 3.4, Figures 5-7): the cell between a
// holding micropipette and an injection micropipette on the y axis (hollow cylinders of frozen
// particles; the two pipettes do not interact, Table 2). Suction pulls the membrane particles in
// and just in front of the holding pipette's bore along its axis with dP pi R_p^2 in all, shared
// equally among them (particles/forces/suction_force.h: a force dP a_p on each would grow with
// the aspirated tongue and never let it settle). Aspiration runs until the aspirated length stops
// changing; that state is saved and is the strain reference. The injection pipette then moves
// towards the cell centre at constant speed until a membrane bond exceeds the rupture threshold (2
// l0); that state is saved too. Strain (eqs 19-22) of the cytoskeleton particles by least squares
// over reference neighbours, polar decomposition, normal strain along the injection direction; the
// section through the centre gives the heat map and the histogram, compared with a reference
// histogram when one is given.
//
// With `Model = coupled` (docs/coupling.md) the particles are only the patch of the cell under the
// injection pipette; the rest of the cell is a finite-element ball with no dish, held by the
// holding pipette acting on the ball: suction as a pressure on its surface inside the mouth, the
// rim and inner wall as a frictionless penalty contact (continuum/contacts/pipette.h, placed on
// the -y axis). The aspirated length is then the ball's, the strain that of the patch's network.

#include "cases/analysis/deformation_gradient.h"
#include "cases/analysis/histogram_metrics.h"
#include "cases/common/coupled_cell.h"
#include "cases/common/errors.h"
#include "cases/common/experiment.h"
#include "cases/common/plateau_criterion.h"
#include "cases/common/rest_shape_cache.h"
#include "cases/common/result_sink.h"
#include "cases/common/scene_units.h"
#include "cases/common/whole_cell_case.h"
#include "continuum/contacts/pipette.h"
#include "continuum/contacts/placed_contact.h"
#include "particles/builders/cone_probe.h"
#include "particles/builders/pipette.h"
#include "particles/forces/suction_force.h"
#include "particles/membrane/membrane_penetration.h"
#include "particles/membrane/membrane_rupture.h"
#include "particles/plugins/rigid_body_force_sampler.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/timer.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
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

    std::vector<Eigen::Vector3d>
    positions(const ParticleSystem &s, const std::vector<std::uint32_t> &ids)
    {
      std::vector<Eigen::Vector3d> p;
      p.reserve(ids.size());
      for (const auto id : ids)
        {
          const auto i = s.index(id);
          p.emplace_back(s.x[i], s.y[i], s.z[i]);
        }
      return p;
    }

    continuum::Vec3
    to_vec(const Eigen::Vector3d &x)
    {
      return {x.x(), x.y(), x.z()};
    }
  } // namespace

  class Microinjection : public Experiment
  {
  public:
    void
    declare_parameters(dealii::ParameterHandler &prm) const override;
    void
    parse_parameters(dealii::ParameterHandler &prm) override;
    void
    run(RunContext &context) override;

  private:
    /// What one run carries from phase to phase.
    struct Run : WholeCellRun
    {
      using WholeCellRun::WholeCellRun;
      std::vector<std::uint32_t>   injection_ids, membrane_ids, strain_ids;
      double                       aspirated_length = 0;
      std::vector<Eigen::Vector3d> reference; ///< strain reference: the aspirated state
      MembranePenetration::Finding penetration;
      bool                         ruptured = false;
      double                       t0       = 0; ///< start of the injection
      /// Where the strain section is cut: the reference state's centre of the cell.
      Eigen::Vector3d              section_centre = Eigen::Vector3d::Zero();
      std::unique_ptr<CoupledCell> coupled; ///< Model = coupled: the ball and the handshake
    };

    // The phases of a run, in order.
    void
    set_up(Run &run) const;
    void
    assemble(Run &run) const;
    void
    relax(Run &run) const;
    void
    aspirate(Run &run) const;
    void
    inject(Run &run) const;
    void
    analyse(Run &run) const;

    /// The deepest membrane particle in the holding pipette's bore, along its axis (coupled:
    /// the ball's surface point on the axis).
    double
    aspirated_length(const Run &run) const;
    /// Model = coupled: the holding pipette as a contact of the ball (disabled until the
    /// aspiration).
    std::shared_ptr<continuum::ContactBoundary>
    holding_contact() const;

    WholeCellScene                    scene;
    CellModel                         model = CellModel::particles;
    CoupledCellScene                  coupled_scene;
    double                            rim_penalty_factor = 20;
    bool                              holding_enabled    = true;
    PipetteGeometry                   holding, injection;
    double                            holding_gap = 0.3, injection_gap = 0.5;
    double                            pressure_kPa = 1.0, suction_reach = 1.0;
    double                            speed = 0.1, max_travel = 8;
    particles::CellAssemblyParameters assembly;
    unsigned int                      relax_steps     = 1000;
    bool                              relaxation_only = false;
    RestShapeRecipe                   rest_shape_recipe;
    PlateauCriterion                  aspiration{1000, 10000, 500, 3};
    double                            asp_tolerance   = 0.05;
    unsigned int                      sample_interval = 100, penetration_interval = 10;
    bool                              stop_at_penetration = true;
    double                            penetration_depth   = 0.5;
    // Strain analysis.
    double                strain_radius = 1.5, section_half = 1.0, high_strain = 0.1;
    unsigned int          samples = 0, bins = 40;
    double                hist_lower = -0.5, hist_upper = 0.5;
    std::string           reference_histogram;
    std::array<double, 3> box_lengths{{1, 1, 1}};
  };

  const PlateauCriterion::Names aspiration_entries{"Aspiration min steps",
                                                   "Aspiration max steps",
                                                   "Check interval",
                                                   "Consecutive checks"};

  void
  Microinjection::declare_parameters(dealii::ParameterHandler &prm) const
  {
    using dealii::Patterns::Bool;
    using dealii::Patterns::Double;
    using dealii::Patterns::Integer;
    WholeCellScene::declare_parameters(
        prm,
        {{"holding", "30/65/0.5", "100/65/0.5", "100/65/0.5"},
         {"injection", "100/65/0.25", "100/65/0.25", "100/65/0.25"}});
    declare_cell_model(prm);
    // No dish: the holding pipette holds the coupled cell's ball.
    CoupledCellScene::declare_parameters(prm, false);
    RestShapeRecipe::declare_parameters(prm);
    auto pipette = [&](const char *name,
                       const char *radius,
                       const char *wall,
                       const char *length,
                       const char *gap,
                       const char *what) {
      prm.enter_subsection(name);
      prm.declare_entry("Inner radius", radius, Double(0.0), "[length] Radius of the bore.");
      prm.declare_entry("Wall thickness", wall, Double(0.0), "[length] Wall thickness.");
      prm.declare_entry("Length", length, Double(0.0), "[length] Length along the y axis.");
      prm.declare_entry("Spacing", "0.2", Double(0.0), "[length] Particle spacing of the wall.");
      prm.declare_entry("Gap", gap, dealii::Patterns::Double(), what);
      prm.leave_subsection();
    };
    pipette("Holding pipette",
            "3",
            "0.4",
            "6",
            "0.3",
            "[length] Distance from the mouth to the undeformed cell (must be positive: the "
            "pipette may not overlap the cell).");
    prm.enter_subsection("Holding pipette");
    prm.declare_entry("Enabled", "true", Bool(), "Build the holding pipette.");
    prm.declare_entry("Contact penalty factor",
                      "20",
                      Double(0.0),
                      "[-] Model = coupled: penalty of the rim's and inner wall's contact with the "
                      "finite-element cell, this times its instantaneous Young's modulus over the "
                      "edge of its cells at the pipette (refined as at the patch).");
    prm.leave_subsection();
    pipette("Injection pipette",
            "0.3",
            "0.3",
            "8",
            "0.5",
            "[length] Distance from the mouth to the undeformed cell at the start.");
    prm.enter_subsection("Injection pipette");
    prm.declare_entry(
        "Speed", "0.1", Double(0.0), "[length/time] Constant speed towards the cell centre.");
    prm.declare_entry("Max travel",
                      "8",
                      Double(0.0),
                      "[length] Stop here if the membrane has not ruptured (reported).");
    prm.declare_entry(
        "Sample interval", "100", Integer(1), "[steps] Steps between two rows of injection.csv.");
    prm.declare_entry("Stop at penetration",
                      "true",
                      Bool(),
                      "Also end the injection (as a rupture, reported as a penetration) when the "
                      "pipette's wall, Penetration depth behind its mouth, is inside the membrane "
                      "without a bond over the threshold: the pipette slipped between the "
                      "vertices, which on a continuous membrane is a puncture.");
    prm.declare_entry("Penetration check interval",
                      "10",
                      Integer(1),
                      "[steps] Steps between two penetration checks (winding number of the "
                      "membrane around the mouth's particles).");
    prm.declare_entry("Penetration depth",
                      "0.5",
                      Double(0.0),
                      "[length] A puncture is a point this far behind a mouth particle (inside "
                      "the wall) found inside the membrane: more than the DPD cutoff plus the sag "
                      "of a membrane triangle draped over the wall's edge, which a wall particle "
                      "itself may poke through while the membrane is whole.");
    prm.leave_subsection();

    prm.enter_subsection("Suction");
    prm.declare_entry("Pressure",
                      "1.0",
                      Double(0.0),
                      "[kPa] Aspiration pressure dP (experiment: 0-3 kPa); total suction force "
                      "dP pi R_p^2 (R_p the holding pipette's inner radius), shared by the "
                      "membrane particles in the bore. An SI input: its simulation value "
                      "(suction_pressure_sim) follows Units/Mapping, so the same kPa is a "
                      "different run under another mapping.");
    prm.declare_entry("Reach",
                      "1.0",
                      Double(0.0),
                      "[length] The suction also pulls particles this far in front of the mouth.");
    prm.leave_subsection();

    prm.enter_subsection("Relaxation");
    prm.declare_entry("Steps",
                      "1000",
                      Integer(0),
                      "[steps] Free relaxation before suction, after the cell's assembly (the "
                      "network's contraction and the membrane links).");
    prm.declare_entry("Only",
                      "false",
                      dealii::Patterns::Bool(),
                      "true: the run ends after the free relaxation, with relaxed_state.h5 "
                      "written (the free cell, as the rest shape of a coupled cell; "
                      "Coupling/Rest shape = auto runs the particles-only scene so).");
    CellAssemblyParameters::declare_parameters(prm);
    aspiration.declare_parameters(prm, aspiration_entries);
    prm.declare_entry("Length tolerance",
                      "0.05",
                      Double(0.0),
                      "[length] A check passes when the aspirated length, averaged over the check "
                      "interval (10 samples), changed less than this from the previous interval.");
    prm.leave_subsection();

    prm.enter_subsection("Strain");
    prm.declare_entry("Neighbour radius",
                      "1.5",
                      Double(0.0),
                      "[length] Neighbours of the least-squares deformation gradient (eq 21).");
    prm.declare_entry(
        "Samples", "0", Integer(0), "[count] Cytoskeleton particles sampled (0: all).");
    prm.declare_entry("Section half thickness",
                      "1.0",
                      Double(0.0),
                      "[length] The section through the centre (normal z) is this thick each way.");
    prm.declare_entry("Histogram bins", "40", Integer(1), "[count]");
    prm.declare_entry("Histogram lower", "-0.5", dealii::Patterns::Double(), "[-] Lowest strain.");
    prm.declare_entry("Histogram upper", "0.5", dealii::Patterns::Double(), "[-] Highest strain.");
    prm.declare_entry("High strain threshold",
                      "0.1",
                      Double(0.0),
                      "[-] high_strain_fraction counts |E_nn| above this.");
    prm.declare_entry(
        "Reference histogram",
        "",
        dealii::Patterns::Anything(),
        "CSV 'lower,upper,count' (docs/analysis.md) of a measured or simulated strain "
        "histogram to compare with; empty: none.");
    prm.leave_subsection();
  }

  void
  Microinjection::parse_parameters(dealii::ParameterHandler &prm)
  {
    scene.tool_species = {"holding", "injection"};
    scene.parse_parameters(prm);
    scene.cell.rupture.stop = true;
    auto pipette            = [&](const char *name, PipetteGeometry &g, double &gap) {
      prm.enter_subsection(name);
      g.inner_radius   = prm.get_double("Inner radius");
      g.wall_thickness = prm.get_double("Wall thickness");
      g.length         = prm.get_double("Length");
      g.spacing        = prm.get_double("Spacing");
      gap              = prm.get_double("Gap");
      prm.leave_subsection();
    };
    pipette("Holding pipette", holding, holding_gap);
    pipette("Injection pipette", injection, injection_gap);
    prm.enter_subsection("Holding pipette");
    holding_enabled    = prm.get_bool("Enabled");
    rim_penalty_factor = prm.get_double("Contact penalty factor");
    prm.leave_subsection();
    prm.enter_subsection("Injection pipette");
    speed                = prm.get_double("Speed");
    max_travel           = prm.get_double("Max travel");
    sample_interval      = prm.get_integer("Sample interval");
    stop_at_penetration  = prm.get_bool("Stop at penetration");
    penetration_interval = prm.get_integer("Penetration check interval");
    penetration_depth    = prm.get_double("Penetration depth");
    prm.leave_subsection();
    prm.enter_subsection("Suction");
    pressure_kPa  = prm.get_double("Pressure");
    suction_reach = prm.get_double("Reach");
    prm.leave_subsection();
    prm.enter_subsection("Relaxation");
    relax_steps     = prm.get_integer("Steps");
    relaxation_only = prm.get_bool("Only");
    assembly.parse_parameters(prm);
    aspiration.parse_parameters(prm, "Relaxation", aspiration_entries);
    asp_tolerance = prm.get_double("Length tolerance");
    prm.leave_subsection();
    prm.enter_subsection("Strain");
    strain_radius       = prm.get_double("Neighbour radius");
    samples             = prm.get_integer("Samples");
    section_half        = prm.get_double("Section half thickness");
    bins                = prm.get_integer("Histogram bins");
    hist_lower          = prm.get_double("Histogram lower");
    hist_upper          = prm.get_double("Histogram upper");
    high_strain         = prm.get_double("High strain threshold");
    reference_histogram = prm.get("Reference histogram");
    prm.leave_subsection();

    if (pressure_kPa > 0 && !holding_enabled)
      throw InputError("Suction/Pressure: suction needs the holding pipette (Holding "
                       "pipette/Enabled is false); set the pressure to 0");
    if (!(hist_upper > hist_lower))
      throw InputError("Strain/Histogram upper: must exceed Strain/Histogram lower");
    if (!reference_histogram.empty() && !std::filesystem::is_regular_file(reference_histogram))
      throw InputError("Strain/Reference histogram: no such file '" + reference_histogram + "'");
    {
      holding.validate("Holding pipette/");
      injection.validate("Injection pipette/");
      const PairDpd check(scene.pair, scene.species());
    }
    if (holding_enabled && !(holding.inner_radius < scene.cell.radius))
      throw InputError("Holding pipette/Inner radius: must be smaller than Cell/Radius");

    model = parse_cell_model(prm);
    if (model == CellModel::continuum)
      throw InputError("Model: continuum is not built for microinjection (a finite-element "
                       "membrane has no bond or puncture rupture); the finite-element cell alone "
                       "in a holding pipette is cases/continuum_aspiration (its own scene)");
    coupled_scene.dish = false;
    coupled_scene.parse_parameters(prm);
    rest_shape_recipe.parse_parameters(prm);
    rest_shape_recipe.relaxation_length_entries = {"Relaxation/Steps"};
    rest_shape_recipe.entries_after_relaxation  = {"Suction/",
                                                   "Strain/",
                                                   "Injection pipette/Speed",
                                                   "Injection pipette/Max travel",
                                                   "Injection pipette/Penetration check interval",
                                                   "Injection pipette/Penetration depth",
                                                   "Injection pipette/Sample interval",
                                                   "Injection pipette/Stop at penetration",
                                                   "Relaxation/Aspiration min steps",
                                                   "Relaxation/Aspiration max steps",
                                                   "Relaxation/Length tolerance",
                                                   "Relaxation/Check interval",
                                                   "Relaxation/Consecutive checks"};
    // The patch lies under the injection pipette, which approaches along -y from the +y side.
    coupled_scene.patch.centre_direction = Eigen::Vector3d::UnitY();
    if (model == CellModel::coupled)
      {
        coupled_scene.patch.validate(scene.cell.radius);
        if (!holding_enabled)
          throw InputError("Holding pipette/Enabled: a coupled cell has no dish; the holding "
                           "pipette is what holds its finite-element part");
        if (!(rim_penalty_factor > 0))
          throw InputError("Holding pipette/Contact penalty factor: must be positive");
        // The pipette acts on the ball where it is the whole cell (alpha = 0): its outer rim, on
        // the undeformed sphere at polar angle theta from the -y pole, must lie beyond the
        // handshake shell around the +y pole (chord 2 R cos(theta / 2) between the two).
        const double R     = scene.cell.radius;
        const double theta = std::asin(std::min(1.0, holding.outer_radius() / R));
        const double reach = coupled_scene.patch.patch_radius + coupled_scene.patch.shell_width;
        if (!(reach < 2 * R * std::cos(0.5 * theta)))
          throw InputError("Coupling/Patch radius: the patch and its handshake shell (R_patch + "
                           "width " +
                           format_double(reach) +
                           ") reach the holding pipette's rim on the far side of the cell");
      }

    // Layout on the y axis: holding pipette below (-y), injection pipette above (+y).
    const double margin = 2.0;
    const double half_x = scene.cell.radius + std::max(holding.outer_radius(), 1.0) + margin;
    const double y0     = margin + holding.length + holding_gap + scene.cell.radius;
    scene.cell.centre   = Eigen::Vector3d(half_x, y0, half_x);
    holding.axis        = -Eigen::Vector3d::UnitY();
    holding.mouth =
        scene.cell.centre - (scene.cell.radius + holding_gap) * Eigen::Vector3d::UnitY();
    injection.axis = Eigen::Vector3d::UnitY();
    injection.mouth =
        scene.cell.centre + (scene.cell.radius + injection_gap) * Eigen::Vector3d::UnitY();
    box_lengths = {{2 * half_x,
                    y0 + scene.cell.radius + injection_gap + injection.length + margin,
                    2 * half_x}};
    // Bad geometry: a pipette overlapping the cell at the start.
    const double cutoff = 0.5;
    if (holding_enabled &&
        !(min_distance(pipette_points(holding), scene.cell.centre) > scene.cell.radius + 0.25))
      throw InputError("Holding pipette/Gap: the holding pipette overlaps the cell at the start");
    if (!(min_distance(pipette_points(injection), scene.cell.centre) > scene.cell.radius + 0.25))
      throw InputError(
          "Injection pipette/Gap: the injection pipette overlaps the cell at the start");
    (void)cutoff;
    // The suction acts inside the bore's radius: the ball is refined there as at the patch.
    const Eigen::Vector3d pole = scene.cell.centre - scene.cell.radius * Eigen::Vector3d::UnitY();
    coupled_scene.continuum.geometry.extra_refinements = {
        {to_vec(pole), holding.outer_radius() + 1.0}};
  }

  void
  Microinjection::run(RunContext &context)
  {
    const RestShapeStart start =
        model == CellModel::coupled
            ? start_in_rest_shape(context, rest_shape_recipe, coupled_scene.patch)
            : RestShapeStart{};
    if (start.relaxation_steps)
      relax_steps = *start.relaxation_steps;
    Run run(context, scene, model == CellModel::coupled ? &coupled_scene.patch : nullptr);
    report_rest_shape(context.results, start);
    run_reporting_instability([&] {
      set_up(run);
      assemble(run);
      relax(run);
      if (relaxation_only)
        return;
      aspirate(run);
      inject(run);
      analyse(run);
    });
    // A relaxation alone has nothing to draw.
    run.finish(relaxation_only ? std::filesystem::path()
                               : std::filesystem::path(CELLMECH_SOURCE_DIR) /
                                     "cases/microinjection/plot_microinjection.py");
  }

  double
  Microinjection::aspirated_length(const Run &run) const
  {
    if (run.coupled)
      {
        // The ball's surface point on the pipette axis, a hair inside the mesh (its faces are
        // chords of the sphere between vertices).
        const Eigen::Vector3d X = scene.cell.centre + (scene.cell.radius - 1e-3) * holding.axis;
        const auto            u = run.coupled->solid().evaluate({to_vec(X)}).displacement[0];
        const Eigen::Vector3d x = X + Eigen::Vector3d(u[0], u[1], u[2]);
        return std::max(0.0, (x - holding.mouth).dot(holding.axis));
      }
    const ParticleSystem &system = run.system();
    double                best   = 0;
    for (const auto id : run.membrane_ids)
      {
        const auto            i = system.index(id);
        const Eigen::Vector3d d =
            Eigen::Vector3d(system.x[i], system.y[i], system.z[i]) - holding.mouth;
        const double a = d.dot(holding.axis);
        if (a > 0 && (d - a * holding.axis).norm() < holding.inner_radius)
          best = std::max(best, a);
      }
    return best;
  }

  std::shared_ptr<continuum::ContactBoundary>
  Microinjection::holding_contact() const
  {
    // The pipette in its own frame (bore along +z from the mouth at the origin), placed on the
    // holding pipette's axis. The rounded lip: its capsule's inner side is the bore (r = R_p, as
    // the particle wall) and one smooth normal covers rim and inner wall, which centres the
    // aspirated tongue (a flat rim would leave the frictionless ball free to slide sideways).
    // The gap of the displaced point: the ball crosses the holding gap as a body before it
    // touches the rim.
    // The ball's cells at the pipette are as fine as at the patch (extra_refinements).
    continuum::GeometryParameters geometry = coupled_scene.continuum.geometry;
    geometry.shape                         = "ball";
    geometry.ball_radius                   = scene.cell.radius;
    const double       h                   = geometry.finest_cell_size();
    const auto        &material            = coupled_scene.continuum.material;
    const double       dP                  = scene.units.from_pressure_Pa(pressure_kPa * 1e3);
    continuum::Pipette pip;
    pip.axis_point       = {0, 0, 0};
    pip.mouth_z          = 0;
    pip.inner_radius     = holding.inner_radius;
    pip.wall_thickness   = holding.wall_thickness;
    pip.wall_length      = std::max(holding.length, 0.5 * holding.wall_thickness);
    pip.lip              = continuum::Pipette::Lip::rounded;
    pip.linearized       = false;
    pip.penalty          = rim_penalty_factor * material.instantaneous_young_modulus() / h;
    pip.suction_pressure = [dP](double) { return dP; };
    pip.boundary_ids     = {0};
    try
      {
        auto placed = std::make_shared<continuum::PlacedContact>(
            std::make_shared<continuum::PipetteBoundary>(pip),
            pip.boundary_ids,
            to_vec(holding.mouth),
            to_vec(holding.axis));
        placed->enabled = false;
        return placed;
      }
    catch (const continuum::ContinuumInputError &e)
      {
        throw InputError("Holding pipette/" + e.parameter() + ": " + e.reason());
      }
  }

  void
  Microinjection::set_up(Run &run) const
  {
    // Coupled: no particles at the holding pipette; it acts on the ball.
    std::vector<std::uint32_t> holding_ids;
    const bool                 coupled = model == CellModel::coupled;
    if (holding_enabled && !coupled)
      holding_ids = run.add_tool("holding", pipette_points(holding));
    run.injection_ids = run.add_tool("injection", pipette_points(injection));
    run.membrane_ids  = run.cell().membrane_ids();
    run.strain_ids    = run.cell().cytoskeleton_ids();
    if (run.strain_ids.empty())
      run.strain_ids = run.membrane_ids;
    Engine &eng = run.start_engine(
        box_lengths, assembly, coupled ? coupled_scene.coupling.patch_friction : 0.0);
    ParticleSystem &system = run.system();
    if (!holding_ids.empty())
      eng.add_rigid_body(RigidBody(
          "holding pipette", holding_ids, system, PrescribedMotion::fixed(), holding.mouth));
    eng.add_rigid_body(RigidBody("injection pipette",
                                 run.injection_ids,
                                 system,
                                 PrescribedMotion::fixed(),
                                 injection.mouth));
    run.context().results.set_particle_count(system.size());
    if (coupled)
      {
        run.coupled = std::make_unique<CoupledCell>(
            coupled_scene,
            scene.cell,
            run,
            std::vector<std::shared_ptr<continuum::ContactBoundary>>{holding_contact()});
        set_sim_result(run.context().results,
                       scene.units,
                       "mean_edge_length",
                       run.cell().mean_edge_length,
                       "um");
      }
  }

  void
  Microinjection::assemble(Run &run) const
  {
    // The network contracts, then the links form.
    Engine    &eng = run.engine();
    WholeCell &wc  = run.cell();
    auto      *cell_assembly =
        eng.attach(std::make_unique<CellAssembly>(wc, scene.cell, assembly.shrink_rate, true));
    eng.setup();
    const unsigned long long max_assembly = 200000;
    const auto               phase        = run.run_phase("assembly", max_assembly);
    eng.remove_plugin(cell_assembly);
    if (wc.rupture->count() > 0)
      throw RunFailure("a membrane bond broke while the network contracted: " +
                       wc.rupture->describe_first());
    if (!wc.linked)
      throw RunFailure("Relaxation/Rest length shrink rate: the network had not contracted "
                       "after " +
                       std::to_string(max_assembly) + " steps");
    run.context().results.set_result("assembly_steps", static_cast<double>(phase.steps));
    run.context().results.set_result("membrane_links", static_cast<double>(wc.links.size()));
  }

  void
  Microinjection::relax(Run &run) const
  {
    run.run_phase("relaxation", relax_steps);
    if (run.cell().rupture->count() > 0)
      throw RunFailure("a membrane bond broke during the free relaxation: " +
                       run.cell().rupture->describe_first());
    run.end_relaxation();
    // The free cell before the suction: what a coupled cell takes its rest shape from.
    run.save_state("relaxed_state.h5");
    if (run.coupled)
      run.coupled->output(run.context().results.directory().string(),
                          "relaxed",
                          "relaxed_state.h5",
                          run.system().size());
  }

  void
  Microinjection::aspirate(Run &run) const
  {
    // Suction: dP pi R_p^2 along the pipette axis, shared by the membrane particles in the bore or
    // within Reach of the mouth; it joins the engine now, after the free relaxation.
    Engine      &eng       = run.engine();
    auto        &results   = run.context().results;
    const double f_suction = scene.units.from_pressure_Pa(pressure_kPa * 1e3) * M_PI *
                             holding.inner_radius * holding.inner_radius;
    // Suction/Pressure is an SI input: its simulation value depends on the mapping.
    set_si_result(results, scene.units, "suction_pressure", pressure_kPa, "kPa");
    set_sim_result(results, scene.units, "suction_force_total", f_suction, "nN");
    const bool    suction      = holding_enabled && f_suction > 0;
    SuctionForce *suction_term = nullptr;
    if (run.coupled)
      run.coupled->solid().set_contact_enabled("pipette", true);
    else if (suction)
      {
        std::vector<bool> mask(run.species().size(), false);
        mask[run.species().index("membrane")] = true;
        auto term                             = std::make_unique<SuctionForce>(mask,
                                                   holding.mouth,
                                                   holding.axis,
                                                   holding.inner_radius,
                                                   holding.length,
                                                   suction_reach,
                                                   f_suction);
        suction_term                          = term.get();
        eng.add_force_term(std::move(term));
      }
    CsvTable asp_csv = results.open_csv(
        "aspiration.csv",
        {"step", "time", "aspirated_length", "aspirated_length_um", "particles_pulled"});
    // The aspirated length fluctuates by about +-0.1 from step to step (the deepest particle of a
    // thermal membrane): a check compares its means over 10 samples an interval.
    double       last    = aspirated_length(run);
    double       sum_L   = 0;
    unsigned int n_L     = 0;
    const auto   start   = run.system().step;
    bool         plateau = !suction;
    // What the checks compare and sum, in the run's checkpoints.
    const auto kept = track(
        run.context().checkpoint,
        "aspiration_means",
        [&] {
          return std::vector<double>{last, sum_L, double(n_L)};
        },
        [&](const std::vector<double> &v) {
          last  = v.at(0);
          sum_L = v.at(1);
          n_L   = static_cast<unsigned int>(v.at(2));
        });
    if (suction)
      {
        PlateauWatch::Hooks hooks;
        hooks.sample_every = std::max(1u, aspiration.check_interval / 10);
        hooks.sample       = [&](PluginContext &) {
          sum_L += aspirated_length(run);
          ++n_L;
        };
        hooks.check = [&](PluginContext &ctx) {
          const double L = n_L > 0 ? sum_L / n_L : aspirated_length(run);
          sum_L          = 0;
          n_L            = 0;
          asp_csv.add_row(
              {static_cast<double>(ctx.step - start),
               ctx.time,
               L,
               scene.units.length_um(L),
               suction_term ? static_cast<double>(suction_term->particles_pulled()) : 0.0});
          const bool ok = std::abs(L - last) < asp_tolerance;
          last          = L;
          return ok;
        };
        auto      *watch = eng.attach(std::make_unique<PlateauWatch>(aspiration, hooks));
        const auto phase = run.run_phase("aspiration", aspiration.max_steps);
        plateau          = watch->reached();
        results.set_result("aspiration_steps", static_cast<double>(phase.steps));
        eng.remove_plugin(watch);
      }
    else
      results.set_result("aspiration_steps", 0.0);
    asp_csv.close();
    results.set_result("aspiration_plateau", plateau ? 1.0 : 0.0);
    if (!plateau)
      {
        // Not an error (a short scene may stop early on purpose), but never silent: what follows
        // starts from a cell that is still being drawn in (too strong a suction, e.g.).
        std::ostringstream line;
        line << "aspiration: NO plateau within Relaxation/Aspiration max steps (aspirated length "
             << scene.units.length_um(last)
             << " um, still changing): the injection starts from a cell still being drawn in";
        results.add_headline(line.str());
      }
    set_sim_result(results, scene.units, "aspirated_length", last, "um");
    run.aspirated_length = last;
    run.save_state("aspirated_state.h5");
    if (run.coupled)
      {
        // What holds the ball at the plateau: the rim's push along the pipette axis, out of it.
        const auto f = run.coupled->solid().pipette_contact().force;
        set_sim_result(results,
                       scene.units,
                       "holding_rim_force",
                       -Eigen::Vector3d(f[0], f[1], f[2]).dot(holding.axis),
                       "nN");
        run.coupled->output(
            results.directory().string(), "aspirated", "aspirated_state.h5", run.system().size());
      }
    if (run.cell().rupture->count() > 0)
      throw RunFailure("a membrane bond broke during the aspiration (lower Suction/Pressure): " +
                       run.cell().rupture->describe_first());
    run.reference = positions(run.system(), run.strain_ids);
    // The section goes through the cell's centre as aspirated: the network's centroid, or, when
    // the network is only the patch, the ball's displaced centre.
    if (run.coupled)
      {
        const auto u = run.coupled->solid().evaluate({to_vec(scene.cell.centre)}).displacement[0];
        run.section_centre = scene.cell.centre + Eigen::Vector3d(u[0], u[1], u[2]);
      }
    else
      {
        run.section_centre.setZero();
        for (const auto &p : run.reference)
          run.section_centre += p / static_cast<double>(run.reference.size());
      }
  }

  void
  Microinjection::inject(Run &run) const
  {
    // The injection pipette moves towards the cell centre (-y) until a membrane bond breaks or
    // its mouth is inside the membrane.
    Engine               &eng     = run.engine();
    const ParticleSystem &system  = run.system();
    WholeCell            &wc      = run.cell();
    auto                 &results = run.context().results;
    eng.set_body_motion("injection pipette",
                        PrescribedMotion::constant_velocity(-speed * Eigen::Vector3d::UnitY()),
                        injection.mouth);
    // The mouth's particles (its first layer): one of them inside the membrane is a puncture.
    std::vector<std::uint32_t> mouth_ids;
    for (const auto id : run.injection_ids)
      {
        const auto            i = system.index(id);
        const Eigen::Vector3d d =
            Eigen::Vector3d(system.x[i], system.y[i], system.z[i]) - injection.mouth;
        if (d.dot(injection.axis) < 0.5 * injection.spacing)
          mouth_ids.push_back(id);
      }
    auto behind_mouth = [this, mouth_ids](const ParticleSystem &s) {
      std::vector<Eigen::Vector3d> points;
      for (const auto id : mouth_ids)
        {
          const auto i = s.index(id);
          points.push_back(Eigen::Vector3d(s.x[i], s.y[i], s.z[i]) +
                           penetration_depth * injection.axis);
        }
      return points;
    };
    // The patch's open cap encloses nothing: it is closed through the ball's centre.
    auto penetration = std::make_unique<MembranePenetration>(
        wc.mesh,
        behind_mouth,
        penetration_interval,
        true,
        run.coupled ? std::optional<Eigen::Vector3d>(run.section_centre) : std::nullopt);
    if (penetration->check(system, eng.box()).inside)
      throw RunFailure("Injection pipette/Gap: the injection pipette's mouth is inside the "
                       "membrane before the injection (the aspirated cell reached it)");
    MembranePenetration *watch = nullptr;
    if (stop_at_penetration)
      watch = eng.attach(std::move(penetration));
    run.t0 = system.time;
    const auto max_steps =
        static_cast<unsigned long long>(std::ceil(max_travel / speed / eng.time_step()));
    CsvTable                                    inj_csv   = results.open_csv("injection.csv",
                                        {"time",
                                                                              "depth",
                                                                              "force",
                                                                              "time_s",
                                                                              "travel_um",
                                                                              "depth_um",
                                                                              "force_nN",
                                                                              "max_bond_stretch"});
    double                                      max_force = 0, max_stretch = 0;
    const std::array<RunCheckpoint::Tracked, 2> kept{run.track("max_force", max_force),
                                                     run.track("max_stretch", max_stretch)};
    // The cell pushes back along +y, against the motion: that is the injection force.
    auto sample = [&](PluginContext &ctx, const std::vector<Eigen::Vector3d> &mean) {
      const double travel  = speed * (system.time - run.t0);
      const double stretch = wc.rupture->max_stretch(system, ctx.box, system.time);
      max_force            = std::max(max_force, mean[0].y());
      max_stretch          = std::max(max_stretch, stretch);
      inj_csv.add_row({system.time - run.t0,
                       travel - injection_gap,
                       mean[0].y(),
                       scene.units.time_seconds(system.time - run.t0),
                       scene.units.length_um(travel),
                       scene.units.length_um(travel - injection_gap),
                       scene.units.force_nN(mean[0].y()),
                       stretch});
    };
    auto      *sampler = eng.attach(std::make_unique<RigidBodyForceSampler>(
        std::vector<std::string>{"injection pipette"}, sample_interval, sample));
    const auto phase   = run.run_phase("injection", max_steps);
    inj_csv.close();
    eng.remove_plugin(sampler);
    if (watch)
      {
        run.penetration = watch->last_finding();
        eng.remove_plugin(watch);
      }
    run.ruptured = wc.rupture->count() > 0;
    if (phase.stop_reason)
      results.set_stop_reason(*phase.stop_reason);
    const double travel = speed * (system.time - run.t0);
    const bool   ended  = run.ruptured || run.penetration.inside;
    results.set_result("ruptured", ended ? 1.0 : 0.0);
    results.set_result("rupture_by_bond", run.ruptured ? 1.0 : 0.0);
    results.set_result("rupture_by_penetration", run.penetration.inside ? 1.0 : 0.0);
    results.set_result("mouth_particles", static_cast<double>(mouth_ids.size()));
    set_sim_result(results, scene.units, "max_injection_force", max_force, "nN");
    results.set_result("max_bond_stretch_sampled", max_stretch);
    set_sim_result(results, scene.units, "rupture_depth", travel - injection_gap, "um");
    set_sim_result(results, scene.units, "rupture_time", system.time - run.t0, "s");
    set_sim_result(results, scene.units, "injection_speed", speed, "um_per_s");
    run.save_state("rupture_state.h5");
    if (run.coupled)
      run.coupled->output(
          results.directory().string(), "rupture", "rupture_state.h5", run.system().size());
  }

  void
  Microinjection::analyse(Run &run) const
  {
    // Strain at rupture against the aspirated state.
    const ParticleSystem            &system      = run.system();
    const WholeCell                 &wc          = run.cell();
    auto                            &results     = run.context().results;
    const auto                      &units       = scene.units;
    const auto                      &reference   = run.reference;
    const auto                      &strain_ids  = run.strain_ids;
    const auto                      &penetration = run.penetration;
    const bool                       rupture     = run.ruptured;
    const double                     travel      = speed * (system.time - run.t0);
    const double                     last        = run.aspirated_length;
    const double                     t0          = run.t0;
    const auto                       current     = positions(system, strain_ids);
    std::vector<analysis::Vector<3>> ref3(reference.begin(), reference.end()),
        cur3(current.begin(), current.end());
    const auto chosen = analysis::sample_indices(
        strain_ids.size(), samples == 0 ? strain_ids.size() : samples, scene.engine.seed);
    analysis::StrainOptions opt;
    opt.radius                           = strain_radius;
    const auto                   strains = analysis::local_strains<3>(ref3, cur3, chosen, opt);
    const Eigen::Vector3d        centre  = run.section_centre;
    std::vector<Eigen::Vector3d> sampled_ref;
    for (const auto &ls : strains.strains)
      sampled_ref.push_back(reference[ls.particle]);
    const auto section = analysis::plane_section(
        sampled_ref, centre, Eigen::Vector3d::UnitZ(), section_half, -Eigen::Vector3d::UnitY());
    std::vector<double> section_strain;
    CsvTable            map_csv =
        results.open_csv("strain_section.csv", {"u_um", "v_um", "strain", "x", "y", "z"});
    for (std::size_t q = 0; q < section.indices.size(); ++q)
      {
        const auto  &ls = strains.strains[section.indices[q]];
        const double e  = analysis::normal_strain<3>(ls.E, analysis::Vector<3>::UnitY());
        section_strain.push_back(e);
        const auto &x = current[ls.particle];
        map_csv.add_row({units.length_um(section.coordinates[q].x()),
                         units.length_um(section.coordinates[q].y()),
                         e,
                         x.x(),
                         x.y(),
                         x.z()});
      }
    map_csv.close();
    if (section_strain.empty())
      throw RunFailure("strain: no sampled particle in the section (raise Strain/Section half "
                       "thickness or Strain/Samples)");
    const auto hist = analysis::make_histogram(
        section_strain, analysis::uniform_edges(hist_lower, hist_upper, bins));
    {
      std::ofstream out(results.temporary_path("strain_histogram.csv"));
      analysis::write_histogram_csv(out, hist);
    }
    results.commit_file("strain_histogram.csv");
    const auto sum_s = analysis::summarize_samples(section_strain, high_strain);
    results.set_result("strain_samples", static_cast<double>(sum_s.count));
    results.set_result("strain_mean", sum_s.mean);
    results.set_result("strain_p05", sum_s.p05);
    results.set_result("strain_p95", sum_s.p95);
    results.set_result("high_strain_fraction", sum_s.fraction_above);
    results.set_result(
        "strain_skipped",
        static_cast<double>(strains.skipped_too_few_neighbours + strains.skipped_degenerate));
    if (!reference_histogram.empty())
      {
        const auto ref = analysis::read_histogram_csv(reference_histogram);
        const auto c   = analysis::compare_histograms(hist, ref, true);
        results.set_result("js_divergence", c.js_divergence);
        results.set_result("jaccard", c.jaccard);
        results.set_result("bhattacharyya_distance", c.bhattacharyya_distance);
      }
    std::ostringstream line;
    if (rupture)
      line << "membrane ruptured (" << wc.rupture->describe_first() << ")";
    else if (penetration.inside)
      line << "membrane punctured: the pipette wall " << penetration_depth
           << " behind its mouth, at (" << penetration.where.x() << ", " << penetration.where.y()
           << ", " << penetration.where.z() << ") is inside the membrane (winding number "
           << penetration.winding << "), no bond over the threshold (largest "
           << wc.rupture->max_stretch(system, run.engine().box(), system.time) << " l0), step "
           << system.step << ", t = " << system.time << ";";
    else
      line << "NO rupture within Injection pipette/Max travel";
    line << " at depth " << units.length_um(travel - injection_gap) << " um after "
         << units.time_seconds(system.time - t0) << " s; aspirated length " << units.length_um(last)
         << " um";
    results.add_headline(line.str());
    std::ostringstream line2;
    line2 << "strain along the injection axis (section, " << sum_s.count << " particles): mean "
          << sum_s.mean << ", p05 " << sum_s.p05 << ", p95 " << sum_s.p95 << ", |E| > "
          << high_strain << ": " << sum_s.fraction_above;
    results.add_headline(line2.str());
    if (run.coupled)
      {
        Observables o;
        run.engine().observe_now(o);
        run.coupled->report(results, o.potential_energy());
        std::ostringstream c;
        c << "coupled: " << system.size() << " particles (" << run.coupled->tether().ids().size()
          << " in the handshake, " << run.coupled->particles_per_fe_cell() << " per FE cell), "
          << run.coupled->solid().n_dofs() << " FE dofs, " << run.coupled->driver().windows()
          << " windows; the strain is the patch's network";
        results.add_headline(c.str());
      }
  }

  CELLMECH_REGISTER_EXPERIMENT(Microinjection,
                               "microinjection",
                               "Microinjection of the whole cell held by a suction pipette: "
                               "rupture depth and time, strain along the injection axis, "
                               "histogram and its comparison with a reference.")
} // namespace cellmech
