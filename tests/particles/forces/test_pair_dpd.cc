// Force-style tests of the DPD pair term (LAMMPS unittest/force-styles in spirit): F = -grad U by
// central differences, zero net force, a single pair against the closed form, every SIMD target
// bit-identical to the scalar one, energy/forces/virial of a fixed configuration against stored
// references, and a few steps + checkpoint + restart compared again.

#include "../fluid_fixture.h"
#include "../reference_file.h"

#include "particles/core/random.h"
#include "particles/core/simd_target.h"

#include <deal.II/base/parameter_handler.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <utility>

using namespace cellmech::particles;
using cellmech::particles::testing::by_id;
using cellmech::particles::testing::Fluid;
using cellmech::particles::testing::ReferenceFile;

namespace
{
  /// Total conservative energy by brute force in double precision.
  double
  conservative_energy(const ParticleSystem &s, const Box &box, const DpdCoefficients &c)
  {
    double e = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
      for (std::size_t j = i + 1; j < s.size(); ++j)
        {
          double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], dz = s.z[i] - s.z[j], dv = 0;
          box.minimum_image(dx, dy, dz, dv, 0);
          e += PairDpd::pair_energy(c, std::sqrt(dx * dx + dy * dy + dz * dz));
        }
    return e;
  }

  double
  relative_force_error(const ParticleSystem &s, const std::vector<double> &f_ref)
  {
    double diff = 0, norm = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
      {
        const double f[3] = {s.force.x(i), s.force.y(i), s.force.z(i)};
        for (int d = 0; d < 3; ++d)
          {
            diff += std::pow(f[d] - f_ref[3 * i + d], 2);
            norm += std::pow(f_ref[3 * i + d], 2);
          }
      }
    return std::sqrt(diff / norm);
  }
} // namespace

TEST(PairDpd, ForceIsMinusGradientOfEnergy)
{
  // gamma = 0: only the conservative force, which derives from U = sum a rc/2 (1 - r/rc)^2.
  Fluid                 fluid(4.0, 3.0, 25.0, 0.0, 0.01, 11);
  const DpdCoefficients c{25.0, 0.0, 1.0};
  ParticleSystem       &s   = fluid.system;
  const Box            &box = fluid.engine->box();
  std::vector<double>   f_fd(3 * s.size());
  const double          h = 1e-5;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (int d = 0; d < 3; ++d)
      {
        std::vector<double> &coord = d == 0 ? s.x : d == 1 ? s.y : s.z;
        const double         keep  = coord[i];
        coord[i]                   = keep + h;
        const double up            = conservative_energy(s, box, c);
        coord[i]                   = keep - h;
        const double down          = conservative_energy(s, box, c);
        coord[i]                   = keep;
        f_fd[3 * i + d]            = -(up - down) / (2 * h);
      }
  const double error = relative_force_error(s, f_fd);
  std::cout << "relative |F - F_fd| / |F_fd| = " << error << " (SIMD target " << simd_target()
            << ")\n";
  EXPECT_LE(error, 1e-6);
}

TEST(PairDpd, NetForceIsExactlyZero)
{
  Fluid fluid(5.0, 3.0, 25.0, 4.5, 0.01, 3);
  for (int step = 0; step < 5; ++step)
    fluid.engine->step();
  const auto  &f  = fluid.system.force;
  std::int64_t sx = 0, sy = 0, sz = 0;
  for (std::size_t i = 0; i < f.size(); ++i)
    sx += f.fx[i], sy += f.fy[i], sz += f.fz[i];
  // Fixed-point forces of a pair are exact negatives of each other: the sum is zero to the bit.
  EXPECT_EQ(sx, 0);
  EXPECT_EQ(sy, 0);
  EXPECT_EQ(sz, 0);
}

