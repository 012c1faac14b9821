// Bulk shear rheology of the cross-linked filament network (paper section 2.1.5, Figure 2): the
// network generated and relaxed in a periodic box, the bottom slab immobilized, Lees-Edwards
// oscillatory strain gamma0 sin(2 pi f t) at a list of frequencies, sinusoid fits of the shear
// stress, G' and G'' against f, the crossover and the high-frequency power law. The same protocol
// on a plain DPD fluid ("Material = fluid") is the pipeline check G' = 0, G'' = 2 pi f eta.

#include "cases/common/errors.h"
#include "cases/common/experiment.h"
#include "cases/common/plotting.h"
#include "cases/common/progress.h"
#include "cases/common/result_sink.h"
#include "cases/common/run_checkpoint.h"
#include "cases/common/scene_units.h"
#include "cases/cytoskeleton_rheology/oscillatory_shear.h"
#include "particles/builders/fluid_fill.h"
#include "particles/core/units.h"
#include "particles/cytoskeleton/network_generator.h"
#include "particles/cytoskeleton/rest_length_shrink.h"
#include "particles/engine.h"
#include "particles/forces/langevin_thermostat.h"
#include "particles/forces/pair_dpd.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/timer.h>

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
    using namespace particles::cytoskeleton;

    std::vector<double>
    parse_list(const std::string &text)
    {
      std::vector<double> values;
      std::stringstream   in(text);
      std::string         item;
      while (std::getline(in, item, ','))
        if (item.find_first_not_of(" \t") != std::string::npos)
          values.push_back(std::stod(item));
      return values;
    }

    /// The network_* results and the headline of a cross-linked network.
    void
    report_network(RunContext &context, const Connectivity &c, const std::string &prefix)
    {
      auto &r = context.results;
      r.set_result("network_filaments", static_cast<double>(c.n_filaments));
      r.set_result("network_crosslinks", static_cast<double>(c.n_crosslinks));
      r.set_result("network_crosslinks_per_filament", c.crosslinks_per_filament);
      r.set_result("network_largest_cluster_fraction", c.largest_cluster_fraction);
      std::ostringstream line;
      line << prefix << c.n_filaments << " filaments, " << c.n_crosslinks << " cross-links ("
           << c.crosslinks_per_filament << " per filament), largest cluster "
           << c.largest_cluster_fraction << " of the beads";
      r.add_headline(line.str());
    }
  } // namespace

  /// [force] Confining force on fluid particles that enter a plate's height range (Driving =
  /// plates, Material = fluid): stops a particle of thermal energy within kBT / 100 = 0.01, holds
  /// the fluid's pressure (~24) with a layer of 0.24 / 3 = 0.08 inside the plate, and changes a
  /// velocity by 100 dt per step (0.05 at dt = 5e-4).
  constexpr double fluid_wall_force = 100;

  class CytoskeletonRheology : public Experiment
  {
  public:
    void
    declare_parameters(dealii::ParameterHandler &prm) const override;
    void
    parse_parameters(dealii::ParameterHandler &prm) override;
    void
    run(RunContext &context) override;

  private:
    /// The diffusive polymerization phase: runs it, writes polymerization.csv and the
    /// polymerization_* and network_* results; returns its steps.
    std::uint64_t
    run_polymerization(RunContext         &context,
                       Engine             &engine,
                       const Network      &network,
                       const BondHarmonic &acp_bonds,
                       LangevinThermostat *thermostat) const;

    bool                          fluid = false;
    NetworkParameters             network;
    double                        bead_density  = 2698 / (4.0 / 3.0 * M_PI * 512.0);
    double                        fluid_density = 3, fluid_box = 8;
    double                        max_bond_length = 1.0;
    bool                          kinetics        = true;
    BellDemboParameters           binding;
    bool                          diffusive = false;
    PolymerizationParameters      polymerization;
    Engine::Parameters            engine;
    PairDpd::Parameters           pair;
    unsigned int                  relaxation_steps = 4000;
    double                        shrink_per_step  = 1e-4;
    bool                          torsions_after   = true;
    std::vector<double>           frequencies;
    rheology::OscillationProtocol protocol;
    double                        immobilized = 0.05;
    bool                          plates      = false;
    particles::Units              units;
  };

  void
  CytoskeletonRheology::declare_parameters(dealii::ParameterHandler &prm) const
  {
    using dealii::Patterns::Bool;
    using dealii::Patterns::Double;
    using dealii::Patterns::Integer;
    using dealii::Patterns::Selection;
    prm.enter_subsection("Sample");
    prm.declare_entry("Material",
                      "network",
                      Selection("network|fluid"),
                      "What is sheared: the cross-linked filament network, or a plain DPD fluid "
                      "(the pipeline check against the engine's viscosity).");
    prm.declare_entry("Bead density",
                      "1.2578",
                      Double(0.0),
                      "[1/length^3] Filament beads per volume; sets the cubic box side "
                      "(N_a / density)^(1/3). Default: Table 1's 2698 beads in the cell of "
                      "radius 8.");
    prm.declare_entry(
        "Fluid density", "3", Double(0.0), "[1/length^3] Density of the fluid sample.");
    prm.declare_entry("Fluid box", "8", Double(0.0), "[length] Side of the fluid sample's cube.");
    prm.declare_entry("Max bond length",
                      "1.0",
                      Double(0.0),
                      "[length] A network bond longer than this stops the run (over-stretched).");
    prm.leave_subsection();

    prm.enter_subsection("Network");
    NetworkParameters::declare_parameters(prm);
    prm.declare_entry(
        "Polymerization",
        "static",
        Selection("static|diffusive"),
        "How the ACPs cross-link the filaments before the relaxation. static: at generation, "
        "closest bead pairs within the cross-link reach each take an ACP (the binding in the "
        "limit k_on dt -> infinity on the static arrangement). diffusive: every ACP starts free "
        "at a random point and the DPD dynamics and the Bell-Dembo kinetics run at the "
        "accelerated on-rate of the Diffusive polymerization section until its end criterion "
        "(the cross-link reach is then unused).");
    prm.leave_subsection();

    prm.enter_subsection("Diffusive polymerization");
    PolymerizationParameters::declare_parameters(prm);
    prm.leave_subsection();

    prm.enter_subsection("Kinetics");
    prm.declare_entry(
        "Enabled", "true", Bool(), "Bell-Dembo binding and unbinding of the ACPs during the run.");
    BellDemboParameters::declare_parameters(prm, false);
    prm.leave_subsection();

    prm.enter_subsection("Relaxation");
    prm.declare_entry("Steps",
                      "4000",
                      Integer(0),
                      "[steps] Relaxation before the first frequency (the ACP bonds built longer "
                      "than their rest length shrink to it meanwhile).");
    prm.declare_entry("Torsions after relaxation",
                      "true",
                      Bool(),
                      "The paper's assembly order: the cross-links form and relax first, the "
                      "ACP-filament torsions (dihedral constraints) are added after the "
                      "relaxation at the relaxed twist. false: at generation, at the as-built "
                      "twist.");
    prm.declare_entry("Rest length shrink rate",
                      "1e-4",
                      Double(0.0),
                      "[length/step] How fast as-built ACP rest lengths approach the ACP rest "
                      "length.");
    prm.leave_subsection();

    prm.enter_subsection("Rheology");
    prm.declare_entry("Frequencies",
                      "0.5, 0.7071, 1, 1.414, 2, 2.828, 4, 5.657, 8",
                      dealii::Patterns::Anything(),
                      "[1/time] Comma-separated shear frequencies f_s (at least 8 spanning the "
                      "crossover for a spectrum).");
    prm.declare_entry(
        "Strain amplitude", "0.02", Double(0.0), "[-] gamma0 of gamma(t) = gamma0 sin(2 pi f t).");
    prm.declare_entry("Cycles", "10", Integer(1), "[-] Strain cycles per frequency.");
    prm.declare_entry(
        "Discarded cycles", "2", Integer(0), "[-] Start-up cycles left out of the stress fit.");
    prm.declare_entry(
        "Samples per cycle", "500", Integer(8), "[-] Stress samples per strain cycle.");
    prm.declare_entry("Ramp cycles",
                      "1",
                      Integer(0),
                      "[-] The strain amplitude rises over this many cycles at the start (within "
                      "the discarded cycles) and falls over as many extra cycles at the end, so "
                      "that the sliding image never jumps to its full velocity.");
    prm.declare_entry("Immobilized fraction",
                      "0.05",
                      Double(0.0, 0.5),
                      "[-] Particles in this bottom fraction of the height are held fixed "
                      "(paper: 5 %). With plates: the bottom plate is this fraction of the "
                      "height, the top plate as much at the top.");
    prm.declare_entry("Driving",
                      "lees-edwards",
                      Selection("lees-edwards|plates"),
                      "lees-edwards: the Lees-Edwards boundary of the periodic box shears the "
                      "sample, the immobilized bottom slab and its sliding image act as the "
                      "plates, stress from the virial. plates: after the relaxation the sample "
                      "is cut into a slab (box open in y, the bonds across the y boundary "
                      "removed), its bottom fraction a fixed rigid plate, its top fraction a "
                      "rigid plate moved along x by H gamma(t) (H: distance of the plates' mean "
                      "heights); stress = -(x-force on the top plate) / (L_x L_z).");
    prm.leave_subsection();

    Engine::Parameters::declare_parameters(prm);
    prm.enter_subsection("Integrator");
    prm.set("Time step", "5e-4");
    prm.leave_subsection();
    PairDpd::Parameters::declare_parameters(prm);
    // Table 2: actin and ACP particles among themselves 100/65/0.25; the fluid sample's own pair.
    prm.enter_subsection("Pair DPD");
    prm.set("Interactions",
            "actin-actin: 100/65/0.25; actin-acp: 100/65/0.25; acp-acp: 100/65/0.25; "
            "fluid-fluid: 25/4.5/1; fluid-actin: none; fluid-acp: none");
    prm.leave_subsection();
  }

  void
  CytoskeletonRheology::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Sample");
    fluid           = prm.get("Material") == "fluid";
    bead_density    = prm.get_double("Bead density");
    fluid_density   = prm.get_double("Fluid density");
    fluid_box       = prm.get_double("Fluid box");
    max_bond_length = prm.get_double("Max bond length");
    prm.leave_subsection();
    prm.enter_subsection("Network");
    network.parse_parameters(prm);
    diffusive = prm.get("Polymerization") == "diffusive";
    prm.leave_subsection();
    prm.enter_subsection("Diffusive polymerization");
    polymerization.parse_parameters(prm);
    prm.leave_subsection();
    network.bind_at_generation = !diffusive;
    prm.enter_subsection("Kinetics");
    kinetics = prm.get_bool("Enabled");
    binding.parse_parameters(prm);
    prm.leave_subsection();
    prm.enter_subsection("Relaxation");
    relaxation_steps = prm.get_integer("Steps");
    shrink_per_step  = prm.get_double("Rest length shrink rate");
    torsions_after   = prm.get_bool("Torsions after relaxation");
    prm.leave_subsection();
    prm.enter_subsection("Rheology");
    try
      {
        frequencies = parse_list(prm.get("Frequencies"));
      }
    catch (const std::exception &)
      {
        throw InputError("Rheology/Frequencies: expected comma-separated numbers, got '" +
                         prm.get("Frequencies") + "'");
      }
    if (frequencies.empty())
      throw InputError("Rheology/Frequencies: at least one frequency is needed");
    for (const double f : frequencies)
      if (!(f > 0))
        throw InputError("Rheology/Frequencies: frequencies must be positive");
    protocol.strain_amplitude  = prm.get_double("Strain amplitude");
    protocol.cycles            = prm.get_integer("Cycles");
    protocol.discard_cycles    = prm.get_integer("Discarded cycles");
    protocol.samples_per_cycle = prm.get_integer("Samples per cycle");
    protocol.ramp_cycles       = prm.get_integer("Ramp cycles");
    immobilized                = prm.get_double("Immobilized fraction");
    plates                     = prm.get("Driving") == "plates";
    prm.leave_subsection();
    if (plates && !(immobilized > 0))
      throw InputError("Rheology/Immobilized fraction: the plates need a positive fraction");
    if (protocol.ramp_cycles > protocol.discard_cycles)
      throw InputError("Rheology/Ramp cycles: must not exceed Rheology/Discarded cycles (" +
                       std::to_string(protocol.discard_cycles) + ")");
    if (protocol.discard_cycles >= protocol.cycles)
      throw InputError("Rheology/Discarded cycles: must be fewer than Rheology/Cycles (" +
                       std::to_string(protocol.cycles) + ")");
    engine.parse_parameters(prm);
    pair.parse_parameters(prm);
    units.parse_parameters(prm);
    binding.kBT          = pair.kBT;
    binding.rest_length  = network.acp_rest_length;
    binding.ligand_angle = network.acp_angle;
    {
      SpeciesTable s;
      s.add("actin", 1.0);
      s.add("acp", 1.0);
      s.add("fluid", 1.0);
      const PairDpd check(pair, s);
      if (!fluid && check.coefficients(0, 1).rc < binding.d_on)
        throw InputError("Kinetics/Binding distance: d_on exceeds the actin-acp cutoff of "
                         "Pair DPD/Interactions, binding candidates would be missed");
      if (!fluid && diffusive && check.coefficients(0, 1).rc < polymerization.d_on)
        throw InputError("Diffusive polymerization/Binding distance: d_on = " +
                         format_double(polymerization.d_on) + " exceeds the actin-acp cutoff " +
                         format_double(check.coefficients(0, 1).rc) +
                         " of Pair DPD/Interactions, binding candidates would be missed");
    }
    const double side = fluid ? fluid_box : std::cbrt(network.n_beads / bead_density);
    if (side < 3.0)
      throw InputError(std::string(fluid ? "Sample/Fluid box" : "Network/Actin number") +
                       ": the box side " + std::to_string(side) + " is below 3 cutoffs");
  }

  std::uint64_t
  CytoskeletonRheology::run_polymerization(RunContext         &context,
                                           Engine             &eng,
                                           const Network      &net,
                                           const BondHarmonic &acp_bonds,
                                           LangevinThermostat *thermostat) const
  {
    const ParticleSystem &system = eng.system();
    context.progress.begin_phase("polymerization", polymerization.max_steps);
    const auto start = std::chrono::steady_clock::now();
    const auto phase = diffusive_polymerization(
        eng, net, acp_bonds, polymerization, thermostat, [&](std::uint64_t s) {
          context.progress.update(s, system.time);
        });
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    context.progress.end_phase();

    CsvTable csv = context.results.open_csv("polymerization.csv",
                                            {"step",
                                             "time",
                                             "crosslinks",
                                             "dangling_acps",
                                             "free_acps",
                                             "largest_cluster_fraction",
                                             "crosslinks_per_filament",
                                             "temperature"});
    for (const auto &q : phase.history)
      csv.add_row({static_cast<double>(q.step),
                   q.time,
                   static_cast<double>(q.connectivity.n_crosslinks),
                   static_cast<double>(q.connectivity.n_dangling),
                   static_cast<double>(q.connectivity.n_free_acps),
                   q.connectivity.largest_cluster_fraction,
                   q.connectivity.crosslinks_per_filament,
                   q.temperature});
    csv.close();

    auto &r = context.results;
    r.set_result("polymerization_steps", static_cast<double>(phase.steps));
    r.set_result("polymerization_seconds", seconds);
    r.set_result("polymerization_end", to_string(phase.end));
    r.set_result("polymerization_criterion", phase.criterion);
    r.set_result("polymerization_target_reached",
                 phase.end == PolymerizationEnd::target ? 1.0 : 0.0);
    r.set_result("polymerization_dangling_acps", static_cast<double>(phase.final.n_dangling));
    r.set_result("polymerization_free_acps", static_cast<double>(phase.final.n_free_acps));
    r.set_result("polymerization_temperature", phase.history.back().temperature);
    report_network(context, phase.final, "network after the diffusive polymerization: ");
    context.results.add_headline("polymerization: " + std::to_string(phase.steps) + " steps (" +
                                 format_double(seconds) + " s), ended by " + phase.criterion);
    return phase.steps;
  }

  void
  CytoskeletonRheology::run(RunContext &context)
  {
    SpeciesTable species;
    species.add("actin", 1.0);
    species.add("acp", 1.0);
    species.add("fluid", 1.0);
    ParticleSystem system(species);
    const double   L = fluid ? fluid_box : std::cbrt(network.n_beads / bead_density);
    const Box      box({{L, L, L}}, {{true, true, true}});

    std::optional<Network> net;
    NetworkTerms           terms;
    BondHarmonic          *acp_bonds = nullptr;
    DihedralTorsion       *torsion   = nullptr;
    BellDemboKinetics     *hook      = nullptr;
    if (fluid)
      fill_block(system,
                 2,
                 Eigen::Vector3d::Zero(),
                 Eigen::Vector3d(L, L, L),
                 fluid_density,
                 pair.noise_kBT(),
                 engine.seed);
    else
      {
        net   = generate_network(system, 0, 1, network, NetworkDomain::box({{L, L, L}}));
        terms = make_network_terms(*net, network, max_bond_length);
        if (torsions_after)
          terms.torsion->remove_dihedrals_if([](std::size_t) { return true; });
        // With the diffusive polymerization the network is cross-linked by the phase below and
        // reported after it.
        if (!diffusive)
          report_network(context, connectivity(*net, net->acp_bonds), "network: ");
      }

    Engine eng(system, box, engine);
    eng.set_timer(&context.timer);
    eng.set_failure_state_path(context.results.directory() / "last_good_state.h5");
    eng.add_force_term(std::make_unique<PairDpd>(pair, system.species_table()));
    // The diffusive polymerization's implicit solvent on beads and ACPs (friction 0 outside the
    // phase: the term then does nothing).
    LangevinThermostat *thermostat = nullptr;
    if (!fluid && diffusive)
      {
        auto t = std::make_unique<LangevinThermostat>(
            std::vector<bool>{true, true, false},
            LangevinThermostat::Parameters{0.0, pair.noise_kBT()});
        thermostat = t.get();
        eng.add_force_term(std::move(t));
      }
    if (!fluid)
      {
        acp_bonds             = terms.acp_bonds.get();
        AngleHarmonic *angles = terms.acp_angles.get();
        torsion               = terms.torsion.get();
        eng.add_force_term(std::move(terms.filament_bonds));
        eng.add_force_term(std::move(terms.filament_angles));
        eng.add_force_term(std::move(terms.acp_bonds));
        eng.add_force_term(std::move(terms.acp_angles));
        eng.add_force_term(std::move(terms.torsion));
        // The diffusive polymerization binds by the same hook at its accelerated on-rate (with
        // the kinetics disabled, the hook's rates are zeroed after the phase).
        if (kinetics || diffusive)
          {
            auto h = std::make_unique<BellDemboKinetics>("acp kinetics",
                                                         diffusive ? polymerization.binding(binding)
                                                                   : binding,
                                                         net->acps,
                                                         net->beads,
                                                         net->map,
                                                         *acp_bonds,
                                                         angles,
                                                         torsions_after ? nullptr : torsion);
            hook   = h.get();
            eng.add_plugin(std::move(h));
          }
      }
    context.results.set_particle_count(system.size());
    unsigned long long total_steps = 0;
    try
      {
        eng.setup();
        std::uint64_t phase_bound = 0, phase_unbound = 0;
        if (hook && diffusive) // a fluid sample has no network to polymerize
          {
            total_steps += run_polymerization(context, eng, *net, *acp_bonds, thermostat);
            phase_bound   = hook->counters().bound_total;
            phase_unbound = hook->counters().unbound_total;
            context.results.set_result("polymerization_binding_events",
                                       static_cast<double>(phase_bound));
            context.results.set_result("polymerization_unbinding_events",
                                       static_cast<double>(phase_unbound));
            // From here on the model's kinetics (or none).
            BellDemboParameters after = binding;
            if (!kinetics)
              after.k0_on = after.k0_off = 0; // p = 1 - exp(0) = 0: no event
            hook->set_parameters(after);
          }
        const EnginePlugin *shrink = nullptr;
        if (acp_bonds)
          shrink = eng.attach(std::make_unique<RestLengthShrink>(
              *acp_bonds, network.acp_rest_length, shrink_per_step, system.step));
        // The relaxation and the oscillations are the run's phases (run_checkpoint.h); the
        // diffusive polymerization before them is not one: a resumed run repeats it.
        if (context.checkpoint)
          context.checkpoint->set_engine(eng);
        run_phase(context.checkpoint,
                  "relaxation",
                  relaxation_steps,
                  [&](auto done, auto steps, const auto &hook) {
                    context.progress.begin_phase("relaxation", steps);
                    unsigned long long taken  = done;
                    const auto         result = eng.run(steps - done, [&](Engine &e) {
                      context.progress.update(++taken, e.system().time);
                      hook(taken);
                    });
                    context.progress.end_phase();
                    return result;
                  });
        if (shrink)
          eng.remove_plugin(shrink);
        total_steps += relaxation_steps;
        if (acp_bonds)
          {
            std::vector<std::array<std::uint32_t, 2>> bonds;
            for (std::size_t b = 0; b < acp_bonds->bonds().size(); ++b)
              bonds.push_back(acp_bonds->bonds().ids(b));
            if (torsions_after)
              {
                // Cross-links first, then the dihedral constraints (paper's order), at the
                // relaxed twist; from here on the kinetics add one for every new cross-link.
                const std::size_t added =
                    hook ? hook->attach_torsion(system, eng.box(), system.time, *torsion)
                         : add_crosslink_torsions(
                               system, eng.box(), system.time, *net, bonds, *torsion);
                context.results.set_result("torsions_added_after_relaxation",
                                           static_cast<double>(added));
              }
            const Connectivity c = connectivity(*net, bonds);
            context.results.set_result("relaxed_crosslinks", static_cast<double>(c.n_crosslinks));
            context.results.set_result("relaxed_largest_cluster_fraction",
                                       c.largest_cluster_fraction);
          }
        rheology::ShearPlates shear_plates;
        if (plates)
          {
            // A fluid streams through a plate of its own frozen particles: confining walls.
            shear_plates =
                rheology::make_shear_plates(eng, immobilized, fluid ? fluid_wall_force : 0.0);
            protocol.plates = &shear_plates;
            auto &r         = context.results;
            r.set_result("immobilized_particles",
                         static_cast<double>(shear_plates.bottom_ids.size()));
            r.set_result("top_plate_particles", static_cast<double>(shear_plates.top_ids.size()));
            set_sim_result(r, units, "plate_gap", shear_plates.gap, "um");
            r.set_result("cut_bonds", static_cast<double>(shear_plates.cut_bonds));
            r.set_result("cut_angles", static_cast<double>(shear_plates.cut_angles));
            r.set_result("cut_dihedrals", static_cast<double>(shear_plates.cut_dihedrals));
            r.set_result("cut_tuples_with_free_members",
                         static_cast<double>(shear_plates.cut_with_free_members));
            std::ostringstream line;
            line << "plates: " << shear_plates.bottom_ids.size() << " + "
                 << shear_plates.top_ids.size() << " particles, gap H = " << shear_plates.gap
                 << "; cut across y: " << shear_plates.cut_bonds << " bonds, "
                 << shear_plates.cut_angles << " angles, " << shear_plates.cut_dihedrals
                 << " dihedrals (" << shear_plates.cut_with_free_members
                 << " with a member between the plates)";
            context.results.add_headline(line.str());
          }
        else
          {
            const auto fixed        = rheology::immobilize_bottom(system, immobilized, L);
            protocol.profile_origin = fixed.empty() ? 0.5 * L : 0.0;
            context.results.set_result("immobilized_particles", static_cast<double>(fixed.size()));
          }

        CsvTable stress_csv = context.results.open_csv(
            "stress.csv", {"frequency", "time", "strain", "stress", "stress_fit"});
        CsvTable                               moduli_csv = context.results.open_csv("moduli.csv",
                                                       {"frequency",
                                                                                      "frequency_Hz",
                                                                                      "G_storage",
                                                                                      "G_loss",
                                                                                      "G_storage_stderr",
                                                                                      "G_loss_stderr",
                                                                                      "G_magnitude",
                                                                                      "phase",
                                                                                      "G_storage_Pa",
                                                                                      "G_loss_Pa",
                                                                                      "temperature",
                                                                                      "acp_bonds"});
        std::vector<rheology::FrequencyResult> results;
        for (const double f : frequencies)
          {
            context.progress.begin_phase("f = " + format_double(f), 0);
            auto r = rheology::run_frequency(
                eng,
                f,
                protocol,
                [&](unsigned long long s, unsigned long long) {
                  context.progress.update(s, system.time);
                },
                context.checkpoint);
            context.progress.end_phase();
            total_steps += r.steps;
            const auto &m = r.modulus;
            for (std::size_t k = 0; k < r.time.size(); ++k)
              stress_csv.add_row(
                  {f,
                   r.time[k],
                   r.strain[k],
                   r.stress[k],
                   r.fit.amplitude * std::sin(2 * M_PI * f * r.time[k] + r.fit.phase) +
                       r.fit.offset + r.fit.drift * r.time[k]});
            moduli_csv.add_row({f,
                                units.frequency_Hz(f),
                                m.storage,
                                m.loss,
                                m.storage_stderr,
                                m.loss_stderr,
                                m.magnitude,
                                m.phase,
                                units.pressure_Pa(m.storage),
                                units.pressure_Pa(m.loss),
                                r.temperature,
                                acp_bonds ? static_cast<double>(acp_bonds->bonds().size()) : 0.0});
            results.push_back(std::move(r));
          }
        stress_csv.close();
        moduli_csv.close();
        protocol.plates = nullptr;

        const auto spectrum = rheology::analyse_spectrum(results);
        // No crossover in the scanned band: -1 in both units.
        if (std::isnan(spectrum.crossover_frequency))
          {
            context.results.set_result("crossover_frequency_sim", -1.0);
            context.results.set_result("crossover_frequency_Hz", -1.0);
          }
        else
          set_sim_result(
              context.results, units, "crossover_frequency", spectrum.crossover_frequency, "Hz");
        context.results.set_result("power_law_exponent_high_freq",
                                   spectrum.high_frequency_exponent);
        set_sim_result(
            context.results, units, "G_storage_low_freq", spectrum.storage_low_frequency, "Pa");
        set_sim_result(
            context.results, units, "G_loss_low_freq", spectrum.loss_low_frequency, "Pa");
        if (hook && kinetics)
          {
            // Events after the assembly (the diffusive phase's own are polymerization_*).
            context.results.set_result(
                "binding_events", static_cast<double>(hook->counters().bound_total - phase_bound));
            context.results.set_result(
                "unbinding_events",
                static_cast<double>(hook->counters().unbound_total - phase_unbound));
          }
        std::ostringstream line;
        if (std::isnan(spectrum.crossover_frequency))
          line << "no crossover G'' = G' between " << frequencies.front() << " and "
               << frequencies.back();
        else
          line << "crossover at f = " << spectrum.crossover_frequency << " ("
               << units.frequency_Hz(spectrum.crossover_frequency) << " Hz)";
        line << "; |G*| ~ f^" << spectrum.high_frequency_exponent
             << " at the highest f; G'(f_min) = " << spectrum.storage_low_frequency << " ("
             << units.pressure_Pa(spectrum.storage_low_frequency)
             << " Pa), G''(f_min) = " << spectrum.loss_low_frequency;
        context.results.add_headline(line.str());
      }
    catch (const InstabilityError &e)
      {
        throw RunFailure(e.what());
      }
    context.results.set_steps(total_steps);
    draw_plots(std::filesystem::path(CELLMECH_SOURCE_DIR) /
                   "cases/cytoskeleton_rheology/plot_cytoskeleton_rheology.py",
               context.results.directory(),
               context.quiet);
  }

  CELLMECH_REGISTER_EXPERIMENT(CytoskeletonRheology,
                               "cytoskeleton_rheology",
                               "Oscillatory bulk shear of the cross-linked filament network (or a "
                               "DPD fluid): G', G'' against frequency, crossover, power law.")
} // namespace cellmech
