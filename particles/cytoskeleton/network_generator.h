#pragma once
// The cross-linked filament network (paper section 2.1.3 and its assembly order): straight,
// non-intersecting filaments of N_af in [3, 11] beads at spacing 0.25 (so L_f in [0.5, 2.5]),
// N_a beads in total, inside a sphere (the cell) or a periodic box (bulk rheology); then a
// polymerization phase in which ACPs bind pairs of beads on different filaments until the ACPs or
// the reachable bead pairs run out; then the ACP-filament torsions (dihedral constraints) of every
// cross-link. Seeded and reproducible: the same parameters give the same network, bit for bit.
//
// The polymerization is the binding kinetics taken to the limit k_on dt -> infinity on a static
// filament arrangement (every reachable free pair binds, closest pairs first) rather than a
// simulated diffusion: at Table 1's k^0 = 26e-4 per time unit the diffusive version would take
// ~1e6 steps. The kinetics of the run then take over (BellDemboKinetics).
//
// The alternative, diffusive_polymerization() below: the network generated with every ACP free,
// then simulated binding at an accelerated on-rate while the ACPs and filaments diffuse in a
// Langevin implicit solvent (measurements and why the rheology case keeps the static one by
// default: docs/cytoskeleton.md, "Diffusive polymerization").

#include "particles/core/particle_system.h"
#include "particles/cytoskeleton/angle_harmonic.h"
#include "particles/cytoskeleton/bell_dembo_kinetics.h"
#include "particles/cytoskeleton/bond_harmonic.h"
#include "particles/cytoskeleton/dihedral_torsion.h"
#include "particles/engine.h"
#include "particles/forces/langevin_thermostat.h"

