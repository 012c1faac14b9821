// Bell-Dembo kinetics: the stationary bound fraction and the mean bound lifetime of fixed pairs
// against the two-state Markov chain the hook implements (and its continuum limit k_on/(k_on +
// k_off), 1/k_off), capacity rules over a dynamic run, thread-count independence and restart.

#include "../fluid_fixture.h"

#include "particles/cytoskeleton/bell_dembo_kinetics.h"
#include "particles/engine.h"
#include "particles/forces/pair_dpd.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>

using namespace cellmech::particles;
using namespace cellmech::particles::cytoskeleton;
using cellmech::particles::testing::by_id;

namespace
{
  SpeciesTable
  species()
  {
    SpeciesTable s;
    s.add("actin", 1.0);
    s.add("acp", 1.0);
    return s;
  }

  /// Lists ACP-actin pairs within `rc` and exerts no force: the kinetics read candidates from the
  /// neighbour list, and the fixed pairs must not move.
  class ListOnly : public ForceTerm
  {
  public:
    explicit ListOnly(double cutoff)
        : rc(cutoff)
    {
    }
    std::string
    name() const override
    {
      return "list only";
    }
    void
    request_cutoffs(PairCutoffTable &table) const override
    {
      table.set(0, 1, rc);
    }
    void
    compute(const ForceContext &, ForceBuffer &) override
    {
    }

  private:
    double rc;
  };

  double
  mean(const std::vector<double> &v)
  {
    double m = 0;
    for (const double x : v)
      m += x;
    return m / static_cast<double>(v.size());
  }

