// The diffusive polymerization phase (network_generator.h, diffusive_polymerization): filaments
// and free ACPs in a small periodic box at Table 1's bead density and ACP/bead ratio, Table 2 DPD
// pairs, the Bell-Dembo kinetics at an accelerated on-rate. The cross-link count grows, the
// largest cluster reaches a stated fraction, the capacity rules hold at every step, and the phase
// is thread-count independent and restart-exact.

#include "../fluid_fixture.h"

#include "particles/cytoskeleton/network_generator.h"
#include "particles/engine.h"
#include "particles/forces/langevin_thermostat.h"
#include "particles/forces/pair_dpd.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>

using namespace cellmech::particles;
using namespace cellmech::particles::cytoskeleton;
using cellmech::particles::testing::by_id;

namespace
{
  /// Table 1's bead density (2698 beads in the cell of radius 8).
  constexpr double table1_bead_density = 1.2578;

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
      const double L             = std::cbrt(n_beads / table1_bead_density);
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
      engine->add_step_hook(std::move(hook));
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
} // namespace

TEST(DiffusivePolymerization, SmallBoxCrossLinksGrowAndPercolate)
{
  Threads  one(1);
  Assembly a(300, 3, 11); // box side 6.2, 110 ACPs, all free
  ASSERT_EQ(connectivity(a.net, a.acp_bonds->bonds().all_ids()).n_crosslinks, 0u);
  ASSERT_EQ(a.acp_bonds->bonds().size(), 0u);
  a.phase.target_fraction   = 0.35;
  a.phase.max_steps         = 80000;
  a.phase.check_interval    = 500;
  a.phase.plateau_checks    = 0; // the target or the step limit
  std::size_t steps_checked = 0;
  bool        rules_ok      = true;
  const auto  start         = std::chrono::steady_clock::now();
  const auto  r =
      diffusive_polymerization(*a.engine, a.net, *a.acp_bonds, a.phase, a.thermostat, [&](auto) {
        if (rules_ok)
          rules_ok = a.rules_hold();
        ++steps_checked;
      });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE(rules_ok);
  std::size_t largest_drop = 0, previous = 0;
  for (const auto &q : r.history)
    {
      std::cout << "step " << q.step << ": " << q.connectivity.n_crosslinks << " cross-links, "
                << q.connectivity.n_dangling << " dangling, " << q.connectivity.n_free_acps
                << " free, largest cluster " << q.connectivity.largest_cluster_fraction << ", T "
                << q.temperature << "\n";
      if (q.connectivity.n_crosslinks < previous)
        largest_drop = std::max(largest_drop, previous - q.connectivity.n_crosslinks);
      previous = q.connectivity.n_crosslinks;
    }
  const auto &c = a.kinetics->counters();
  std::cout << r.steps << " steps (" << seconds << " s, " << steps_checked
            << " steps checked), ended by " << to_string(r.end) << ": " << r.criterion << "; "
            << c.bound_total << " bindings, " << c.unbound_total << " unbindings; "
            << r.final.crosslinks_per_filament << " cross-links per filament\n";
  EXPECT_EQ(steps_checked, r.steps);
  // Thresholds from the seed ensemble below (engine seeds 11-26, network seed 3; the trajectory
  // is the same on every SIMD target and thread count, so this seed's outcome is too): the target
  // 0.35 was reached in 15 of 16 runs (the 16th ran into the 80000-step limit), with 58.4 +- 16.3
  // cross-links (min 30, max 90) when the phase ended. A run is held to the ensemble's mean minus
  // three standard deviations, not to one trajectory's figure: at least 10 cross-links, and a
  // largest cluster of at least the target unless the step limit ended the phase. The largest
  // filament alone is 11 / 300 = 0.037 of the beads.
  EXPECT_GE(r.final.n_crosslinks, 10u);
  if (r.end == PolymerizationEnd::target)
    EXPECT_GE(r.final.largest_cluster_fraction, 0.35);
  else
    EXPECT_EQ(r.steps, a.phase.max_steps) << r.criterion;
  EXPECT_GT(r.final.n_crosslinks, r.history.front().connectivity.n_crosslinks);
  // Monotonic up to unbinding: Table 1's k_off = 26e-4 per time unit breaks a stretched bond with
  // probability 1.3e-6 per step, so a drop of more than one cross-link between two checks would
  // be a fault, not the kinetics.
  EXPECT_LE(largest_drop, 1u);
}

