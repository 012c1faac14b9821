// Engine-level guarantees: bit-identical trajectories for any thread count and across a checkpoint
// restart, a clear stop (with the last good state saved) when the time step is unstable, rigid-body
// loads, and an external field that is minus the gradient of its potential.

#include "fluid_fixture.h"

#include "particles/builders/cone_probe.h"
#include "particles/builders/fluid_fill.h"
#include "particles/cytoskeleton/bond_harmonic.h"
#include "particles/forces/external_field.h"
#include "particles/io/hdf5_file.h"

#include <gtest/gtest.h>

#include <omp.h>

#include <filesystem>

using namespace cellmech::particles;
using cellmech::particles::testing::by_id;
using cellmech::particles::testing::Fluid;

namespace
{
  std::vector<double>
  run_positions(int threads, unsigned int steps)
  {
    omp_set_num_threads(threads);
    Fluid fluid(8.0, 3.0, 25.0, 4.5, 0.01, 17);
    for (unsigned int s = 0; s < steps; ++s)
      fluid.engine->step();
    std::vector<double> r = by_id(fluid.system, fluid.system.x);
    for (const auto *c : {&fluid.system.y, &fluid.system.z})
      {
        const auto v = by_id(fluid.system, *c);
        r.insert(r.end(), v.begin(), v.end());
      }
    return r;
  }
} // namespace

TEST(Engine, BitIdenticalForOneAndTwoThreads)
{
  const auto one = run_positions(1, 1000);
  const auto two = run_positions(2, 1000);
  omp_set_num_threads(2);
  ASSERT_EQ(one.size(), two.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < one.size(); ++i)
    differing += one[i] != two[i];
  EXPECT_EQ(differing, 0u);
}

TEST(Engine, RestartFromCheckpointIsBitIdentical)
{
  namespace fs              = std::filesystem;
  const fs::path checkpoint = fs::temp_directory_path() / "cellmech_engine_restart.h5";
  Fluid          continuous(8.0, 3.0, 25.0, 4.5, 0.01, 23);
  for (int s = 0; s < 500; ++s)
    continuous.engine->step();
  continuous.engine->write_checkpoint(checkpoint);
  for (int s = 0; s < 500; ++s)
    continuous.engine->step();

  Fluid restarted(8.0, 3.0, 25.0, 4.5, 0.01, 23);
  restarted.engine->read_checkpoint(checkpoint);
  EXPECT_EQ(restarted.system.step, 500u);
  for (int s = 0; s < 500; ++s)
    restarted.engine->step();
  EXPECT_EQ(restarted.system.step, 1000u);
  for (const auto member :
       {&ParticleSystem::x, &ParticleSystem::y, &ParticleSystem::z, &ParticleSystem::vx})
    EXPECT_TRUE(by_id(restarted.system, restarted.system.*member) ==
                by_id(continuous.system, continuous.system.*member));
  fs::remove(checkpoint);
}

TEST(Engine, RestartReproducesEnergiesAndVirialsBitForBit)
{
  // Energies and virials are sums in the particles' memory order. A restart brings the particles
  // back in the order of the interrupted run's last neighbour-list build (its positions are in
  // the checkpoint) and within a cell that order is by id, so the sums are the same as those of
  // the uninterrupted run, also at the next rebuilds. Checkpoints at steps with and without a
  // rebuild just before.
  namespace fs              = std::filesystem;
  const fs::path checkpoint = fs::temp_directory_path() / "cellmech_engine_restart_obs.h5";
  for (const int at : {137, 250, 401})
    {
      std::vector<double> a, b;
      auto                record = [](Fluid &fluid, std::vector<double> &out) {
        Observables o;
        fluid.engine->step(&o);
        out.push_back(o.potential_energy());
        for (const double w : o.total.potential.conservative)
          out.push_back(w);
        for (const double w : o.total.potential.random)
          out.push_back(w);
      };
      Fluid continuous(6.0, 3.0, 25.0, 4.5, 0.02, 29);
      for (int s = 0; s < at; ++s)
        continuous.engine->step();
      continuous.engine->write_checkpoint(checkpoint);
      for (int s = 0; s < 300; ++s)
        record(continuous, a);
      Fluid restarted(6.0, 3.0, 25.0, 4.5, 0.02, 29);
      restarted.engine->read_checkpoint(checkpoint);
      for (int s = 0; s < 300; ++s)
        record(restarted, b);
      std::size_t differing = 0;
      for (std::size_t k = 0; k < a.size(); ++k)
        differing += a[k] != b[k];
      EXPECT_EQ(differing, 0u) << "restart at step " << at << ": " << differing << " of "
                               << a.size() << " observables differ";
      EXPECT_GT(continuous.engine->neighbour_list()->n_builds(), 1u);
    }
  fs::remove(checkpoint);
}