  double
  standard_error(const std::vector<double> &v)
  {
    const double m  = mean(v);
    double       s2 = 0;
    for (const double x : v)
      s2 += (x - m) * (x - m);
    return std::sqrt(s2 / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
  }
} // namespace

/// One thread for the long statistical runs: the systems are small, and on a loaded machine
/// OpenMP's spinning barriers cost more than the work (the result is thread-count independent, see
/// ThreadCountIndependentAndRestartExact).
struct SingleThread
{
  int before = omp_get_max_threads();
  SingleThread()
  {
    omp_set_num_threads(1);
  }
  ~SingleThread()
  {
    omp_set_num_threads(before);
  }
};

TEST(BellDembo, FixedPairBoundFractionAndLifetime)
{
  SingleThread one_thread;
  // n_pairs ACP-bead pairs at fixed separation l, 1.5 apart from each other; no forces act
  // (a term that only lists the pairs, zero-stiffness bonds), so the separations stay exactly l.
  const int                  per_side = 7, n_pairs = per_side * per_side * per_side;
  const double               spacing = 1.5, l = 0.25, dt = 0.01;
  ParticleSystem             s(species());
  std::vector<std::uint32_t> acps, beads;
  for (int i = 0; i < per_side; ++i)
    for (int j = 0; j < per_side; ++j)
      for (int k = 0; k < per_side; ++k)
        {
          const double x = spacing * (i + 0.3), y = spacing * (j + 0.3), z = spacing * (k + 0.3);
          beads.push_back(s.add_particle(0, x, y, z));
          acps.push_back(s.add_particle(1, x + l, y, z));
        }
  FilamentMap filaments;
  filaments.resize(s.size());
  for (std::size_t b = 0; b < beads.size(); ++b)
    filaments.filament_of[beads[b]] = static_cast<std::uint32_t>(b);

  BellDemboParameters p;
  p.k0_on           = 1.0;
  p.k0_off          = 1.5;
  p.sigma_on        = 4.0;
  p.sigma_off       = 4.0;
  p.l0              = 0.2;
  p.d_on            = 0.3; // l < d_on: binding possible
  p.d_off           = 0.2; // l > d_off: unbinding possible
  const double k_on = p.binding_rate(l), k_off = p.unbinding_rate(l);
  const double p_on = 1 - std::exp(-k_on * dt), p_off = 1 - std::exp(-k_off * dt);

  Engine::Parameters ep;
  ep.time_step   = dt;
  ep.seed        = 2024;
  const double L = spacing * per_side;
  Engine       engine(s, Box({{L, L, L}}, {{true, true, true}}), ep);
  engine.add_force_term(std::make_unique<ListOnly>(0.5));
  auto  bonds_owner = std::make_unique<BondHarmonic>("acp bonds", 0.0);
  auto &bonds       = *bonds_owner;
  engine.add_force_term(std::move(bonds_owner));
  engine.add_plugin(
      std::make_unique<BellDemboKinetics>("acp kinetics", p, acps, beads, filaments, bonds));
  engine.setup();
  const auto x0 = by_id(s, s.x);

  const int                 n_steps = 40000, burn_in = 1000;
  std::vector<double>       bound_steps(n_pairs, 0.0), lifetimes;
  std::vector<std::int64_t> bound_since(s.size(), -1);
  std::vector<char>         bound(s.size(), 0);
  for (int step = 1; step <= n_steps; ++step)
    {
      engine.step();
      std::fill(bound.begin(), bound.end(), 0);
      for (std::size_t b = 0; b < bonds.bonds().size(); ++b)
        bound[bonds.bonds().ids(b)[0]] = 1;
      for (int q = 0; q < n_pairs; ++q)
        {
          const auto a = acps[q];
          if (bound[a] && bound_since[a] < 0)
            bound_since[a] = step;
          else if (!bound[a] && bound_since[a] >= 0)
            {
              if (bound_since[a] > burn_in)
                lifetimes.push_back((step - bound_since[a]) * dt);
              bound_since[a] = -1;
            }
          if (step > burn_in && bound[a])
            bound_steps[q] += 1;
        }
    }
  EXPECT_TRUE(by_id(s, s.x) == x0) << "the pairs moved";
  for (auto &b : bound_steps)
    b /= (n_steps - burn_in);
  const double f = mean(bound_steps), f_err = standard_error(bound_steps);
  const double f_chain = p_on / (p_on + p_off), f_cont = k_on / (k_on + k_off);
  const double tau = mean(lifetimes), tau_err = standard_error(lifetimes);
  const double tau_chain = dt / p_off, tau_cont = 1 / k_off;
  std::cout << "bound fraction " << f << " +- " << f_err << " (chain " << f_chain
            << ", k_on/(k_on+k_off) " << f_cont << ")\n"
            << "mean lifetime " << tau << " +- " << tau_err << " from " << lifetimes.size()
            << " bonds (chain dt/p_off " << tau_chain << ", 1/k_off " << tau_cont << ")\n";
  // 4 standard errors of the measured means; the chain's own discretisation offsets from the
  // continuum values are O(k dt) and stated in the output.
  EXPECT_NEAR(f, f_chain, 4 * f_err);
  EXPECT_NEAR(tau, tau_chain, 4 * tau_err);
  EXPECT_NEAR(f, f_cont, 4 * f_err + std::abs(f_chain - f_cont));
  EXPECT_NEAR(tau, tau_cont, 4 * tau_err + std::abs(tau_chain - tau_cont));
}

namespace
{
  /// A dynamic soup of three-bead filaments and ACPs in a DPD box, with fast kinetics.
  struct Soup
  {
    ParticleSystem          system{species()};
    std::unique_ptr<Engine> engine;
    BondHarmonic           *acp_bonds  = nullptr;
    AngleHarmonic          *acp_angles = nullptr;
    DihedralTorsion        *torsion    = nullptr;
    BellDemboKinetics      *kinetics   = nullptr;
    FilamentMap             filaments;

