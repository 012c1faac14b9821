#pragma once
// The diffusive polymerization assembly shared by the polymerization tests and the seed-ensemble
// bench: filaments and free ACPs in a small periodic box at Table 1's bead density and ACP/bead
// ratio, Table 2 DPD pairs, a Langevin thermostat and the Bell-Dembo kinetics.

#include "particles/cytoskeleton/network_generator.h"
#include "particles/engine.h"
#include "particles/forces/langevin_thermostat.h"
#include "particles/forces/pair_dpd.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

namespace cellmech::particles::testing
{
  using cytoskeleton::AngleHarmonic;
  using cytoskeleton::BellDemboKinetics;
  using cytoskeleton::BellDemboParameters;
  using cytoskeleton::BondHarmonic;
  using cytoskeleton::Network;
  using cytoskeleton::NetworkDomain;
  using cytoskeleton::NetworkParameters;
  using cytoskeleton::no_particle;
  using cytoskeleton::PolymerizationParameters;

  /// Table 1's bead density (2698 beads in the cell of radius 8).
  constexpr double table1_bead_density = 1.2578;

  /// The side of a periodic cube holding `n_beads` at Table 1's density, rounded to a multiple of
  /// 2^-32. The rounding is why this exists: GCC folds std::cbrt of a constant correctly rounded,
  /// glibc's cbrt at run time may be one ulp off, and these tests compare runs bit for bit, so an
  /// Assembly must get the same box whether or not the compiler saw `n_beads` as a constant.
  inline double
  box_side(unsigned int n_beads)
  {
    return std::ldexp(std::round(std::ldexp(std::cbrt(n_beads / table1_bead_density), 32)), -32);
  }

  struct Assembly
  {
    ParticleSystem           system;
    NetworkParameters        network;
    PolymerizationParameters phase;
    Network                  net;
    std::unique_ptr<Engine>  engine;
    BondHarmonic            *acp_bonds  = nullptr;
    AngleHarmonic           *acp_angles = nullptr;
    LangevinThermostat      *thermostat = nullptr;
    BellDemboKinetics       *kinetics   = nullptr;

    static SpeciesTable
    species()
    {
      SpeciesTable s;
      s.add("actin", 1.0);
      s.add("acp", 1.0);
      return s;
    } /// `n_beads` beads and n_beads x 1000/2698 ACPs (Table 1's ratio), all ACPs free;
    /// `one_link_per_pair`: the phase's assembly rule.
    Assembly(unsigned int  n_beads,
             std::uint32_t network_seed,
             std::uint32_t engine_seed,
             bool          one_link_per_pair = false)
        : system(species())
    {
      phase.one_crosslink_per_filament_pair = one_link_per_pair;
      network.n_beads                       = n_beads;
      network.n_acps             = static_cast<unsigned int>(std::lround(n_beads * 1000.0 / 2698));
      network.seed               = network_seed;
      network.bind_at_generation = false;
      const double L             = box_side(n_beads);
      net        = generate_network(system, 0, 1, network, NetworkDomain::box({{L, L, L}}));
      auto terms = make_network_terms(net, network, 1.0);
      acp_bonds  = terms.acp_bonds.get();
      acp_angles = terms.acp_angles.get();
      Engine::Parameters ep;
      ep.time_step = 5e-4;
      ep.seed      = engine_seed;
      engine       = std::make_unique<Engine>(system, Box({{L, L, L}}, {{true, true, true}}), ep);
      // Table 2: 100/65/0.25 among actin and ACP particles.
      engine->add_force_term(std::make_unique<PairDpd>(
          1.0, 2, std::vector<DpdCoefficients>(4, DpdCoefficients{100.0, 65.0, 0.25})));
      auto t     = std::make_unique<LangevinThermostat>(std::vector<bool>{true, true},
                                                    LangevinThermostat::Parameters{0.0, 1.0});
      thermostat = t.get();
      engine->add_force_term(std::move(t));
      engine->add_force_term(std::move(terms.filament_bonds));
      engine->add_force_term(std::move(terms.filament_angles));
      engine->add_force_term(std::move(terms.acp_bonds));
      engine->add_force_term(std::move(terms.acp_angles));
      BellDemboParameters model; // Table 1 kinetics; the phase accelerates the on-rate
      model.rest_length  = network.acp_rest_length;
      model.ligand_angle = network.acp_angle;
      auto hook          = std::make_unique<BellDemboKinetics>("acp kinetics",
                                                      phase.binding(model),
                                                      net.acps,
                                                      net.beads,
                                                      net.map,
                                                      *acp_bonds,
                                                      acp_angles,
                                                      nullptr);
      kinetics           = hook.get();
      engine->add_plugin(std::move(hook));
      engine->setup();
    }