TEST(PairDpd, SinglePairMatchesClosedForm)
{
  SpeciesTable species;
  species.add("fluid", 1.0);
  ParticleSystem s(species);
  s.add_particle(0, 1.0, 1.0, 1.0, 0.3, -0.2, 0.5);
  s.add_particle(0, 1.45, 1.2, 0.85, -0.4, 0.1, 0.2);
  Box                box({{3, 3, 3}}, {{true, true, true}});
  Engine::Parameters p;
  p.time_step = 0.01;
  p.seed      = 99;
  Engine                engine(s, box, p);
  const DpdCoefficients c{25.0, 4.5, 1.0};
  engine.add_force_term(std::make_unique<PairDpd>(1.0, 1, std::vector<DpdCoefficients>{c}));
  engine.setup();
  // The engine may have reordered the two particles: look them up by id.
  const auto   a = s.index(0), b = s.index(1);
  const double d[3] = {s.x[a] - s.x[b], s.y[a] - s.y[b], s.z[a] - s.z[b]};
  const double v[3] = {s.vx[a] - s.vx[b], s.vy[a] - s.vy[b], s.vz[a] - s.vz[b]};
  const double xi   = unit_variance_uniform(pair_random_bits(step_key(99, 0), 0, 1));
  double       f[3];
  PairDpd::pair_force(c, 1.0, 0.01, d, v, xi, f);
  const double got[3] = {s.force.x(a), s.force.y(a), s.force.z(a)};
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(got[k], f[k], 2e-5 * std::abs(f[k]) + 1e-6);
  EXPECT_EQ(s.force.fx[a] + s.force.fx[b], 0);
}

namespace
{
  /// Everything a step leaves that the kernels decide, by id: fixed-point forces, positions,
  /// velocities, energy and virial.
  struct StepState
  {
    std::vector<std::int64_t> fx, fy, fz;
    std::vector<double>       x, y, z, vx, vy, vz;
    std::vector<double>       tally;

    bool
    operator==(const StepState &o) const
    {
      return fx == o.fx && fy == o.fy && fz == o.fz && x == o.x && y == o.y && z == o.z &&
             vx == o.vx && vy == o.vy && vz == o.vz && tally == o.tally;
    }
  };

  /// Two species with different coefficients (the pair-table path of the kernel) or one (the
  /// uniform path), optionally under Lees-Edwards shear; `steps` steps, observed at the end.
  StepState
  run_on_target(const std::string &target, bool two_species, bool lees_edwards, int steps)
  {
    const ScopedSimdTarget on(target);
    SpeciesTable           species;
    species.add("a", 1.0);
    species.add("b", 1.0);
    ParticleSystem system(species);
    fill_block(system, 0, Eigen::Vector3d::Zero(), Eigen::Vector3d(6, 3, 6), 3.0, 1.0, 21);
    fill_block(system,
               two_species ? 1 : 0,
               Eigen::Vector3d(0, 3, 0),
               Eigen::Vector3d(6, 6, 6),
               3.0,
               1.0,
               22);
    Box box({{6, 6, 6}}, {{true, true, true}});
    if (lees_edwards)
      box.set_lees_edwards(LeesEdwardsMode::steady, 0.5, 0, 0);
    Engine::Parameters p;
    p.time_step = 0.01;
    p.seed      = 5;
    Engine                engine(system, box, p);
    const DpdCoefficients aa{25.0, 4.5, 1.0}, ab{40.0, 3.0, 0.9}, bb{30.0, 6.0, 1.1};
    engine.add_force_term(
        std::make_unique<PairDpd>(1.0, 2, std::vector<DpdCoefficients>{aa, ab, ab, bb}));
    engine.setup();
    for (int s = 0; s < steps; ++s)
      engine.step();
    Observables obs;
    engine.observe_now(obs);
    StepState st;
    st.fx = by_id(system, system.force.fx), st.fy = by_id(system, system.force.fy);
    st.fz = by_id(system, system.force.fz);
    st.x = by_id(system, system.x), st.y = by_id(system, system.y), st.z = by_id(system, system.z);
    st.vx = by_id(system, system.vx), st.vy = by_id(system, system.vy);
    st.vz    = by_id(system, system.vz);
    st.tally = {obs.total.potential.energy};
    for (int c = 0; c < 6; ++c)
      for (const double v : {obs.total.potential.conservative[c],
                             obs.total.potential.dissipative[c],
                             obs.total.potential.random[c]})
        st.tally.push_back(v);
    return st;
  }
} // namespace