    /// With `field`, the ACP bonds and angles (none at the start) are weighted by it.
    explicit Soup(std::uint32_t seed = 5, const WeightField &field = {})
    {
      const double                           L = 5;
      std::mt19937                           rng(17);
      std::uniform_real_distribution<double> u(0, L), dir(-1, 1);
      std::vector<std::uint32_t>             acps, beads;
      auto      filament_bonds  = std::make_unique<BondHarmonic>("filament bonds", 200.0, 2.0);
      auto      filament_angles = std::make_unique<AngleHarmonic>("filament angles", 20.0);
      const int n_filaments = 80, n_acps = 120;
      filaments.resize(3 * n_filaments + n_acps);
      for (int f = 0; f < n_filaments; ++f)
        {
          Eigen::Vector3d x0(u(rng), u(rng), u(rng)), e(dir(rng), dir(rng), dir(rng));
          e.normalize();
          std::uint32_t ids[3];
          for (int k = 0; k < 3; ++k)
            {
              Eigen::Vector3d x = x0 + 0.3 * k * e;
              for (int d = 0; d < 3; ++d)
                x[d] -= L * std::floor(x[d] / L);
              ids[k] = system.add_particle(0, x[0], x[1], x[2]);
              beads.push_back(ids[k]);
              filaments.filament_of[ids[k]] = static_cast<std::uint32_t>(f);
            }
          for (int k = 0; k < 2; ++k)
            {
              filament_bonds->add_bond(ids[k], ids[k + 1], 0.3);
              filaments.next[ids[k]]         = ids[k + 1];
              filaments.previous[ids[k + 1]] = ids[k];
            }
          filament_angles->add_angle(ids[0], ids[1], ids[2], M_PI);
        }
      for (int a = 0; a < n_acps; ++a)
        acps.push_back(system.add_particle(1, u(rng), u(rng), u(rng)));
      fill_velocities(seed);

      Engine::Parameters ep;
      ep.time_step = 0.005;
      ep.seed      = seed;
      engine       = std::make_unique<Engine>(system, Box({{L, L, L}}, {{true, true, true}}), ep);
      engine->add_force_term(std::make_unique<PairDpd>(
          1.0, 2, std::vector<DpdCoefficients>(4, DpdCoefficients{25.0, 4.5, 1.0})));
      engine->add_force_term(std::move(filament_bonds));
      engine->add_force_term(std::move(filament_angles));
      auto b    = std::make_unique<BondHarmonic>("acp bonds", 50.0, 2.0);
      auto a    = std::make_unique<AngleHarmonic>("acp angles", 5.0);
      auto t    = std::make_unique<DihedralTorsion>("acp torsion", 5.0);
      acp_bonds = b.get(), acp_angles = a.get(), torsion = t.get();
      engine->add_force_term(std::move(b));
      engine->add_force_term(std::move(a));
      engine->add_force_term(std::move(t));
      BellDemboParameters p;
      p.k0_on       = 20.0;
      p.k0_off      = 0.5;
      p.d_on        = 0.5;
      p.d_off       = 0.3;
      p.l0          = 0.3;
      p.rest_length = 0.3;
      auto hook     = std::make_unique<BellDemboKinetics>(
          "acp kinetics", p, acps, beads, filaments, *acp_bonds, acp_angles, torsion);
      kinetics = hook.get();
      engine->add_plugin(std::move(hook));
      if (field)
        {
          acp_bonds->set_weight_field(field, system, engine->box());
          acp_angles->set_weight_field(field, system, engine->box());
        }
      engine->setup();
    }

    void
    fill_velocities(std::uint32_t seed)
    {
      std::mt19937                     rng(seed);
      std::normal_distribution<double> g(0, 1);
      for (std::size_t i = 0; i < system.size(); ++i)
        system.vx[i] = g(rng), system.vy[i] = g(rng), system.vz[i] = g(rng);
    }

