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

#include "particles/core/particle_system.h"
#include "particles/cytoskeleton/angle_harmonic.h"
#include "particles/cytoskeleton/bell_dembo_kinetics.h"
#include "particles/cytoskeleton/bond_harmonic.h"
#include "particles/cytoskeleton/dihedral_torsion.h"

#include <Eigen/Core>

#include <array>
#include <memory>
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

  /// Kinetics parameters of the filament-membrane links: the ACP model with the cell's switch
  /// strength (Table 1: sigma = 1e-4), one bead per membrane particle.
  BellDemboParameters
  membrane_link_parameters();
} // namespace cellmech::particles::cytoskeleton