TEST(PairDpd, EveryTargetGivesBitIdenticalStepsForcesAndVirial)
{
  // The kernel does the same IEEE operations in the same order on every instruction set, so the
  // trajectory, the fixed-point forces and the tallies agree to the bit with the scalar target.
  const auto targets = available_simd_targets();
  std::cout << "targets on this CPU:";
  for (const auto &t : targets)
    std::cout << " " << t;
  std::cout << "\n";
  ASSERT_FALSE(targets.empty());
  EXPECT_EQ(targets.back(), "scalar");
  for (const bool two_species : {false, true})
    for (const bool lees_edwards : {false, true})
      {
        const StepState reference = run_on_target("scalar", two_species, lees_edwards, 20);
        for (const auto &target : targets)
          EXPECT_TRUE(run_on_target(target, two_species, lees_edwards, 20) == reference)
              << target << " differs from scalar (two species " << two_species << ", Lees-Edwards "
              << lees_edwards << ")";
      }
}

namespace
{
  /// Fixed-point forces by id after the set-up's force computation: a fluid with one stiff
  /// particle of species b near its middle, whose pairs with the fluid have conservative
  /// coefficient a_ab.
  std::vector<std::int64_t>
  forces_with_one_stiff_particle(const std::string &target, double a_ab)
  {
    const ScopedSimdTarget on(target);
    SpeciesTable           species;
    species.add("a", 1.0);
    species.add("b", 1.0);
    ParticleSystem system(species);
    fill_block(system, 0, Eigen::Vector3d::Zero(), Eigen::Vector3d(6, 6, 6), 3.0, 1.0, 23);
    system.add_particle(1, 3.01, 2.98, 3.02);
    Box                box({{6, 6, 6}}, {{true, true, true}});
    Engine::Parameters p;
    p.time_step = 0.01;
    p.seed      = 8;
    Engine                engine(system, box, p);
    const DpdCoefficients aa{25.0, 4.5, 1.0}, ab{a_ab, 4.5, 1.0};
    engine.add_force_term(
        std::make_unique<PairDpd>(1.0, 2, std::vector<DpdCoefficients>{aa, ab, ab, aa}));
    engine.setup();
    std::vector<std::int64_t> f = by_id(system, system.force.fx);
    for (const auto &row : {by_id(system, system.force.fy), by_id(system, system.force.fz)})
      f.insert(f.end(), row.begin(), row.end());
    return f;
  }
} // namespace

TEST(PairDpd, ForcesBeyondTheExactDoubleRangeSumInIntegersOnEveryTarget)
{
  // The kernel sums a particle's fixed-point pair forces in double when every scaled force of
  // its batch lies below 2^44 (|F| < 4096: exact sums), in 64-bit integers otherwise. With
  // a_ab = 1e9 the stiff particle's scaled pair forces reach about 2^61, some 30 bits above the
  // smallest of the fluid's, so sums in double would round (with the integer sums removed, the
  // net force below comes out at -206 and 121 fixed-point units): the batches holding those
  // pairs must take the integer sums, the others may take the double sums, and each pair's two
  // listings must still cancel to the bit, on every target alike.
  const auto reference = forces_with_one_stiff_particle("scalar", 1e9);
  const auto n         = reference.size() / 3;
  const auto stiff     = n - 1; // the last id
  EXPECT_GT(std::abs(static_cast<double>(reference[stiff])) * force_fixed_point_inv_scale, 4096.0)
      << "the stiff particle's force must exceed the double-sum range";
  for (const auto &target : available_simd_targets())
    {
      const auto f = forces_with_one_stiff_particle(target, 1e9);
      EXPECT_TRUE(f == reference) << target << " differs from scalar";
      for (int d = 0; d < 3; ++d)
        {
          std::int64_t sum = 0;
          for (std::size_t i = 0; i < n; ++i)
            sum += f[d * n + i];
          EXPECT_EQ(sum, 0) << target << ", component " << d;
        }
    }
}

