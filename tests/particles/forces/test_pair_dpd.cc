// Force-style tests of the DPD pair term (LAMMPS unittest/force-styles in spirit): F = -grad U by
// central differences, zero net force, a single pair against the closed form, SIMD kernel against
// the portable kernel, energy/forces/virial of a fixed configuration against stored references, and
// a few steps + checkpoint + restart compared again.

#include "../fluid_fixture.h"
#include "../reference_file.h"

#include "particles/core/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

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
  std::cout << "relative |F - F_fd| / |F_fd| = " << error << " (kernel " << PairDpd::kernel_name()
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

TEST(PairDpd, SimdKernelMatchesPortableKernel)
{
  if (PairDpd::kernel_name() != "avx512")
    {
      std::cout << "no AVX-512 on this CPU: only the portable kernel exists here\n";
      return;
    }
  for (const bool lees_edwards : {false, true})
    {
      Box box({{6, 6, 6}}, {{true, true, true}});
      if (lees_edwards)
        box.set_lees_edwards(LeesEdwardsMode::steady, 0.5, 0, 0);
      Fluid simd(6.0, 3.0, 25.0, 4.5, 0.01, 21, 1.0, box);
      Fluid portable(6.0, 3.0, 25.0, 4.5, 0.01, 21, 1.0, box);
      for (auto &t : portable.engine->force_terms())
        dynamic_cast<PairDpd &>(*t).use_generic_kernel(true);
      for (int step = 0; step < 3; ++step)
        {
          simd.engine->step();
          portable.engine->step();
        }
      // Both runs sort their particles the same way; compare by id all the same.
      std::vector<double> f_ref(3 * portable.system.size());
      for (std::size_t i = 0; i < portable.system.size(); ++i)
        {
          const auto k     = simd.system.index(portable.system.id[i]);
          f_ref[3 * k]     = portable.system.force.x(i);
          f_ref[3 * k + 1] = portable.system.force.y(i);
          f_ref[3 * k + 2] = portable.system.force.z(i);
        }
      // Random forces are most of the total: a single differing random bit would show at O(1).
      EXPECT_LE(relative_force_error(simd.system, f_ref), 2e-5) << "Lees-Edwards " << lees_edwards;
    }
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