TEST(DiffusivePolymerization, OneCrossLinkPerFilamentPairJoinsTheNetwork)
{
  Threads  one(1);
  Assembly a(300, 3, 11, true);
  a.phase.target_fraction = 0.9;
  a.phase.max_steps       = 100000;
  a.phase.check_interval  = 500;
  a.phase.plateau_checks  = 0;
  bool       rules_ok     = true;
  const auto r =
      diffusive_polymerization(*a.engine, a.net, *a.acp_bonds, a.phase, a.thermostat, [&](auto) {
        if (rules_ok)
          rules_ok = a.rules_hold() && a.one_link_per_filament_pair();
      });
  EXPECT_TRUE(rules_ok);
  for (const auto &q : r.history)
    std::cout << "step " << q.step << ": " << q.connectivity.n_crosslinks << " cross-links, "
              << q.connectivity.n_dangling << " dangling, largest cluster "
              << q.connectivity.largest_cluster_fraction << "\n";
  std::cout << r.steps << " steps, ended by " << to_string(r.end) << ": " << r.criterion << "; "
            << r.final.crosslinks_per_filament << " cross-links per filament\n";
  // Seed ensemble (engine seeds 11-26): the largest cluster when the phase ended (target 0.9 or
  // the 100000-step limit) was 0.925 +- 0.033 (min 0.873; 14 of 16 reached 0.9). Held to the mean
  // minus three standard deviations.
  EXPECT_GE(r.final.largest_cluster_fraction, 0.82) << r.criterion;
  EXPECT_GT(r.final.n_crosslinks, 0u);
}