TEST(Engine, CheckpointOfAnotherSceneIsRejected)
{
  namespace fs              = std::filesystem;
  const fs::path checkpoint = fs::temp_directory_path() / "cellmech_engine_mismatch.h5";
  Fluid          a(5.0, 3.0, 25.0, 4.5, 0.01, 1);
  a.engine->write_checkpoint(checkpoint);
  Fluid b(6.0, 3.0, 25.0, 4.5, 0.01, 1);
  EXPECT_THROW(b.engine->read_checkpoint(checkpoint), std::runtime_error);
  EXPECT_THROW(b.engine->read_checkpoint(fs::temp_directory_path() / "no_such_checkpoint.h5"),
               std::runtime_error);
  fs::remove(checkpoint);
}

TEST(Engine, UnstableTimeStepStopsWithMessageAndSavesLastGoodState)
{
  namespace fs        = std::filesystem;
  const fs::path last = fs::temp_directory_path() / "cellmech_last_good.h5";
  fs::remove(last);
  // dt = 0.2 with a = 25 is far past the stable limit of this integrator.
  Fluid fluid(6.0, 3.0, 25.0, 4.5, 0.2, 2);
  fluid.engine->set_failure_state_path(last);
  try
    {
      for (int s = 0; s < 2000; ++s)
        fluid.engine->step();
      FAIL() << "no instability detected";
    }
  catch (const InstabilityError &e)
    {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("instability: unstable time step", 0), 0u) << what;
      EXPECT_NE(what.find("Time step"), std::string::npos) << what;
      EXPECT_NE(what.find("largest force on it at step"), std::string::npos) << what;
      EXPECT_NE(what.find("pair dpd |F| = "), std::string::npos) << what;
      EXPECT_NE(what.find("saved to"), std::string::npos) << what;
    }
  ASSERT_TRUE(fs::exists(last));
  io::Hdf5File h5(last, io::Hdf5File::Mode::read);
  for (const double x : h5.read<double>("x"))
    ASSERT_TRUE(std::isfinite(x));
  fs::remove(last);
}

TEST(Engine, UnstableStepNamesTheTermThatKickedTheParticle)
{
  // Two particles on a bond far too stiff for dt (omega dt = sqrt(2 k / (m / 2)) dt = 20, the
  // Verlet limit is 2), inside a soft fluid: the bond's oscillation grows until a particle jumps.
  SpeciesTable species;
  species.add("fluid", 1.0);
  ParticleSystem s(species);
  fill_block(s, 0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(6.0), 3.0, 1.0, 4);
  Engine::Parameters p;
  p.time_step = 0.01;
  Engine engine(s, Box({{6, 6, 6}}, {{true, true, true}}), p);
  engine.add_force_term(
      std::make_unique<PairDpd>(1.0, 1, std::vector<DpdCoefficients>{{25.0, 4.5, 1.0}}));
  const std::uint32_t a = s.id[0], b = s.id[1];
  auto                bond = std::make_unique<cytoskeleton::BondHarmonic>("stiff bond", 1e6);
  bond->add_bond(a, b, 0.5);
  engine.add_force_term(std::move(bond));
  engine.setup();
  try
    {
      for (int k = 0; k < 1000; ++k)
        engine.step();
      FAIL() << "no instability detected";
    }
  catch (const InstabilityError &e)
    {
      const std::string what = e.what();
      EXPECT_NE(what.find("largest force on it at step"), std::string::npos) << what;
      EXPECT_NE(what.find(": stiff bond |F| = "), std::string::npos) << what;
      const bool one_of_the_pair =
          what.find("particle " + std::to_string(a) + " ") != std::string::npos ||
          what.find("particle " + std::to_string(b) + " ") != std::string::npos;
      EXPECT_TRUE(one_of_the_pair) << what;
    }
}

