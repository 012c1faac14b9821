// The relaxation's Langevin thermostat (particles/forces/langevin_thermostat): it brings free
// particles to its temperature, damps a velocity as exp(-zeta t / m), gives the same trajectory on
// any thread count, and does nothing at zero friction.

#include "particles/builders/fluid_fill.h"
#include "particles/engine.h"
#include "particles/forces/langevin_thermostat.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <memory>

using namespace cellmech::particles;

namespace
{
  struct FreeParticles
  {
    ParticleSystem          system;
    std::unique_ptr<Engine> engine;
    LangevinThermostat     *thermostat = nullptr;

    FreeParticles(double friction, double kBT, double dt, double start_kBT, double rho = 2.0)
        : system(species())
    {
      fill_block(
          system, 0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(10.0), rho, start_kBT, 7);
      Engine::Parameters p;
      p.time_step = dt;
      p.seed      = 3;
      engine      = std::make_unique<Engine>(system, Box({{10, 10, 10}}, {{true, true, true}}), p);
      auto term   = std::make_unique<LangevinThermostat>(
          std::vector<bool>{true}, LangevinThermostat::Parameters{friction, kBT});
      thermostat = term.get();
      engine->add_force_term(std::move(term));
      engine->setup();
    }
    static SpeciesTable
    species()
    {
      SpeciesTable s;
      s.add("free", 2.0); // mass 2: the damping rate is zeta / m, the temperature independent of m
      return s;
    }
    double
    temperature() const
    {
      double sum = 0;
      for (std::size_t i = 0; i < system.size(); ++i)
        sum +=
            system.vx[i] * system.vx[i] + system.vy[i] * system.vy[i] + system.vz[i] * system.vz[i];
      return 2.0 * sum / (3.0 * static_cast<double>(system.size()));
    }
  };
} // namespace

TEST(LangevinThermostat, BringsFreeParticlesToItsTemperature)
{
  // 2000 particles from kBT 0.2 to 1.5; zeta / m = 1, so t = 10 is ten relaxation times.
  FreeParticles f(2.0, 1.5, 0.005, 0.2);
  for (int k = 0; k < 2000; ++k)
    f.engine->step();
  double sum = 0;
  int    n   = 0;
  for (int k = 0; k < 4000; ++k)
    {
      f.engine->step();
      if (k % 20 == 0)
        sum += f.temperature(), ++n;
    }
  const double t = sum / n;
  std::cout << "free particles: kBT = " << t << " (target 1.5, " << f.system.size()
            << " particles, 200 samples over 20 relaxation times)\n";
  // One sample has relative sd sqrt(2 / 3N) = 0.018; ~20 independent samples give 0.004. The
  // scheme's own bias is O(zeta dt / m) = 0.005.
  EXPECT_NEAR(t, 1.5, 0.02 * 1.5);
}

TEST(LangevinThermostat, DampsAVelocityExponentially)
{
  FreeParticles       f(4.0, 0.0, 0.001, 1.0, 0.1); // no noise; zeta / m = 2
  std::vector<double> v0(f.system.size());
  for (std::size_t i = 0; i < f.system.size(); ++i)
    v0[f.system.id[i]] = f.system.vx[i];
  for (int k = 0; k < 1000; ++k) // t = 1
    f.engine->step();
  for (std::size_t i = 0; i < f.system.size(); ++i)
    EXPECT_NEAR(f.system.vx[i],
                v0[f.system.id[i]] * std::exp(-2.0),
                1e-3 * std::abs(v0[f.system.id[i]]) + 1e-12);
}

TEST(LangevinThermostat, SameTrajectoryOnOneAndTwoThreads)
{
  auto run = [](int threads) {
    omp_set_num_threads(threads);
    FreeParticles f(2.0, 1.0, 0.005, 1.0);
    for (int k = 0; k < 200; ++k)
      f.engine->step();
    std::vector<double> x(f.system.size());
    for (std::size_t i = 0; i < f.system.size(); ++i)
      x[f.system.id[i]] = f.system.x[i];
    return x;
  };
  const auto one = run(1);
  const auto two = run(2);
  omp_set_num_threads(2);
  EXPECT_TRUE(one == two);
}

TEST(LangevinThermostat, ZeroFrictionAddsNothing)
{
  FreeParticles damped(2.0, 1.0, 0.005, 1.0);
  // setup() computed the forces of step 0 with the friction on: compute them again without.
  damped.thermostat->set_friction(0);
  damped.engine->setup();
  FreeParticles reference(2.0, 1.0, 0.005, 1.0);
  for (int k = 0; k < 50; ++k)
    damped.engine->step();
  // Free flight: x(t) = x(0) + v t, the velocities untouched.
  for (std::size_t i = 0; i < damped.system.size(); ++i)
    {
      const auto j = reference.system.index(damped.system.id[i]);
      EXPECT_EQ(damped.system.vx[i], reference.system.vx[j]);
    }
  EXPECT_THROW(damped.thermostat->set_friction(-1), std::invalid_argument);
}