TEST(DiffusivePolymerization, ThreadCountIndependentAndRestartExact)
{
  // With the one-link-per-pair rule on, so that its bookkeeping in the hook is covered too (the
  // kinetics without it: test_cytoskeleton_kinetics).
  namespace fs          = std::filesystem;
  const std::uint64_t n = 6000, half = n / 2;
  auto                configure = [&](Assembly &a) {
    a.phase.target_fraction = 2.0; // never: the step limit ends both halves
    a.phase.plateau_checks  = 0;
    a.phase.check_interval  = 1000;
  };
  std::optional<Assembly> one;
  {
    Threads t(1);
    one.emplace(300, 3, 11, true);
    configure(*one);
    one->phase.max_steps = n;
    const auto r         = diffusive_polymerization(
        *one->engine, one->net, *one->acp_bonds, one->phase, one->thermostat);
    EXPECT_EQ(r.end, PolymerizationEnd::step_limit);
    EXPECT_NE(r.criterion.find("NOT reached"), std::string::npos) << r.criterion;
  }
  const fs::path checkpoint = fs::temp_directory_path() / "cellmech_polymerization_restart.h5";
  std::optional<Assembly> two;
  {
    Threads t(2);
    two.emplace(300, 3, 11, true);
    configure(*two);
    two->phase.max_steps = half;
    diffusive_polymerization(*two->engine, two->net, *two->acp_bonds, two->phase, two->thermostat);
    two->engine->write_checkpoint(checkpoint);
    two->phase.max_steps = n;
    diffusive_polymerization(
        *two->engine, two->net, *two->acp_bonds, two->phase, two->thermostat, {}, half);
  }
  EXPECT_GT(one->kinetics->counters().bound_total, 20u) << "too few events to test anything";
  EXPECT_GT(connectivity(one->net, one->acp_bonds->bonds().all_ids()).n_crosslinks, 0u);
  EXPECT_EQ(one->kinetics->counters().bound_total, two->kinetics->counters().bound_total);
  EXPECT_EQ(one->kinetics->counters().unbound_total, two->kinetics->counters().unbound_total);
  EXPECT_TRUE(one->acp_bonds->bonds().all_ids() == two->acp_bonds->bonds().all_ids());
  EXPECT_TRUE(one->acp_angles->angles().all_ids() == two->acp_angles->angles().all_ids());
  EXPECT_TRUE(by_id(one->system, one->system.x) == by_id(two->system, two->system.x));
  EXPECT_TRUE(by_id(one->system, one->system.vx) == by_id(two->system, two->system.vx));

  Threads  t(2);
  Assembly restarted(300, 3, 11, true);
  configure(restarted);
  restarted.engine->read_checkpoint(checkpoint);
  restarted.phase.max_steps = n;
  const auto r              = diffusive_polymerization(*restarted.engine,
                                          restarted.net,
                                          *restarted.acp_bonds,
                                          restarted.phase,
                                          restarted.thermostat,
                                          {},
                                          half);
  EXPECT_EQ(r.steps, n);
  EXPECT_EQ(r.history.front().step, half);
  EXPECT_EQ(restarted.kinetics->counters().bound_total, two->kinetics->counters().bound_total);
  EXPECT_TRUE(restarted.acp_bonds->bonds().all_ids() == two->acp_bonds->bonds().all_ids());
  EXPECT_TRUE(restarted.acp_angles->angles().all_ids() == two->acp_angles->angles().all_ids());
  EXPECT_TRUE(by_id(restarted.system, restarted.system.x) == by_id(two->system, two->system.x));
  EXPECT_TRUE(by_id(restarted.system, restarted.system.vx) == by_id(two->system, two->system.vx));
  fs::remove(checkpoint);
}

TEST(DiffusivePolymerization, GeneratorWithoutStaticBindingLeavesEveryAcpFree)
{
  Assembly           a(300, 3, 11);
  const Connectivity c = connectivity(a.net, a.net.acp_bonds);
  EXPECT_EQ(a.net.acps.size(), 111u);
  EXPECT_EQ(c.n_free_acps, a.net.acps.size());
  EXPECT_EQ(c.n_crosslinks + c.n_dangling, 0u);
  EXPECT_TRUE(a.net.torsions.empty());
  EXPECT_TRUE(a.net.acp_bond_rest.empty());
  // The filaments are those of the static generator with the same seed.
  ParticleSystem    s(Assembly::species());
  NetworkParameters p  = a.network;
  p.bind_at_generation = true;
  const double  L      = std::cbrt(p.n_beads / table1_bead_density);
  const Network st     = generate_network(s, 0, 1, p, NetworkDomain::box({{L, L, L}}));
  EXPECT_EQ(st.filaments, a.net.filaments);
  for (std::size_t b = 0; b < st.beads.size(); ++b)
    EXPECT_EQ(s.x[s.index(st.beads[b])], a.system.x[a.system.index(a.net.beads[b])]);

  // The phase's kinetics: the model's with the accelerated on-rate and the phase's d_on; the
  // capacity rules cannot change mid-run.
  BellDemboParameters model;
  const auto          b = a.phase.binding(model);
  EXPECT_EQ(b.k0_on, a.phase.k0_on);
  EXPECT_EQ(b.d_on, a.phase.d_on);
  EXPECT_EQ(b.k0_off, model.k0_off);
  BellDemboParameters wrong = b;
  wrong.ligand_capacity     = 3;
  EXPECT_THROW(a.kinetics->set_parameters(wrong), std::invalid_argument);
  EXPECT_NO_THROW(a.kinetics->set_parameters(model));
  EXPECT_EQ(a.kinetics->parameters().k0_on, model.k0_on);
}