TEST(Engine, CoincidentParticlesOfASoftFluidRunStably)
{
  // Overlapping initial particles: every particle of a fluid doubled at its very position. DPD
  // has no force (no direction) at r = 0; the other particles push each pair apart.
  SpeciesTable species;
  species.add("fluid", 1.0);
  ParticleSystem s(species);
  fill_block(s, 0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(5.0), 1.5, 1.0, 6);
  const std::vector<Eigen::Vector3d> copies = [&] {
    std::vector<Eigen::Vector3d> points;
    for (std::size_t i = 0; i < s.size(); ++i)
      points.emplace_back(s.x[i], s.y[i], s.z[i]);
    return points;
  }();
  add_particles(s, 0, copies);
  Engine::Parameters p;
  p.time_step = 0.01;
  Engine engine(s, Box({{5, 5, 5}}, {{true, true, true}}), p);
  engine.add_force_term(
      std::make_unique<PairDpd>(1.0, 1, std::vector<DpdCoefficients>{{25.0, 4.5, 1.0}}));
  engine.setup();
  double temperature = 0;
  for (int k = 1; k <= 2000; ++k)
    if (k > 1000 && k % 10 == 0)
      {
        Observables o;
        engine.step(&o);
        temperature += o.total.temperature / 100;
      }
    else
      engine.step();
  for (std::size_t i = 0; i < s.size(); ++i)
    ASSERT_TRUE(std::isfinite(s.x[i]) && std::isfinite(s.vx[i]));
  EXPECT_NEAR(temperature, 1.0, 0.05);
}

TEST(Engine, LastGoodStateIsTheSnapshotInIdOrder)
{
  namespace fs        = std::filesystem;
  const fs::path last = fs::temp_directory_path() / "cellmech_last_good_reordered.h5";
  fs::remove(last);
  SpeciesTable species;
  species.add("fluid", 1.0);
  ParticleSystem s(species);
  fill_block(s, 0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(6.0), 3.0, 1.0, 9);
  Engine::Parameters p;
  p.snapshot_interval = 50;
  Engine engine(s, Box({{6, 6, 6}}, {{true, true, true}}), p);
  engine.add_force_term(
      std::make_unique<PairDpd>(1.0, 1, std::vector<DpdCoefficients>{{25.0, 4.5, 1.0}}));
  engine.setup();
  engine.set_failure_state_path(last);
  for (int k = 0; k < 100; ++k) // snapshot at step 100, after many list builds (reorders)
    engine.step();
  const auto x_at_snapshot = by_id(s, s.x);
  for (int k = 0; k < 20; ++k)
    engine.step();
  s.vx[s.index(5)] = 1e4; // a particle that jumps far in one step
  EXPECT_THROW(engine.step(), InstabilityError);
  io::Hdf5File h5(last, io::Hdf5File::Mode::read);
  EXPECT_EQ(h5.read_uint_attribute("step"), 100u);
  EXPECT_TRUE(h5.read<double>("x") == x_at_snapshot);
  fs::remove(last);
}

