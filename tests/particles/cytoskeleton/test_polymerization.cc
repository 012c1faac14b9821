// The diffusive polymerization phase (network_generator.h, diffusive_polymerization): filaments
// and free ACPs in a small periodic box at Table 1's bead density and ACP/bead ratio, Table 2 DPD
// pairs, the Bell-Dembo kinetics at an accelerated on-rate. The cross-link count grows, the
// largest cluster reaches a stated fraction, the capacity rules hold at every step, and the phase
// is thread-count independent and restart-exact.

#include "polymerization_fixture.h"

#include "../fluid_fixture.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>

using namespace cellmech::particles;
using namespace cellmech::particles::cytoskeleton;
using cellmech::particles::testing::Assembly;
using cellmech::particles::testing::box_side;
using cellmech::particles::testing::by_id;
using cellmech::particles::testing::min_one_link_cluster;
using cellmech::particles::testing::min_one_link_crosslinks;
using cellmech::particles::testing::min_small_box_crosslinks;
using cellmech::particles::testing::one_link_growth_protocol;
using cellmech::particles::testing::small_box_growth_protocol;
using cellmech::particles::testing::table1_bead_density;
using cellmech::particles::testing::Threads;


TEST(DiffusivePolymerization, SmallBoxCrossLinksGrowAndPercolate)
{
  Threads  one(1);
  Assembly a(300, 3, 11); // box side 6.2, 110 ACPs, all free
  ASSERT_EQ(connectivity(a.net, a.acp_bonds->bonds().all_ids()).n_crosslinks, 0u);
  ASSERT_EQ(a.acp_bonds->bonds().size(), 0u);
  small_box_growth_protocol(a.phase);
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
  // Thresholds from a seed ensemble, not from this trajectory (polymerization_fixture.h): at
  // least 10 cross-links, and a largest cluster of at least the target unless the step limit
  // ended the phase.
  EXPECT_GE(r.final.n_crosslinks, min_small_box_crosslinks);
  if (r.end == PolymerizationEnd::target)
    EXPECT_GE(r.final.largest_cluster_fraction, a.phase.target_fraction);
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
  one_link_growth_protocol(a.phase);
  bool       rules_ok = true;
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
  // Thresholds from a seed ensemble, not from this trajectory (polymerization_fixture.h).
  EXPECT_GE(r.final.largest_cluster_fraction, min_one_link_cluster) << r.criterion;
  EXPECT_GE(r.final.n_crosslinks, min_one_link_crosslinks);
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
  const double  L      = box_side(p.n_beads);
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