namespace
{
  struct EnsembleStatistic
  {
    double mean = 0, sd = 0, min = 0, max = 0;
  };

  EnsembleStatistic
  statistic(const std::vector<double> &v)
  {
    EnsembleStatistic s;
    s.min = *std::min_element(v.begin(), v.end());
    s.max = *std::max_element(v.begin(), v.end());
    for (const double x : v)
      s.mean += x / static_cast<double>(v.size());
    for (const double x : v)
      s.sd += (x - s.mean) * (x - s.mean) / static_cast<double>(v.size() - 1);
    s.sd = std::sqrt(s.sd);
    return s;
  }
} // namespace

// The seed ensemble behind the thresholds of the two growth tests above: the same protocols over
// engine seeds 11 ... 11 + N - 1 (N = CELLMECH_ENSEMBLE_SIZE, default 16). Not run by `make test`
// (about 10 s a seed); run it with
//   build/tests/particles/cytoskeleton/test_cytoskeleton_polymerization
//     --gtest_also_run_disabled_tests --gtest_filter='*SeedEnsemble*'
TEST(DiffusivePolymerization, DISABLED_SeedEnsembleOfTheGrowthTests)
{
  Threads             one(1);
  const char         *size_text = std::getenv("CELLMECH_ENSEMBLE_SIZE");
  const int           size      = size_text ? std::atoi(size_text) : 16;
  std::vector<double> small_links, small_cluster, small_steps, small_reached, one_cluster,
      one_reached, one_links;
  for (int k = 0; k < size; ++k)
    {
      const auto seed = static_cast<std::uint32_t>(11 + k);
      {
        Assembly a(300, 3, seed);
        a.phase.target_fraction = 0.35;
        a.phase.max_steps       = 80000;
        a.phase.check_interval  = 500;
        a.phase.plateau_checks  = 0;
        const auto r =
            diffusive_polymerization(*a.engine, a.net, *a.acp_bonds, a.phase, a.thermostat);
        small_links.push_back(static_cast<double>(r.final.n_crosslinks));
        small_cluster.push_back(r.final.largest_cluster_fraction);
        small_steps.push_back(static_cast<double>(r.steps));
        small_reached.push_back(r.end == PolymerizationEnd::target ? 1 : 0);
      }
      {
        Assembly a(300, 3, seed, true);
        a.phase.target_fraction = 0.9;
        a.phase.max_steps       = 100000;
        a.phase.check_interval  = 500;
        a.phase.plateau_checks  = 0;
        const auto r =
            diffusive_polymerization(*a.engine, a.net, *a.acp_bonds, a.phase, a.thermostat);
        one_cluster.push_back(r.final.largest_cluster_fraction);
        one_links.push_back(static_cast<double>(r.final.n_crosslinks));
        one_reached.push_back(r.end == PolymerizationEnd::target ? 1 : 0);
      }
      std::cout << "seed " << seed << ": small box " << small_links.back()
                << " cross-links, largest cluster " << small_cluster.back() << " at step "
                << small_steps.back() << (small_reached.back() ? " (target)" : " (limit)")
                << "; one link per pair: largest cluster " << one_cluster.back() << ", "
                << one_links.back() << " cross-links"
                << (one_reached.back() ? " (target)" : " (limit)") << std::endl;
    }
  auto print = [](const char *what, const std::vector<double> &v) {
    const auto s = statistic(v);
    std::cout << what << ": mean " << s.mean << ", sd " << s.sd << ", min " << s.min << ", max "
              << s.max << "\n";
  };
  print("small box: cross-links at the end", small_links);
  print("small box: largest cluster at the end", small_cluster);
  print("small box: steps", small_steps);
  print("small box: target reached", small_reached);
  print("one link per pair: largest cluster", one_cluster);
  print("one link per pair: cross-links", one_links);
  print("one link per pair: target reached", one_reached);
}