TEST(PairDpd, SimdTargetCanBeChosenAndIsRestored)
{
  // The best target unless CELLMECH_SIMD_TARGET chose another.
  const std::string best = simd_target();
  if (std::getenv("CELLMECH_SIMD_TARGET") == nullptr)
    {
      EXPECT_EQ(best, available_simd_targets().front());
    }
  {
    const ScopedSimdTarget scalar("scalar");
    EXPECT_EQ(simd_target(), "scalar");
  }
  EXPECT_EQ(simd_target(), best);
  EXPECT_THROW(use_simd_target("no-such-target"), std::invalid_argument);
  EXPECT_EQ(simd_target(), best);
}

TEST(PairDpd, ReferenceEnergyForcesVirialThenStepsAndRestart)
{
  namespace fs = std::filesystem;
  Fluid         fluid(4.0, 3.0, 25.0, 4.5, 0.01, 5);
  ReferenceFile ref(fs::path(CELLMECH_TEST_REFERENCE_DIR) / "pair_dpd.txt");
  Observables   obs;
  fluid.engine->observe_now(obs);
  auto record = [&](const std::string &prefix) {
    ref.check(prefix + "energy", obs.total.potential.energy, 1e-6);
    for (int c = 0; c < 6; ++c)
      {
        ref.check(prefix + "virial_conservative_" + std::to_string(c),
                  obs.total.potential.conservative[c],
                  1e-5);
        ref.check(prefix + "virial_dissipative_" + std::to_string(c),
                  obs.total.potential.dissipative[c],
                  1e-4);
        ref.check(
            prefix + "virial_random_" + std::to_string(c), obs.total.potential.random[c], 1e-4);
      }
    for (std::uint32_t id = 0; id < 8; ++id)
      {
        const auto i = fluid.system.index(id);
        ref.check(prefix + "fx_" + std::to_string(id), fluid.system.force.x(i), 1e-5);
        ref.check(prefix + "fy_" + std::to_string(id), fluid.system.force.y(i), 1e-5);
        ref.check(prefix + "fz_" + std::to_string(id), fluid.system.force.z(i), 1e-5);
      }
  };
  record("init_");

  // Conservative virial against a double-precision brute force.
  {
    const ParticleSystem &s    = fluid.system;
    double                w[3] = {0, 0, 0};
    const DpdCoefficients c{25.0, 4.5, 1.0};
    for (std::size_t i = 0; i < s.size(); ++i)
      for (std::size_t j = i + 1; j < s.size(); ++j)
        {
          double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], dz = s.z[i] - s.z[j], dv = 0;
          fluid.engine->box().minimum_image(dx, dy, dz, dv, 0);
          const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
          if (r < 1)
            {
              const double f = c.a * (1 - r) / r;
              w[0] += dx * dx * f, w[1] += dy * dy * f, w[2] += dz * dz * f;
            }
        }
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(obs.total.potential.conservative[c], w[c], 1e-5 * std::abs(w[c]));
  }

  for (int step = 0; step < 10; ++step)
    fluid.engine->step();
  const fs::path checkpoint = fs::temp_directory_path() / "cellmech_pair_dpd_restart.h5";
  fluid.engine->write_checkpoint(checkpoint);
  for (int step = 0; step < 10; ++step)
    fluid.engine->step();
  fluid.engine->observe_now(obs);
  record("run_");

  Fluid restarted(4.0, 3.0, 25.0, 4.5, 0.01, 5);
  restarted.engine->read_checkpoint(checkpoint);
  for (int step = 0; step < 10; ++step)
    restarted.engine->step();
  EXPECT_TRUE(by_id(restarted.system, restarted.system.x) == by_id(fluid.system, fluid.system.x));
  EXPECT_TRUE(by_id(restarted.system, restarted.system.vz) == by_id(fluid.system, fluid.system.vz));
  fs::remove(checkpoint);
  ref.finish();
}

