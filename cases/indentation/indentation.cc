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
#include "cases/common/errors.h"
#include "cases/common/experiment.h"
#include "cases/common/plotting.h"
#include "cases/common/progress.h"
#include "cases/common/result_sink.h"
#include "particles/builders/cone_probe.h"
#include "particles/builders/substrate.h"
#include "particles/builders/whole_cell.h"
#include "particles/core/region.h"
#include "particles/core/units.h"
#include "particles/engine.h"
#include "particles/forces/external_field.h"
#include "particles/forces/langevin_thermostat.h"
#include "particles/forces/pair_dpd.h"
#include "particles/membrane/membrane_observables.h"
#include "particles/membrane/membrane_rupture.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/timer.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#ifndef CELLMECH_SOURCE_DIR
#define CELLMECH_SOURCE_DIR "."
#endif

namespace cellmech
{
  namespace
  {
    using namespace particles;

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

    double
    potential_energy(const Observables &o)
    {
      double e = 0;
      for (const auto &t : o.term_energy)
        e += t.second;
      return e;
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

    /// Height (z extent) of the membrane.
    double
    cell_height(const ParticleSystem &s, const std::vector<std::uint32_t> &ids)
    {
      double lo = 1e300, hi = -1e300;
      for (const auto id : ids)
        {
          const double z = s.z[s.index(id)];
          lo             = std::min(lo, z);
          hi             = std::max(hi, z);
        }
      return hi - lo;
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

    WholeCellParameters cell;
    ConeProbeGeometry   probe;
    SubstrateGeometry   substrate;
    double              gap = 0.5, speed = 0.05, max_depth = 1.2;
    double              substrate_side  = 13;
    double              settling_force  = 1e-3;
    unsigned int        sample_interval = 50;
    // Relaxation plateau.
    unsigned int           relax_min = 2000, relax_max = 20000, relax_check = 500, relax_checks = 3;
    double                 energy_tolerance = 1e-3, shape_tolerance = 1e-2;
    CellAssemblyParameters assembly;
    // Analysis.
    double                poisson = 0.5, window_min_um = 0.4, window_max_um = 0.8;
    double                contact_force   = 20;
    unsigned int          contact_samples = 5;
    Engine::Parameters    engine;
    PairDpd::Parameters   pair;
    particles::Units      units;
    std::array<double, 3> box_lengths{{1, 1, 1}};
  };

  void
  Indentation::declare_parameters(dealii::ParameterHandler &prm) const
  {
    using dealii::Patterns::Double;
    using dealii::Patterns::Integer;
    WholeCellParameters::declare_parameters(prm);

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
    prm.leave_subsection();

    prm.enter_subsection("Relaxation");
    prm.declare_entry("Min steps", "2000", Integer(0), "[steps] Relax at least this long.");
    prm.declare_entry("Max steps",
                      "20000",
                      Integer(0),
                      "[steps] Give up waiting for the plateau after this many steps (reported as "
                      "relaxation_plateau = 0).");
    prm.declare_entry(
        "Check interval", "500", Integer(1), "[steps] Steps between two plateau checks.");
    prm.declare_entry("Consecutive checks",
                      "3",
                      Integer(1),
                      "[count] The plateau holds when this many checks in a row pass.");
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
    CellAssemblyParameters::declare_parameters(prm);
    prm.leave_subsection();

    prm.enter_subsection("Analysis");
    prm.declare_entry("Poisson ratio", "0.5", Double(0.0, 0.5), "[-] nu of Sneddon's model.");
    prm.declare_entry(
        "Depth min", "0.4", Double(0.0), "[um] Start of the fit window (paper: 0.4).");
    prm.declare_entry("Depth max", "0.8", Double(0.0), "[um] End of the fit window (paper: 0.8).");
    prm.declare_entry("Contact force",
                      "20",
                      Double(0.0),
                      "[force] Contact: the sampled force exceeds this (and the noise of the "
                      "first samples)...");
    prm.declare_entry(
        "Contact samples", "5", Integer(1), "[count] ...for this many samples in a row.");
    prm.leave_subsection();

    Engine::Parameters::declare_parameters(prm);
    prm.enter_subsection("Integrator");
    prm.set("Time step", "5e-4");
    prm.leave_subsection();
    PairDpd::Parameters::declare_parameters(prm);
    // Table 2; probe and substrate are frozen and do not interact with each other.
    prm.enter_subsection("Pair DPD");
    prm.set("Interactions",
            "membrane-membrane: 100/45/0.5; membrane-actin: 100/45/0.5; membrane-acp: 100/45/0.5; "
            "membrane-probe: 100/65/0.25; membrane-substrate: 100/65/0.25; "
            "actin-actin: 100/65/0.25; actin-acp: 100/65/0.25; actin-probe: 100/65/0.25; "
            "actin-substrate: 100/65/0.25; acp-acp: 100/65/0.25; acp-probe: 100/65/0.25; "
            "acp-substrate: 100/65/0.25; probe-probe: none; probe-substrate: none; "
            "substrate-substrate: none");
    prm.leave_subsection();
    particles::Units::declare_parameters(prm);
  }

  void
  Indentation::parse_parameters(dealii::ParameterHandler &prm)
  {
    cell.parse_parameters(prm);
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
    substrate_side    = prm.get_double("Side");
    substrate.layers  = prm.get_integer("Layers");
    settling_force    = prm.get_double("Settling force");
    substrate.spacing = prm.get_double("Spacing");
    prm.leave_subsection();
    prm.enter_subsection("Relaxation");
    relax_min        = prm.get_integer("Min steps");
    relax_max        = prm.get_integer("Max steps");
    relax_check      = prm.get_integer("Check interval");
    relax_checks     = prm.get_integer("Consecutive checks");
    energy_tolerance = prm.get_double("Energy tolerance");
    shape_tolerance  = prm.get_double("Shape tolerance");
    assembly.parse_parameters(prm);
    prm.leave_subsection();
    prm.enter_subsection("Analysis");
    poisson         = prm.get_double("Poisson ratio");
    window_min_um   = prm.get_double("Depth min");
    window_max_um   = prm.get_double("Depth max");
    contact_force   = prm.get_double("Contact force");
    contact_samples = prm.get_integer("Contact samples");
    prm.leave_subsection();
    engine.parse_parameters(prm);
    pair.parse_parameters(prm);
    units.parse_parameters(prm);
    cell.kBT = pair.kBT;

    if (relax_max < relax_min)
      throw InputError("Relaxation/Max steps: must be at least Relaxation/Min steps");
    if (!(window_max_um > window_min_um))
      throw InputError("Analysis/Depth max: must exceed Analysis/Depth min");
    if (units.length_um(max_depth) < window_max_um)
      throw InputError("Probe/Max depth: " + format_double(units.length_um(max_depth)) +
                       " um is shallower than Analysis/Depth max");
    if (!(substrate_side >= cell.radius))
      throw InputError("Substrate/Side: must be at least Cell/Radius, the cell would roll off");
    {
      probe.validate("Probe/");
      substrate.validate("Substrate/");
      const PairDpd check(pair, whole_cell_species({"probe", "substrate"}));
    }
    lay_out();
    // Bad geometry: the probe must start outside the cell (with a cutoff of clearance).
    const auto   points    = cone_probe_points(probe);
    const double clearance = min_distance(points, cell.centre) - cell.radius;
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
    const double half   = 0.5 * std::max(substrate_side, 2 * cell.radius) + margin;
    const double bottom = margin + 0.5 * substrate.spacing * substrate.layers;
    substrate.top       = bottom;
    substrate.lower     = Eigen::Vector2d(half - 0.5 * substrate_side, half - 0.5 * substrate_side);
    substrate.upper     = Eigen::Vector2d(half + 0.5 * substrate_side, half + 0.5 * substrate_side);
    cell.centre         = Eigen::Vector3d(half, half, bottom + 0.25 + cell.radius);
    probe.tip           = cell.centre + Eigen::Vector3d(0, 0, cell.radius + gap);
    box_lengths         = {{2 * half, 2 * half, probe.tip.z() + probe.height + margin}};
  }

  void
  Indentation::run(RunContext &context)
  {
    const SpeciesTable species = whole_cell_species({"probe", "substrate"});
    ParticleSystem     system(species);
    WholeCell          wc           = build_whole_cell(system, cell);
    const auto         probe_points = cone_probe_points(probe);
    const auto         probe_ids    = add_particles(system, species.index("probe"), probe_points);
    const auto         slab_ids =
        add_particles(system, species.index("substrate"), substrate_points(substrate));
    const auto membrane_ids = wc.membrane_ids();

    Engine eng(system, Box(box_lengths, {{false, false, false}}), engine);
    eng.set_timer(&context.timer);
    eng.set_failure_state_path(context.results.directory() / "last_good_state.h5");
    eng.add_force_term(std::make_unique<PairDpd>(pair, system.species_table()));
    install(wc, eng, cell);
    LangevinThermostat *relaxation_damping =
        add_relaxation_damping(eng, species, assembly.friction, pair.kBT);
    if (settling_force > 0)
      {
        eng.add_force_term(std::make_unique<ExternalField>(whole_cell_mask(species),
                                                           Region::everywhere(),
                                                           ExternalField::Shape::uniform,
                                                           Eigen::Vector3d(0, 0, -settling_force),
                                                           Eigen::Vector3d::UnitZ(),
                                                           0.0));
      }
    Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
    for (const auto &p : probe_points)
      pivot += p / static_cast<double>(probe_points.size());
    eng.add_rigid_body(RigidBody("probe", probe_ids, system, PrescribedMotion::fixed(), pivot));
    eng.add_rigid_body(RigidBody("substrate",
                                 slab_ids,
                                 system,
                                 PrescribedMotion::fixed(),
                                 Eigen::Vector3d(substrate.lower.x(), substrate.lower.y(), 0)));
    context.results.set_particle_count(system.size());
    context.results.set_result("probe_particles", static_cast<double>(probe_ids.size()));
    context.results.set_result("mean_edge_length_um", units.length_um(wc.mean_edge_length));

    unsigned long long steps = 0;
    try
      {
        eng.setup();
        // Relaxation until the potential energy and the cell's height plateau.
        CsvTable relax_csv = context.results.open_csv(
            "relaxation.csv", {"step", "time", "potential_energy", "cell_height", "acp_bonds"});
        Observables obs;
        eng.observe_now(obs);
        double       last_energy = potential_energy(obs);
        double       last_height = cell_height(system, membrane_ids);
        unsigned int passed = 0, s = 0;
        bool         plateau = false, assembled = false;
        unsigned int assembled_step = 0;
        context.progress.begin_phase("relaxation", relax_max);
        while (s < relax_max)
          {
            for (unsigned int k = 0; k < relax_check && s < relax_max; ++k, ++s)
              {
                if (!assembled && assembly_step(wc, system, cell, assembly.shrink_rate))
                  {
                    assembled      = true;
                    assembled_step = s;
                    context.results.set_result("assembled_at_step", static_cast<double>(s));
                  }
                eng.step();
                context.progress.update(s + 1, system.time);
                if (wc.rupture->count() > 0)
                  break;
              }
            if (wc.rupture->count() > 0)
              break;
            eng.observe_now(obs);
            const double energy = potential_energy(obs);
            const double height = cell_height(system, membrane_ids);
            relax_csv.add_row(
                {static_cast<double>(s),
                 system.time,
                 energy,
                 height,
                 wc.acp_bonds ? static_cast<double>(wc.acp_bonds->bonds().size()) : 0.0});
            const bool ok = std::abs(energy - last_energy) <=
                                energy_tolerance * std::max(1.0, std::abs(energy)) &&
                            std::abs(height - last_height) <= shape_tolerance * height;
            passed      = ok ? passed + 1 : 0;
            last_energy = energy;
            last_height = height;
            if (passed >= relax_checks && s >= relax_min && assembled)
              {
                plateau = true;
                break;
              }
          }
        context.progress.end_phase();
        relax_csv.close();
        steps += s;
        context.results.set_result("relaxation_steps", static_cast<double>(s));
        context.results.set_result("relaxation_plateau", plateau ? 1.0 : 0.0);
        context.results.set_result("membrane_links", static_cast<double>(wc.links.size()));
        context.results.set_result("relaxed_cell_height_um", units.length_um(last_height));
        {
          std::ostringstream line;
          line << "relaxation: " << s << " steps, "
               << (plateau ? "plateau reached" : "NO plateau within Relaxation/Max steps")
               << " (energy and height changes below " << energy_tolerance << " and "
               << shape_tolerance << " for " << relax_checks << " checks of " << relax_check
               << " steps); " << wc.links.size() << " membrane links";
          if (assembly.shrink_rate > 0)
            line << ", made when the network had contracted (step " << assembled_step << ")";
          context.results.add_headline(line.str());
        }
        if (wc.rupture->count() > 0)
          {
            eng.write_checkpoint(context.results.temporary_path("rupture_state.h5"));
            context.results.commit_file("rupture_state.h5");
            throw RunFailure("a membrane bond broke during the relaxation: " +
                             wc.rupture->describe_first() + " (state saved: rupture_state.h5)");
          }
        if (!assembled)
          throw RunFailure("Relaxation/Max steps: the as-built ACP bonds had not shrunk to their "
                           "rest length after " +
                           std::to_string(s) +
                           " steps, so the membrane was never linked to the network (raise it or "
                           "Relaxation/Rest length shrink rate)");

        if (relaxation_damping)
          relaxation_damping->set_friction(0);
        // The relaxed cell, the reference a user compares the indented state with.
        eng.write_checkpoint(context.results.temporary_path("relaxed_state.h5"));
        context.results.commit_file("relaxed_state.h5");

        // Approach: the probe moves (fast, the cell out of its reach) to Gap above the relaxed
        // cell's top under the tip, so the indentation starts where the scene says.
        const double top = highest_point_near_axis(
            system, membrane_ids, probe.tip, std::max(0.5, wc.mean_edge_length));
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
                pivot);
            for (unsigned long long k = 0; k < approach_steps; ++k)
              eng.step();
            steps += approach_steps;
            pivot.z() -= approach;
          }
        context.results.set_result("probe_approach_um", units.length_um(approach));

        // Indentation: the probe moves down at constant speed from here.
        eng.set_body_motion(
            "probe", PrescribedMotion::constant_velocity(Eigen::Vector3d(0, 0, -speed)), pivot);
        const double t0 = system.time;
        const auto   total_steps =
            static_cast<unsigned long long>(std::ceil((gap + max_depth) / speed / eng.time_step()));
        std::vector<double> travel, force;
        CsvTable            curve_csv = context.results.open_csv("force_travel.csv",
                                                      {"time",
                                                                  "travel",
                                                                  "force",
                                                                  "travel_um",
                                                                  "force_nN",
                                                                  "substrate_force_nN",
                                                                  "tip_winding"});
        // Whether the probe went through the membrane instead of indenting it: the generalised
        // winding number of the membrane at a point 0.5 above the probe's lowest particle (inside
        // the probe, beyond the cutoff and the sag of a triangle over the tip).
        std::uint32_t apex = probe_ids.front();
        for (const auto id : probe_ids)
          if (system.z[system.index(id)] < system.z[system.index(apex)])
            apex = id;
        double puncture_travel = std::numeric_limits<double>::quiet_NaN();
        context.progress.begin_phase("indentation", total_steps);
        double sum = 0, sum_substrate = 0;
        for (unsigned long long k = 1; k <= total_steps; ++k)
          {
            eng.step();
            sum += eng.rigid_body("probe").force().z();
            sum_substrate += eng.rigid_body("substrate").force().z();
            if (k % sample_interval == 0)
              {
                const double f  = sum / sample_interval;
                const double fs = sum_substrate / sample_interval;
                // Travel at the middle of the averaging window.
                const double d =
                    speed * (system.time - t0 - 0.5 * (sample_interval - 1) * eng.time_step());
                travel.push_back(d);
                force.push_back(f);
                const auto   a = system.index(apex);
                const double w =
                    membrane_winding_numbers(
                        wc.mesh,
                        system,
                        eng.box(),
                        {Eigen::Vector3d(system.x[a], system.y[a], system.z[a]) + 0.5 * probe.axis})
                        .front();
                if (w > 0.5 && std::isnan(puncture_travel))
                  puncture_travel = d;
                curve_csv.add_row({system.time,
                                   d,
                                   f,
                                   units.length_um(d),
                                   units.force_nN(f),
                                   units.force_nN(fs),
                                   w});
                sum = sum_substrate = 0;
              }
            context.progress.update(k, system.time);
          }
        context.progress.end_phase();
        curve_csv.close();
        steps += total_steps;
        // The cell at the deepest indentation: where the membrane and the network carry the load.
        eng.write_checkpoint(context.results.temporary_path("indented_state.h5"));
        context.results.commit_file("indented_state.h5");

        // Contact: the samples before the nominal contact (the gap) give the noise baseline.
        std::size_t baseline = 0;
        while (baseline < travel.size() && travel[baseline] < 0.5 * gap)
          ++baseline;
        double threshold = contact_force;
        if (baseline >= 2)
          threshold = std::max(threshold, analysis::baseline_noise_threshold(force, baseline));
        const auto contact = analysis::detect_contact(travel, force, threshold, contact_samples);
        if (!contact)
          throw RunFailure("the probe never touched the cell (force below " +
                           format_double(threshold) + " over the whole travel)");
        const auto          curve = analysis::indentation_curve(travel, force, *contact);
        std::vector<double> depth_um, force_nN;
        for (std::size_t k = 0; k < curve.depth.size(); ++k)
          {
            depth_um.push_back(units.length_um(curve.depth[k]));
            force_nN.push_back(units.force_nN(curve.force[k]));
          }
        analysis::SneddonFit fit;
        try
          {
            fit = analysis::fit_sneddon_cone(
                depth_um, force_nN, probe.half_angle, poisson, window_min_um, window_max_um);
          }
        catch (const std::invalid_argument &e)
          {
            throw RunFailure(std::string("Sneddon fit: ") + e.what());
          }
        CsvTable out = context.results.open_csv(
            "force_indentation.csv", {"depth_um", "force_nN", "sneddon_fit_nN", "in_window"});
        for (std::size_t k = 0; k < depth_um.size(); ++k)
          out.add_row({depth_um[k],
                       force_nN[k],
                       analysis::sneddon_cone_force(
                           depth_um[k], fit.young_modulus, probe.half_angle, poisson),
                       (depth_um[k] >= window_min_um && depth_um[k] <= window_max_um) ? 1.0 : 0.0});
        out.close();

        // The slope of the curve over the same window and samples as the Sneddon fit, next to
        // what the membrane alone carries as a thin elastic shell (Reissner, both poles in
        // series): the analytic check of the scale. 1 nN/um = 1e-3 N/m.
        double stiffness_N_per_m        = std::numeric_limits<double>::quiet_NaN();
        double stiffness_stderr_N_per_m = std::numeric_limits<double>::quiet_NaN();
        try
          {
            const auto line =
                analysis::fit_linear_stiffness(depth_um, force_nN, window_min_um, window_max_um);
            stiffness_N_per_m        = 1e-3 * line.stiffness;
            stiffness_stderr_N_per_m = 1e-3 * line.stiffness_stderr;
          }
        catch (const std::invalid_argument &)
          {
            // Too few samples for a line (the Sneddon fit needs two): reported as null, the
            // modulus above stands.
          }
        const double shell_stiffness_N_per_m =
            units.tension_N_per_m(analysis::membrane_shell_stiffness_on_substrate(
                cell.mu0, cell.kd, cell.kb, cell.radius));
        context.results.set_result("stiffness_N_per_m", stiffness_N_per_m);
        context.results.set_result("stiffness_stderr_N_per_m", stiffness_stderr_N_per_m);
        context.results.set_result("shell_stiffness_reissner_N_per_m", shell_stiffness_N_per_m);

        const double max_force = *std::max_element(force_nN.begin(), force_nN.end());
        context.results.set_result("young_modulus_kPa", fit.young_modulus);
        context.results.set_result("young_modulus_stderr_kPa", fit.young_modulus_stderr);
        context.results.set_result("young_modulus_two_point_kPa", fit.young_modulus_two_point);
        context.results.set_result("young_modulus", fit.young_modulus / units.pressure_kPa(1.0));
        context.results.set_result("fit_points", static_cast<double>(fit.points_used));
        context.results.set_result("max_force_nN", max_force);
        context.results.set_result("max_depth_um", depth_um.back());
        context.results.set_result("contact_travel_um", units.length_um(contact->travel));
        context.results.set_result("force_depth_rank_correlation",
                                   rank_correlation(depth_um, force_nN));
        context.results.set_result("probe_speed_um_per_s", units.velocity_m_per_s(speed) * 1e6);
        context.results.set_result("membrane_bonds_broken",
                                   static_cast<double>(wc.rupture->count()));
        const double puncture_depth_um = units.length_um(puncture_travel - contact->travel);
        context.results.set_result("probe_punctured", std::isnan(puncture_travel) ? 0.0 : 1.0);
        context.results.set_result("probe_puncture_depth_um", puncture_depth_um);
        std::ostringstream line;
        line << "Young's modulus (Sneddon cone, " << window_min_um << "-" << window_max_um
             << " um): " << fit.young_modulus << " +- " << fit.young_modulus_stderr
             << " kPa least squares, ";
        if (std::isnan(fit.young_modulus_two_point))
          line << "no two-point estimate (the force does not grow across the window)";
        else
          line << fit.young_modulus_two_point << " kPa two-point";
        line << " (paper: 17.96 simulated, 17.63 +- 5.10 measured)";
        context.results.add_headline(line.str());
        std::ostringstream line2;
        line2 << "max force " << max_force << " nN at depth " << depth_um.back()
              << " um; contact at probe travel " << units.length_um(contact->travel) << " um";
        context.results.add_headline(line2.str());
        std::ostringstream line_stiffness;
        line_stiffness << "stiffness over the window " << stiffness_N_per_m << " +- "
                       << stiffness_stderr_N_per_m
                       << " N/m; the bare membrane as a thin shell on the substrate (Reissner) "
                       << shell_stiffness_N_per_m << " N/m";
        context.results.add_headline(line_stiffness.str());
        if (!std::isnan(puncture_travel))
          {
            std::ostringstream line3;
            line3 << "the probe went through the membrane at depth " << puncture_depth_um
                  << " um (tip inside the membrane's surface): beyond it the force is not that of "
                     "an indentation";
            if (puncture_depth_um < window_max_um)
              line3 << ", and the Sneddon window reaches past it";
            context.results.add_headline(line3.str());
          }
      }
    catch (const InstabilityError &e)
      {
        throw RunFailure(e.what());
      }
    context.results.set_steps(steps);
    draw_plots(std::filesystem::path(CELLMECH_SOURCE_DIR) / "cases/indentation/plot_indentation.py",
               context.results.directory(),
               context.quiet);
  }

  CELLMECH_REGISTER_EXPERIMENT(Indentation,
                               "indentation",
                               "AFM indentation of the whole cell (membrane + cytoskeleton) on a "
                               "substrate by a rigid 18-degree cone: force-indentation curve, "
                               "Sneddon Young's modulus.")
} // namespace cellmech