    /// Capacity rules on the bond list now: an ACP holds at most two beads, on different
    /// filaments; a bead at most one ACP; two ACP-bending angles per bond on an inner bead, one
    /// on an end bead. Returns false (and records the failure) if one is broken.
    bool
    rules_hold() const
    {
      // By id (vectors, not maps: this runs after every step of a phase).
      const std::size_t          n = net.map.filament_of.size();
      std::vector<std::uint32_t> first(n, no_particle), held(n, 0), holders(n, 0);
      std::size_t                expected_angles = 0;
      bool                       ok              = true;
      const auto                &topology        = acp_bonds->bonds();
      for (std::size_t b = 0; b < topology.size(); ++b)
        {
          const auto [acp, bead] = topology.ids(b);
          if (++held[acp] > 2)
            ADD_FAILURE() << "ACP " << acp << " holds " << held[acp] << " beads", ok = false;
          if (++holders[bead] > 1)
            ADD_FAILURE() << "bead " << bead << " holds " << holders[bead] << " ACPs", ok = false;
          if (first[acp] == no_particle)
            first[acp] = bead;
          else if (net.map.filament_of[first[acp]] == net.map.filament_of[bead])
            ADD_FAILURE() << "ACP " << acp << " links filament " << net.map.filament_of[bead]
                          << " to itself",
                ok = false;
          expected_angles +=
              (net.map.previous[bead] != no_particle) + (net.map.next[bead] != no_particle);
        }
      if (acp_angles->angles().size() != expected_angles)
        ADD_FAILURE() << acp_angles->angles().size() << " ACP angles, expected " << expected_angles,
            ok = false;
      return ok;
    }

    /// No two ACPs cross-link the same two filaments.
    bool
    one_link_per_filament_pair() const
    {
      std::vector<std::uint32_t> first(net.map.filament_of.size(), no_particle);
      std::vector<std::uint64_t> pairs;
      const auto                &topology = acp_bonds->bonds();
      for (std::size_t b = 0; b < topology.size(); ++b)
        {
          const auto [acp, bead] = topology.ids(b);
          if (first[acp] == no_particle)
            first[acp] = bead;
          else
            {
              const std::uint64_t f1 = net.map.filament_of[first[acp]],
                                  f2 = net.map.filament_of[bead];
              pairs.push_back(std::min(f1, f2) << 32 | std::max(f1, f2));
            }
        }
      std::sort(pairs.begin(), pairs.end());
      const auto twice = std::adjacent_find(pairs.begin(), pairs.end());
      if (twice != pairs.end())
        {
          ADD_FAILURE() << "filaments " << (*twice >> 32) << " and " << (*twice & 0xffffffffu)
                        << " linked twice";
          return false;
        }
      return true;
    }
  };

  /// The growth protocols of the two growth tests (test_polymerization.cc) and of the seed ensemble
  /// their thresholds come from (bench_polymerization_ensemble.cc): the phase ends at the target
  /// cluster fraction or at the step limit, never at a plateau.
  inline void
  growth_protocol(PolymerizationParameters &phase, double target, std::uint64_t max_steps)
  {
    phase.target_fraction = target;
    phase.max_steps       = max_steps;
    phase.check_interval  = 500;
    phase.plateau_checks  = 0;
  }

  inline void
  small_box_growth_protocol(PolymerizationParameters &phase)
  {
    growth_protocol(phase, 0.35, 80000);
  }

  /// With the one-cross-link-per-filament-pair rule (Assembly's `one_link_per_pair`).
  inline void
  one_link_growth_protocol(PolymerizationParameters &phase)
  {
    growth_protocol(phase, 0.9, 100000);
  }

  /// What a run of each protocol is held to, from the seed ensemble of
  /// bench_polymerization_ensemble (engine seeds 11-26, network seed 3; identical on every SIMD
  /// target and thread count):
  ///  - small box: 57.2 +- 17.4 cross-links when the phase ended (min 25, max 88), the target
  ///    cluster fraction reached in 16 of 16 runs; held to 10 cross-links (mean - 3 sd is 5).
  ///  - one link per filament pair: largest cluster 0.895 +- 0.109 (min 0.527, max 0.987; 12 of
  ///    16 reached 0.9), 62.4 +- 7.9 cross-links (min 50). The cluster fraction has a long lower
  ///    tail (a network that stays in two large clusters until the step limit, as seed 11 does),
  ///    so it is held below the ensemble's minimum, to 0.45: twelve times the largest filament
  ///    alone (11 / 300 = 0.037), which only cross-linking reaches; the cross-links to their
  ///    mean - 3 sd, 38.
  constexpr unsigned int min_small_box_crosslinks = 10;
  constexpr double       min_one_link_cluster     = 0.45;
  constexpr unsigned int min_one_link_crosslinks  = 38;

  struct Threads
  {
    int before = omp_get_max_threads();
    explicit Threads(int n)
    {
      omp_set_num_threads(n);
    }
    ~Threads()
    {
      omp_set_num_threads(before);
    }
  };
} // namespace cellmech::particles::testing