#include <Eigen/Core>

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::particles::cytoskeleton
{
  struct NetworkParameters
  {
    unsigned int  n_beads         = 2698; ///< N_a
    unsigned int  n_acps          = 1000; ///< N_A
    unsigned int  min_beads       = 3;    ///< N_af range
    unsigned int  max_beads       = 11;
    double        bead_spacing    = 0.25; ///< [length] rest length of filament bonds
    double        min_separation  = 0.25; ///< [length] closest approach of two filaments
    double        crosslink_reach = 1.2;  ///< [length] longest bead-bead gap one ACP bridges
    double        acp_rest_length = 0.2;  ///< [length]
    double        acp_angle       = 1.5707963267948966; ///< [rad] filament-bead-ACP rest angle
    unsigned int  max_attempts    = 2000000; ///< filament placements tried before giving up
    std::uint32_t seed            = 1;
    /// true: the static polymerization at generation (closest pairs within the reach take an
    /// ACP); false: every ACP starts free at a random point, for diffusive_polymerization().
    /// Not a declared parameter of this struct (the rheology case declares
    /// Network/Polymerization).
    bool bind_at_generation = true;

    // Table 1 force constants (paper convention U = k x^2, no 1/2).
    double k_filament = 8e4, k_bend = 350, k_acp = 8e3, k_acp_bend = 550, k_torsion = 470;

    /// In the current subsection.
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// Where the network lives: a sphere (open boundaries) or a fully periodic box at the origin.
  struct NetworkDomain
  {
    bool                  periodic = false;
    Eigen::Vector3d       center   = Eigen::Vector3d::Zero();
    double                radius   = 8.0;
    std::array<double, 3> lengths  = {{1, 1, 1}};

    static NetworkDomain
    sphere(const Eigen::Vector3d &center, double radius);
    static NetworkDomain
    box(const std::array<double, 3> &lengths);
  };

  /// A generated network: particle ids and its bonded topology (the terms are filled from it).
  struct Network
  {
    std::vector<std::vector<std::uint32_t>>   filaments; ///< bead ids along each filament
    std::vector<std::uint32_t>                beads, acps;
    FilamentMap                               map;
    std::vector<std::array<std::uint32_t, 2>> acp_bonds; ///< (ACP, bead)
    /// Rest length each ACP bond starts with: the ACP rest length, or its length as built where
    /// the ACP bridges a wider gap (the relaxation shrinks it).
    std::vector<double>                       acp_bond_rest;
    std::vector<std::array<std::uint32_t, 4>> torsions; ///< (n1, b1, b2, n2)
    std::vector<double>                       torsion_rest;
  };

  struct Connectivity
  {
    std::size_t n_filaments = 0, n_crosslinks = 0, n_dangling = 0, n_free_acps = 0;
    std::size_t largest_cluster_filaments = 0, largest_cluster_beads = 0;
    double      largest_cluster_fraction = 0; ///< beads in the largest connected cluster / N_a
    double      crosslinks_per_filament  = 0; ///< cross-linking ACPs touching a filament, mean
  };

  /// Place the network into `system` (new particles of species `actin` and `acp`, at rest).
  /// Throws std::runtime_error if the filaments do not fit (too dense for min_separation).
  Network
  generate_network(ParticleSystem          &system,
                   SpeciesIndex             actin,
                   SpeciesIndex             acp,
                   const NetworkParameters &parameters,
                   const NetworkDomain     &domain);

  /// Connectivity from the ACP bonds (a cross-link joins the filaments of its two beads).
  Connectivity
  connectivity(const Network &network, const std::vector<std::array<std::uint32_t, 2>> &acp_bonds);

  /// The five bonded terms of a network, filled from its topology (ACP bonds at their as-built
  /// rest lengths, see Network::acp_bond_rest).
  struct NetworkTerms
  {
    std::unique_ptr<BondHarmonic>    filament_bonds, acp_bonds;
    std::unique_ptr<AngleHarmonic>   filament_angles, acp_angles;
    std::unique_ptr<DihedralTorsion> torsion;
  };
  NetworkTerms
  make_network_terms(const Network           &network,
                     const NetworkParameters &parameters,
                     double                   max_bond_length);

  /// Dihedral constraints of every cross-link in `acp_bonds` (an ACP holding two beads) at the
  /// present geometry of `system` (phi0 = the dihedral now), added to `term`: the paper's order
  /// when the network was generated with `Network` torsions left out (the case adds them after
  /// the relaxation). Returns the number added.
  std::size_t
  add_crosslink_torsions(const ParticleSystem                            &system,
                         const Box                                       &box,
                         double                                           time,
                         const Network                                   &network,
                         const std::vector<std::array<std::uint32_t, 2>> &acp_bonds,
                         DihedralTorsion                                 &term);

  /// Whole-cell assembly: the network inside the sphere (center, radius) of the cell, kept
  /// `margin` inside the membrane.
  Network
  assemble_in_cell(ParticleSystem          &system,
                   SpeciesIndex             actin,
                   SpeciesIndex             acp,
                   const NetworkParameters &parameters,
                   const Eigen::Vector3d   &center,
                   double                   radius,
                   double                   margin = 0.5);

  /// Initial filament-membrane links: each membrane particle (ids as given, positions read from
  /// `system`) is linked to its nearest free bead closer than `reach`; a bead takes at most one
  /// membrane link. Returns (membrane id, bead id) pairs in the order of `membrane_ids`.
  std::vector<std::array<std::uint32_t, 2>>
  link_to_membrane(const ParticleSystem             &system,
                   const Network                    &network,
                   const std::vector<std::uint32_t> &membrane_ids,
                   double                            reach);

  /// The diffusive polymerization phase (the paper's assembly order, simulated): the network is
  /// generated with every ACP free (NetworkParameters::bind_at_generation = false), the DPD
  /// dynamics and the Bell-Dembo kinetics run with an accelerated on-rate, the ACPs diffuse, bind
  /// one bead, then a second bead on another filament (capacity rules of the kinetics), and the
  /// ACP bonds pull the filaments together. The phase ends when the largest cluster reaches a
  /// target fraction of the beads, when the cross-link count plateaus, or at a step limit.
  struct PolymerizationParameters
  {
    /// [1/time] k0_on during the phase. ACCELERATED: Table 1's k0 = 26e-4 would need ~1e6 steps
    /// (docs/cytoskeleton.md); the phase only assembles the network, the run after it uses the
    /// model's rate.
    double k0_on = 100;
    double d_on  = 0.25; ///< [length] binding distance during the phase
    /// [mass/time] Langevin friction (implicit solvent) on every bead and ACP during the phase:
    /// the DPD pair thermostat alone acts only inside Table 2's 0.25 cutoff and leaves a network
    /// generated at rest cold (ACP kinetic temperature ~0.05 after 20000 steps measured), so
    /// nothing would diffuse. Switched off (0) when the phase ends.
    double friction = 1.0;
    /// BellDemboParameters::one_crosslink_per_filament_pair during the phase.
    bool          one_crosslink_per_filament_pair = false;
    std::uint64_t max_steps                       = 300000; ///< [steps] step limit
    double        target_fraction = 0.9;  ///< [-] largest cluster fraction that ends the phase
    unsigned int  check_interval  = 1000; ///< [steps] connectivity is measured this often
    /// [checks] The cross-link count has plateaued when it grew by at most plateau_growth x
    /// (the count now) over the last plateau_checks checks (0: no plateau criterion).
    unsigned int plateau_checks = 20;
    double       plateau_growth = 0.01; ///< [-]

    /// In the current subsection (ASPECT style).
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);

    /// The kinetics of the phase: `model` (unbinding, switch strengths, capacities) with the
    /// phase's on-rate and binding distance.
    BellDemboParameters
    binding(const BellDemboParameters &model) const;
  };

  struct PolymerizationSample
  {
    std::uint64_t step = 0; ///< steps since the phase began
    double        time = 0;
    Connectivity  connectivity;
    double        temperature = 0; ///< kinetic temperature sum m v^2 / (3 N kB) of all particles
  };

  enum class PolymerizationEnd
  {
    target,     ///< the largest cluster fraction reached the target
    plateau,    ///< the cross-link count plateaued below the target
    step_limit, ///< neither within max_steps: the target was not reached
  };

  /// "target", "plateau", "step limit".
  std::string
  to_string(PolymerizationEnd end);

  struct PolymerizationResult
  {
    std::vector<PolymerizationSample> history; ///< step 0, every check_interval, the last step
    std::uint64_t                     steps = 0;
    PolymerizationEnd                 end   = PolymerizationEnd::step_limit;
    Connectivity                      final;
    /// What ended the phase, in words with the figures of the criterion.
    std::string criterion;
  };

  /// Run the phase on a set-up engine whose step hooks include a BellDemboKinetics on `acp_bonds`
  /// with the phase's parameters (PolymerizationParameters::binding): steps until one of the
  /// end criteria holds. `thermostat` (a term of the engine acting on beads and ACPs; required
  /// when parameters.friction > 0) runs at the phase's friction and is set to 0 at the end.
  /// `progress(step)` is called after every step (may be empty). The draws are the kinetics'
  /// counter-based ones, so the phase is thread-count independent, and a phase continued from a
  /// checkpoint of the engine continues the identical trajectory
  /// (`first_step`: the steps of this phase already run before the checkpoint).
  PolymerizationResult
  diffusive_polymerization(Engine                                        &engine,
                           const Network                                 &network,
                           const BondHarmonic                            &acp_bonds,
                           const PolymerizationParameters                &parameters,
                           LangevinThermostat                            *thermostat,
                           const std::function<void(std::uint64_t step)> &progress   = {},
                           std::uint64_t                                  first_step = 0);

  /// Kinetics parameters of the filament-membrane links: the ACP model with the cell's switch
  /// strength (Table 1: sigma = 1e-4), one bead per membrane particle.
  BellDemboParameters
  membrane_link_parameters();
} // namespace cellmech::particles::cytoskeleton