    /// Capacity and bookkeeping rules; returns the number of cross-linking ACPs.
    std::size_t
    check_rules() const
    {
      std::map<std::uint32_t, std::vector<std::uint32_t>> held;
      std::map<std::uint32_t, int>                        holders;
      for (const auto &ids : acp_bonds->bonds().all_ids())
        {
          held[ids[0]].push_back(ids[1]);
          ++holders[ids[1]];
        }
      std::size_t crosslinks = 0, expected_angles = 0;
      for (const auto &[acp, beads] : held)
        {
          EXPECT_LE(beads.size(), 2u) << "ACP " << acp << " holds " << beads.size() << " beads";
          if (beads.size() == 2)
            {
              ++crosslinks;
              EXPECT_NE(filaments.filament_of[beads[0]], filaments.filament_of[beads[1]]);
            }
          for (const auto b : beads)
            expected_angles +=
                (filaments.previous[b] != no_particle) + (filaments.next[b] != no_particle);
        }
      for (const auto &[bead, n] : holders)
        EXPECT_LE(n, 1) << "bead " << bead << " holds " << n << " ACPs";
      EXPECT_EQ(acp_angles->angles().size(), expected_angles);
      EXPECT_EQ(torsion->dihedrals().size(), crosslinks);
      return crosslinks;
    }
  };
} // namespace

TEST(BellDembo, CapacityRulesHoldOverARun)
{
  SingleThread one_thread;
  Soup         soup;
  std::size_t  max_crosslinks = 0, checked = 0;
  for (int step = 0; step < 1500; ++step)
    {
      soup.engine->step();
      if (::testing::Test::HasFailure())
        break;
      max_crosslinks = std::max(max_crosslinks, soup.check_rules());
      ++checked;
    }
  const auto &c = soup.kinetics->counters();
  std::cout << checked << " steps checked: " << c.bound_total << " bindings, " << c.unbound_total
            << " unbindings, up to " << max_crosslinks << " cross-links, "
            << soup.acp_bonds->bonds().size() << " ACP bonds at the end\n";
  EXPECT_GT(c.unbound_total, 50u);
  EXPECT_GT(max_crosslinks, 5u);
}

TEST(BellDembo, ThreadCountIndependentAndRestartExact)
{
  namespace fs             = std::filesystem;
  const int threads_before = omp_get_max_threads();
  omp_set_num_threads(1);
  Soup one;
  for (int step = 0; step < 600; ++step)
    one.engine->step();
  omp_set_num_threads(std::max(2, threads_before));
  Soup two;
  for (int step = 0; step < 300; ++step)
    two.engine->step();
  const fs::path checkpoint = fs::temp_directory_path() / "cellmech_bell_dembo_restart.h5";
  two.engine->write_checkpoint(checkpoint);
  for (int step = 0; step < 300; ++step)
    two.engine->step();
  EXPECT_GT(one.kinetics->counters().unbound_total, 10u);
  EXPECT_EQ(one.kinetics->counters().bound_total, two.kinetics->counters().bound_total);
  EXPECT_EQ(one.kinetics->counters().unbound_total, two.kinetics->counters().unbound_total);
  EXPECT_TRUE(one.acp_bonds->bonds().all_ids() == two.acp_bonds->bonds().all_ids());
  EXPECT_TRUE(one.torsion->dihedrals().all_ids() == two.torsion->dihedrals().all_ids());
  EXPECT_TRUE(by_id(one.system, one.system.x) == by_id(two.system, two.system.x));

  Soup restarted;
  restarted.engine->read_checkpoint(checkpoint);
  for (int step = 0; step < 300; ++step)
    restarted.engine->step();
  EXPECT_EQ(restarted.kinetics->counters().bound_total, two.kinetics->counters().bound_total);
  EXPECT_TRUE(restarted.acp_bonds->bonds().all_ids() == two.acp_bonds->bonds().all_ids());
  EXPECT_TRUE(restarted.acp_angles->angles().all_ids() == two.acp_angles->angles().all_ids());
  EXPECT_TRUE(restarted.torsion->dihedrals().all_ids() == two.torsion->dihedrals().all_ids());
  EXPECT_TRUE(by_id(restarted.system, restarted.system.x) == by_id(two.system, two.system.x));
  EXPECT_TRUE(by_id(restarted.system, restarted.system.vx) == by_id(two.system, two.system.vx));
  fs::remove(checkpoint);
  omp_set_num_threads(threads_before);
}

TEST(BellDembo, BondsMadeByTheKineticsAreWeighedAtTheirMidpointAndRestartExact)
{
  // A weight field over the box: each ACP bond the kinetics make takes the field's value at its
  // midpoint at the step it is made; its angles are weighed at the next force computation. The
  // weights follow unbinding, and a restart (the field set first, as a coupled run does) continues
  // bit for bit.
  SingleThread one_thread;
  namespace fs            = std::filesystem;
  const WeightField field = [](const Eigen::Vector3d &x) {
    return std::clamp(0.2 + 0.6 * x[0] / 5, 0.0, 1.0);
  };
  Soup                                           soup(5, field);
  std::map<std::array<std::uint32_t, 2>, double> seen;
  std::size_t                                    new_bonds = 0;
  for (int step = 0; step < 300; ++step)
    {
      soup.engine->step();
      const auto &bonds = soup.acp_bonds->bonds();
      ASSERT_EQ(soup.acp_bonds->weights().size(), bonds.size());
      std::map<std::array<std::uint32_t, 2>, double> now;
      for (std::size_t b = 0; b < bonds.size(); ++b)
        {
          const auto   ids = bonds.ids(b);
          const double w   = soup.acp_bonds->weights()[b];
          now[ids]         = w;
          const auto old   = seen.find(ids);
          if (old != seen.end())
            {
              EXPECT_EQ(w, old->second) << "a bond's weight changed";
              continue;
            }
          ++new_bonds;
          const std::array<std::uint32_t, 2> idx = {
              {soup.system.index(ids[0]), soup.system.index(ids[1])}};
          const Eigen::Vector3d mid =
              tuple_centre(soup.system, soup.engine->box(), idx, all_members<2>());
          EXPECT_NEAR(w, field(mid), 1e-12);
        }
      seen = now;
    }
  EXPECT_GT(new_bonds, 20u);
  EXPECT_GT(soup.kinetics->counters().unbound_total, 5u);
  // Angles made at the last step wait (NaN) for the next force computation.
  std::size_t weighed_angles = 0;
  for (const double w : soup.acp_angles->weights())
    if (!std::isnan(w))
      {
        EXPECT_TRUE(w >= 0 && w <= 1) << w;
        ++weighed_angles;
      }
  EXPECT_GT(weighed_angles, 0u);

  const fs::path checkpoint = fs::temp_directory_path() / "cellmech_bell_dembo_weighted.h5";
  soup.engine->write_checkpoint(checkpoint);
  for (int step = 0; step < 100; ++step)
    soup.engine->step();
  Soup restarted(5, field);
  restarted.engine->read_checkpoint(checkpoint);
  fs::remove(checkpoint);
  for (int step = 0; step < 100; ++step)
    restarted.engine->step();
  EXPECT_TRUE(restarted.acp_bonds->weights() == soup.acp_bonds->weights());
  EXPECT_TRUE(restarted.acp_angles->weights() == soup.acp_angles->weights());
  EXPECT_TRUE(by_id(restarted.system, restarted.system.x) == by_id(soup.system, soup.system.x));
}

TEST(BellDembo, ABondTermHoldingOtherParticlesIsRefusedAtSetUp)
{
  // The kinetics counts the occupancy of its ligands and receptors from its bond term: a bond
  // there between particles it does not know (another term's bonds, handed over by mistake) is an
  // error at setup, not a write beyond its tables.
  SingleThread   one_thread;
  ParticleSystem s(species());
  const auto     bead  = s.add_particle(0, 1.0, 1.0, 1.0);
  const auto     acp   = s.add_particle(1, 1.25, 1.0, 1.0);
  const auto     other = s.add_particle(1, 2.0, 2.0, 2.0);
  FilamentMap    filaments;
  filaments.resize(s.size());
  filaments.filament_of[bead] = 0;
  Engine::Parameters ep;
  ep.time_step = 0.01;
  Engine engine(s, Box({{4, 4, 4}}, {{true, true, true}}), ep);
  engine.add_force_term(std::make_unique<ListOnly>(0.5));
  auto  bonds_owner = std::make_unique<BondHarmonic>("acp bonds", 0.0);
  auto &bonds       = *bonds_owner;
  bonds.add_bond(other, bead, 0.2);
  engine.add_force_term(std::move(bonds_owner));
  engine.add_plugin(std::make_unique<BellDemboKinetics>("acp kinetics",
                                                        BellDemboParameters{},
                                                        std::vector<std::uint32_t>{acp},
                                                        std::vector<std::uint32_t>{bead},
                                                        filaments,
                                                        bonds));
  EXPECT_THROW(engine.setup(), std::invalid_argument);
}