// Force-only steps batch the pairs of several particles into full SIMD blocks; observed steps go
// one particle at a time. Both must give the same fixed-point forces, bit for bit.
TEST(PairDpd, BatchedForcesEqualObservedForcesBitForBit)
{
  for (const bool two_species : {false, true})
    for (const bool lees_edwards : {false, true})
      {
        SpeciesTable species;
        species.add("a", 1.0);
        species.add("b", 1.0);
        ParticleSystem                         s(species);
        std::mt19937                           rng(7);
        std::uniform_real_distribution<double> u(0.0, 6.0), v(-1.0, 1.0);
        for (int k = 0; k < 648; ++k)
          s.add_particle(two_species ? static_cast<SpeciesIndex>(k % 2) : 0,
                         u(rng),
                         u(rng),
                         u(rng),
                         v(rng),
                         v(rng),
                         v(rng));
        Box box({{6, 6, 6}}, {{true, true, true}});
        if (lees_edwards)
          box.set_lees_edwards(LeesEdwardsMode::steady, 0.5, 0, 0);
        Engine::Parameters p;
        p.time_step = 0.01;
        p.seed      = 5;
        Engine engine(s, box, p);
        // Different coefficients for unlike pairs make the kernel take its table path.
        const DpdCoefficients like{25.0, 4.5, 1.0}, unlike{40.0, 3.0, 0.9};
        engine.add_force_term(std::make_unique<PairDpd>(
            1.0, 2, std::vector<DpdCoefficients>{like, unlike, unlike, like}));
        engine.setup();
        for (int step = 0; step < 5; ++step)
          engine.step();
        const auto  fx = s.force.fx, fy = s.force.fy, fz = s.force.fz;
        Observables obs;
        engine.observe_now(obs);
        EXPECT_EQ(fx, s.force.fx) << "two species " << two_species << ", LE " << lees_edwards;
        EXPECT_EQ(fy, s.force.fy);
        EXPECT_EQ(fz, s.force.fz);
      }
}

namespace
{
  /// A fluid stepped `steps` times under the scene's Pair DPD section (Thermal noise as given) and
  /// the engine seed `seed`: forces by id and the random part of the virial.
  std::pair<std::vector<std::int64_t>, double>
  noise_run(bool thermal_noise, unsigned int seed, int steps)
  {
    dealii::ParameterHandler prm;
    PairDpd::Parameters::declare_parameters(prm);
    prm.enter_subsection("Pair DPD");
    prm.set("Interactions", "a-a: 25/4.5/1");
    prm.set("Thermal noise", thermal_noise);
    prm.leave_subsection();
    PairDpd::Parameters pp;
    pp.parse_parameters(prm);

    SpeciesTable species;
    species.add("a", 1.0);
    ParticleSystem system(species);
    fill_block(system, 0, Eigen::Vector3d::Zero(), Eigen::Vector3d(5, 5, 5), 3.0, 1.0, 21);
    Box                box({{5, 5, 5}}, {{true, true, true}});
    Engine::Parameters p;
    p.time_step = 0.01;
    p.seed      = seed;
    Engine engine(system, box, p);
    engine.add_force_term(std::make_unique<PairDpd>(pp, species));
    engine.setup();
    for (int s = 0; s < steps; ++s)
      engine.step();
    Observables obs;
    engine.observe_now(obs);
    double random_virial = 0;
    for (int c = 0; c < 6; ++c)
      random_virial += std::abs(obs.total.potential.random[c]);
    return {by_id(system, system.force.fx), random_virial};
  }
} // namespace

TEST(PairDpd, WithoutThermalNoiseTheRunIsTheSameForEverySeed)
{
  const auto [forces_1, random_1] = noise_run(false, 1, 5);
  const auto [forces_2, random_2] = noise_run(false, 2, 5);
  EXPECT_EQ(forces_1, forces_2);
  EXPECT_EQ(random_1, 0.0);
  // With the noise, the seed matters and the random virial is there.
  const auto [noisy_1, noisy_random_1] = noise_run(true, 1, 5);
  const auto [noisy_2, noisy_random_2] = noise_run(true, 2, 5);
  EXPECT_NE(noisy_1, noisy_2);
  EXPECT_GT(noisy_random_1, 0.0);
  EXPECT_GT(noisy_random_2, 0.0);
}