TEST(Engine, RigidBodyDragOpposesMotionAndGrowsWithSpeed)
{
  auto drag = [](double speed) {
    Fluid fluid(8.0, 3.0, 25.0, 4.5, 0.01, 31);
    // A compact cluster of particles near the centre becomes the body.
    std::vector<std::uint32_t> members;
    for (std::uint32_t i = 0; i < fluid.system.size(); ++i)
      {
        const double dx = fluid.system.x[i] - 4, dy = fluid.system.y[i] - 4,
                     dz = fluid.system.z[i] - 4;
        if (dx * dx + dy * dy + dz * dz < 1.0)
          members.push_back(fluid.system.id[i]);
      }
    auto &body =
        fluid.engine->add_rigid_body(RigidBody("probe",
                                               members,
                                               fluid.system,
                                               PrescribedMotion::constant_velocity({speed, 0, 0}),
                                               Eigen::Vector3d(4, 4, 4)));
    fluid.engine->setup();
    double sum = 0;
    for (int s = 0; s < 600; ++s)
      {
        fluid.engine->step();
        if (s >= 200)
          sum += body.force()[0];
      }
    return sum / 400;
  };
  const double slow = drag(0.5), fast = drag(1.5);
  std::cout << "drag force at v = 0.5: " << slow << ", at v = 1.5: " << fast << "\n";
  EXPECT_LT(slow, 0.0);
  EXPECT_LT(fast, 1.5 * slow); // more negative: at least proportionally larger
}

TEST(Engine, PrescribedMotionLaws)
{
  const auto path = PrescribedMotion::path(
      {0.0, 1.0, 3.0},
      {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 2, 0)});
  EXPECT_NEAR(path.displacement(0.5)[0], 0.5, 1e-14);
  EXPECT_NEAR(path.displacement(2.0)[1], 1.0, 1e-14);
  EXPECT_NEAR(path.velocity(2.0)[1], 1.0, 1e-14);
  EXPECT_NEAR(path.displacement(10.0)[1], 2.0, 1e-14);
  const auto sine = PrescribedMotion::sinusoid({0, 0, 2.0}, 0.25);
  EXPECT_NEAR(sine.displacement(1.0)[2], 2.0, 1e-14);
  EXPECT_NEAR(sine.velocity(0.0)[2], 2.0 * 2 * M_PI * 0.25, 1e-14);
  EXPECT_THROW(
      PrescribedMotion::path({1.0, 1.0}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}),
      std::invalid_argument);
}

TEST(ExternalField, ForceIsMinusGradientAndRespectsRegion)
{
  const Region region = Region::sphere({0, 0, 0}, 5.0);
  for (const auto shape : {ExternalField::Shape::uniform,
                           ExternalField::Shape::to_point,
                           ExternalField::Shape::to_axis})
    {
      const ExternalField field(
          {true}, region, shape, Eigen::Vector3d(0.3, -0.2, 0.7), Eigen::Vector3d(0, 1, 1), 2.5);
      const Eigen::Vector3d r(1.1, -0.7, 2.3);
      Eigen::Vector3d       f, tmp;
      field.force_at(r, f);
      const double h = 1e-6;
      for (int d = 0; d < 3; ++d)
        {
          Eigen::Vector3d up = r, down = r;
          up[d] += h;
          down[d] -= h;
          const double fd = -(field.force_at(up, tmp) - field.force_at(down, tmp)) / (2 * h);
          EXPECT_NEAR(f[d], fd, 1e-6 * std::max(1.0, std::abs(fd)));
        }
      EXPECT_EQ(field.force_at(Eigen::Vector3d(6, 0, 0), tmp), 0.0);
      EXPECT_EQ(tmp.norm(), 0.0);
    }
}

TEST(ExternalField, UniformFieldAcceleratesFluid)
{
  Fluid fluid(6.0, 3.0, 25.0, 4.5, 0.01, 8);
  fluid.engine->add_force_term(std::make_unique<ExternalField>(std::vector<bool>{true},
                                                               Region::everywhere(),
                                                               ExternalField::Shape::uniform,
                                                               Eigen::Vector3d(0.1, 0, 0),
                                                               Eigen::Vector3d::Zero(),
                                                               0.0));
  fluid.engine->setup();
  EXPECT_FALSE(fluid.engine->momentum_conserved());
  for (int s = 0; s < 100; ++s)
    fluid.engine->step();
  double px = 0;
  for (const double v : fluid.system.vx)
    px += v;
  // Momentum gained = N F t exactly (pair forces cancel to the bit).
  EXPECT_NEAR(px / fluid.system.size(), 0.1 * 100 * 0.01, 1e-9);
}
