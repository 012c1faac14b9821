// The engine's plugin points (particles/plugins/engine_plugin.h) and the per-particle external
// force term a coupling sets from outside (particles/forces/external_particle_forces.h): each
// call point sees the state it should, a stop request ends Engine::run with its reason and the
// state saved, and the external forces pass the force-style checks (forces, energy and virial
// against closed forms, F = -grad U through a tether plugin, restart continues bit for bit).

#include "fluid_fixture.h"

#include "particles/forces/external_particle_forces.h"
#include "particles/plugins/rigid_body_force_sampler.h"
#include "particles/plugins/step_callback.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

using namespace cellmech::particles;
using namespace cellmech::particles::testing;

namespace
{
  /// A constant force on one particle; counts its evaluations.
  class ConstantForce : public ForceTerm
  {
  public:
    explicit ConstantForce(std::uint32_t particle_id)
        : id(particle_id)
    {
    }
    std::string
    name() const override
    {
      return "constant force";
    }
    void
    compute(const ForceContext &c, ForceBuffer &forces) override
    {
      forces.add(c.system.index(id), 1.5, 0, 0);
      ++evaluations;
    }
    std::uint32_t id;
    int           evaluations = 0;
  };

  /// Records what it sees at each call point; adds a force on particle 1 after the forces.
  class Probe : public EnginePlugin
  {
  public:
    explicit Probe(const ConstantForce &term)
        : term(term)
    {
    }
    std::string
    name() const override
    {
      return "probe";
    }
    void
    before_forces(PluginContext &c) override
    {
      // The term has not run for this evaluation yet.
      before_ok          = before_ok && term.evaluations == evaluations_seen;
      before_positions_x = c.system.x[c.system.index(0)];
      ++before_calls;
    }
    void
    after_forces(PluginContext &c, ForceBuffer &forces) override
    {
      after_ok = after_ok && term.evaluations == evaluations_seen + 1 &&
                 forces.x(c.system.index(0)) == 1.5 && forces.y(c.system.index(1)) == 0;
      evaluations_seen = term.evaluations;
      forces.add(c.system.index(1), 0, -2.0, 0);
      ++after_calls;
    }
    void
    end_of_step(PluginContext &c) override
    {
      end_ok = end_ok && c.step == static_cast<std::uint64_t>(end_calls + 1) &&
               c.system.force.y(c.system.index(1)) == -2.0;
      ++end_calls;
    }

    const ConstantForce &term;
    int                  evaluations_seen = 0;
    int                  before_calls = 0, after_calls = 0, end_calls = 0;
    bool                 before_ok = true, after_ok = true, end_ok = true;
    double               before_positions_x = 0;
  };

  /// Two particles in an open box, no pair term.
  struct TwoParticles
  {
    ParticleSystem          system;
    std::unique_ptr<Engine> engine;

    TwoParticles()
        : system(Fluid::make_species())
    {
      system.add_particle(0, 1.0, 1.0, 1.0);
      system.add_particle(0, 3.0, 1.0, 1.0);
      Engine::Parameters p;
      p.time_step = 0.01;
      engine      = std::make_unique<Engine>(system, Box({{5, 5, 5}}, {{false, false, false}}), p);
    }
  };
} // namespace

TEST(EnginePlugins, EachCallPointSeesTheStateItShould)
{
  TwoParticles t;
  auto         term  = std::make_unique<ConstantForce>(0);
  auto         probe = std::make_unique<Probe>(*term);
  Probe       *seen  = probe.get();
  t.engine->add_force_term(std::move(term));
  t.engine->add_plugin(std::move(probe));
  t.engine->setup(); // one evaluation: before and after forces, no end of step
  EXPECT_EQ(seen->before_calls, 1);
  EXPECT_EQ(seen->after_calls, 1);
  EXPECT_EQ(seen->end_calls, 0);
  for (int s = 0; s < 5; ++s)
    t.engine->step();
  EXPECT_EQ(seen->before_calls, 6);
  EXPECT_EQ(seen->after_calls, 6);
  EXPECT_EQ(seen->end_calls, 5);
  EXPECT_TRUE(seen->before_ok) << "before_forces ran after the force terms";
  EXPECT_TRUE(seen->after_ok) << "after_forces did not see the terms' forces alone";
  EXPECT_TRUE(seen->end_ok) << "end_of_step did not see the step or the added force";
  // The added force moved particle 1: a(t) = -2 for 5 steps of 0.01 from rest.
  const auto i1 = t.system.index(1);
  EXPECT_NEAR(t.system.vy[i1], -2.0 * 0.05, 1e-12);
  // before_forces sees the step's final positions: particle 0 accelerates at 1.5 from rest.
  EXPECT_EQ(seen->before_positions_x, t.system.x[t.system.index(0)]);
  // observe_now evaluates the same forces, the plugin's included.
  const auto  fy_step = t.system.force.fy;
  Observables obs;
  t.engine->observe_now(obs);
  EXPECT_TRUE(t.system.force.fy == fy_step);
  EXPECT_EQ(seen->end_calls, 5);
}

namespace
{
  class StopAtStep : public EnginePlugin
  {
  public:
    explicit StopAtStep(std::uint64_t step)
        : at(step)
    {
    }
    std::string
    name() const override
    {
      return "stopper";
    }
    void
    end_of_step(PluginContext &c) override
    {
      last_step = c.step;
    }
    std::optional<std::string>
    stop_request() const override
    {
      if (last_step >= at)
        return "criterion met at step " + std::to_string(last_step);
      return std::nullopt;
    }
    std::uint64_t at, last_step = 0;
  };
} // namespace

TEST(EnginePlugins, StopRequestEndsTheRunWithItsReasonAndSavesTheState)
{
  namespace fs    = std::filesystem;
  const auto file = fs::temp_directory_path() / "cellmech_stop_state.h5";
  fs::remove(file);
  Fluid fluid(4.0, 3.0, 25.0, 4.5, 0.01, 3);
  fluid.engine->add_plugin(std::make_unique<StopAtStep>(7));
  fluid.engine->setup();
  fluid.engine->set_stop_state_path(file);
  int        sampled = 0;
  const auto r       = fluid.engine->run(100, [&](Engine &) { ++sampled; });
  EXPECT_EQ(r.steps, 7u);
  EXPECT_EQ(sampled, 7);
  ASSERT_TRUE(r.stop_reason.has_value());
  EXPECT_EQ(*r.stop_reason, "stopper: criterion met at step 7");
  EXPECT_EQ(fluid.system.step, 7u);
  ASSERT_TRUE(fs::exists(file));
  // The saved state is the state at the stop.
  Fluid restored(4.0, 3.0, 25.0, 4.5, 0.01, 3);
  restored.engine->read_checkpoint(file);
  EXPECT_EQ(restored.system.step, 7u);
  EXPECT_TRUE(by_id(restored.system, restored.system.x) == by_id(fluid.system, fluid.system.x));
  // A further run polls the requests first: one that still holds ends it at once.
  EXPECT_EQ(fluid.engine->run(10).steps, 0u);
  EXPECT_TRUE(fluid.engine->stop_requested().has_value());
  fs::remove(file);
}

TEST(EnginePlugins, ObservablesOnTheStepsAPluginAsksForAreThoseOfThatStep)
{
  // One run hands the observables to a plugin every 3 steps; a twin run passes its own to
  // Engine::step on the same steps. Same energies and virials, same trajectory as a run that
  // never observes.
  Fluid with_plugin(4.0, 3.0, 25.0, 4.5, 0.01, 5), by_hand(4.0, 3.0, 25.0, 4.5, 0.01, 5),
      plain(4.0, 3.0, 25.0, 4.5, 0.01, 5);
  std::vector<double> plugin_energy, plugin_pressure, hand_energy, hand_pressure;
  with_plugin.engine->add_plugin(
      std::make_unique<StepCallback>("sampler", 3, [&](PluginContext &c, unsigned long long steps) {
        EXPECT_EQ(c.observables != nullptr, steps % 3 == 0);
        if (c.observables)
          {
            plugin_energy.push_back(c.observables->total.potential.energy);
            plugin_pressure.push_back(c.observables->total.potential.conservative[0]);
          }
      }));
  with_plugin.engine->setup();
  by_hand.engine->setup();
  plain.engine->setup();
  with_plugin.engine->run(12);
  for (int s = 1; s <= 12; ++s)
    {
      Observables obs;
      by_hand.engine->step(s % 3 == 0 ? &obs : nullptr);
      if (s % 3 == 0)
        {
          hand_energy.push_back(obs.total.potential.energy);
          hand_pressure.push_back(obs.total.potential.conservative[0]);
        }
      plain.engine->step();
    }
  ASSERT_EQ(plugin_energy.size(), 4u);
  EXPECT_TRUE(plugin_energy == hand_energy);
  EXPECT_TRUE(plugin_pressure == hand_pressure);
  EXPECT_TRUE(by_id(with_plugin.system, with_plugin.system.x) ==
              by_id(plain.system, plain.system.x));
  EXPECT_TRUE(by_id(with_plugin.system, with_plugin.system.vx) ==
              by_id(plain.system, plain.system.vx));
}

TEST(EnginePlugins, ForceTermAddedMidRunJoinsAsASecondSetupWouldHave)
{
  // Adding a term after setup() prepares the engine again (forces of the current state with the
  // term); the trajectory equals the old protocol: add the term, call setup() again.
  Fluid joined(4.0, 3.0, 25.0, 4.5, 0.01, 9), reset(4.0, 3.0, 25.0, 4.5, 0.01, 9);
  joined.engine->setup();
  reset.engine->setup();
  joined.engine->run(5);
  reset.engine->run(5);
  joined.engine->add_force_term(std::make_unique<ConstantForce>(3));
  reset.engine->add_force_term(std::make_unique<ConstantForce>(3));
  reset.engine->setup();
  EXPECT_TRUE(by_id(joined.system, joined.system.force.fx) ==
              by_id(reset.system, reset.system.force.fx));
  joined.engine->run(10);
  reset.engine->run(10);
  EXPECT_TRUE(by_id(joined.system, joined.system.x) == by_id(reset.system, reset.system.x));
  EXPECT_TRUE(by_id(joined.system, joined.system.vx) == by_id(reset.system, reset.system.vx));
}

TEST(EnginePlugins, RigidBodyForceSamplerAveragesTheLoadAndSkipsAStoppedStep)
{
  // Particle 0 is a frozen body loaded by a constant force 1.5 along x; a stopper ends the run at
  // step 7, before the sampler in the plugin order: samples at steps 2, 4, 6 only.
  TwoParticles t;
  t.engine->add_force_term(std::make_unique<ConstantForce>(0));
  t.engine->add_rigid_body(
      RigidBody("wall", {0}, t.system, PrescribedMotion::fixed(), Eigen::Vector3d(1.0, 1.0, 1.0)));
  t.engine->add_plugin(std::make_unique<StopAtStep>(7));
  std::vector<double>        means;
  std::vector<std::uint64_t> at;
  auto                      *sampler = t.engine->attach(std::make_unique<RigidBodyForceSampler>(
      std::vector<std::string>{"wall"},
      2,
      [&](PluginContext &c, const std::vector<Eigen::Vector3d> &mean) {
        means.push_back(mean[0].x());
        at.push_back(c.step);
      }));
  t.engine->setup();
  const auto r = t.engine->run(20);
  EXPECT_EQ(r.steps, 7u);
  EXPECT_EQ(at, (std::vector<std::uint64_t>{2, 4, 6}));
  for (const double m : means)
    EXPECT_EQ(m, 1.5);
  t.engine->remove_plugin(sampler);
  EXPECT_EQ(t.engine->plugins().size(), 1u);
  EXPECT_THROW(t.engine->remove_plugin(sampler), std::invalid_argument);
}

namespace
{
  /// Springs k |x - x0|^2 / 2 tying chosen particles to anchors, applied through
  /// ExternalParticleForces before every force evaluation: the pattern of a coupling's tether.
  class Tether : public EnginePlugin
  {
  public:
    Tether(ExternalParticleForces &term, std::vector<std::uint32_t> ids, double k)
        : term(term)
        , ids(std::move(ids))
        , k(k)
    {
    }
    std::string
    name() const override
    {
      return "tether";
    }
    void
    setup(PluginContext &c) override
    {
      if (anchors.empty())
        for (const auto id : ids)
          {
            const auto i = c.system.index(id);
            anchors.push_back({c.system.x[i] + 0.1, c.system.y[i] - 0.05, c.system.z[i]});
          }
    }
    void
    before_forces(PluginContext &c) override
    {
      if (anchors.empty())
        setup(c);
      std::vector<double> f, e;
      for (std::size_t k = 0; k < ids.size(); ++k)
        {
          const auto   i    = c.system.index(ids[k]);
          const double d[3] = {c.system.x[i] - anchors[k][0],
                               c.system.y[i] - anchors[k][1],
                               c.system.z[i] - anchors[k][2]};
          double       d2   = 0;
          for (int a = 0; a < 3; ++a)
            f.push_back(-this->k * d[a]), d2 += d[a] * d[a];
          e.push_back(0.5 * this->k * d2);
        }
      term.set(ids, f, e);
    }

    ExternalParticleForces            &term;
    std::vector<std::uint32_t>         ids;
    double                             k;
    std::vector<std::array<double, 3>> anchors;
  };
} // namespace

TEST(ExternalParticleForces, ForcesEnergyAndVirialAsSet)
{
  TwoParticles t;
  auto         term = std::make_unique<ExternalParticleForces>();
  auto        *ext  = term.get();
  t.engine->add_force_term(std::move(term));
  t.engine->setup();
  EXPECT_FALSE(t.engine->momentum_conserved());
  ext->set({1, 0}, {0.5, -1.0, 2.0, 3.0, 0.0, -0.25}, {1.25, 0.75});
  Observables obs;
  t.engine->observe_now(obs);
  const auto i0 = t.system.index(0), i1 = t.system.index(1);
  EXPECT_DOUBLE_EQ(t.system.force.x(i1), 0.5);
  EXPECT_DOUBLE_EQ(t.system.force.y(i1), -1.0);
  EXPECT_DOUBLE_EQ(t.system.force.z(i1), 2.0);
  EXPECT_DOUBLE_EQ(t.system.force.x(i0), 3.0);
  EXPECT_DOUBLE_EQ(t.system.force.z(i0), -0.25);
  EXPECT_DOUBLE_EQ(obs.term_energy.at("external particle forces"), 2.0);
  // W_ab = sum x_a F_b: particle 1 at (3, 1, 1), particle 0 at (1, 1, 1).
  const auto &w = obs.total.potential.conservative;
  EXPECT_DOUBLE_EQ(w[0], 3 * 0.5 + 1 * 3.0);   // xx
  EXPECT_DOUBLE_EQ(w[1], 1 * -1.0 + 1 * 0.0);  // yy
  EXPECT_DOUBLE_EQ(w[2], 1 * 2.0 + 1 * -0.25); // zz
  EXPECT_DOUBLE_EQ(w[3], 3 * -1.0 + 1 * 0.0);  // xy
  EXPECT_DOUBLE_EQ(w[4], 3 * 2.0 + 1 * -0.25); // xz
  EXPECT_DOUBLE_EQ(w[5], 1 * 2.0 + 1 * -0.25); // yz
  EXPECT_THROW(ext->set({0, 1}, {1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(ext->set({0, 0}, {1, 2, 3, 4, 5, 6}), std::invalid_argument);
  EXPECT_THROW(ext->set({0}, {1, 2, 3}, {1, 2}), std::invalid_argument);
  ext->set({7}, {1, 2, 3});
  EXPECT_THROW(t.engine->observe_now(obs), std::invalid_argument);
  ext->clear();
  t.engine->observe_now(obs);
  EXPECT_EQ(t.system.force.x(i0), 0.0);
}

TEST(ExternalParticleForces, TetherForceIsMinusGradientOfItsEnergy)
{
  Fluid fluid(4.0, 3.0, 25.0, 4.5, 0.01, 4);
  auto  term = std::make_unique<ExternalParticleForces>("tether forces");
  auto *ext  = term.get();
  fluid.engine->add_force_term(std::move(term));
  fluid.engine->add_plugin(std::make_unique<Tether>(*ext, std::vector<std::uint32_t>{3, 11}, 40.0));
  fluid.engine->setup();
  auto energy = [&] {
    Observables obs;
    fluid.engine->observe_now(obs);
    return obs.term_energy.at("tether forces");
  };
  const auto   i  = fluid.system.index(11);
  const double h  = 1e-5;
  const double x0 = fluid.system.x[i];
  energy();
  const double f_x = -40.0 * (x0 - (x0 + 0.1)); // the closed form at the anchor's offset
  EXPECT_NEAR(ext->forces()[3], f_x, 1e-12);
  fluid.system.x[i] = x0 + h;
  const double up   = energy();
  fluid.system.x[i] = x0 - h;
  const double down = energy();
  fluid.system.x[i] = x0;
  EXPECT_NEAR(-(up - down) / (2 * h), f_x, 1e-6);
}

TEST(ExternalParticleForces, RestartContinuesBitForBit)
{
  namespace fs    = std::filesystem;
  const auto file = fs::temp_directory_path() / "cellmech_external_forces.h5";
  auto       make = [](Fluid &fluid) {
    auto  term = std::make_unique<ExternalParticleForces>();
    auto *ext  = term.get();
    fluid.engine->add_force_term(std::move(term));
    fluid.engine->setup();
    return ext;
  };
  Fluid a(4.0, 3.0, 25.0, 4.5, 0.01, 6);
  auto *ext = make(a);
  ext->set({2, 5, 9}, {1, 0, 0, 0, -1, 0, 0.5, 0.5, 0.5}, {0.1, 0.2, 0.3});
  a.engine->run(10);
  a.engine->write_checkpoint(file);
  a.engine->run(10);

  Fluid b(4.0, 3.0, 25.0, 4.5, 0.01, 6);
  auto *restored = make(b);
  b.engine->read_checkpoint(file);
  EXPECT_TRUE(restored->ids() == ext->ids());
  EXPECT_TRUE(restored->forces() == ext->forces());
  b.engine->run(10);
  EXPECT_TRUE(by_id(b.system, b.system.x) == by_id(a.system, a.system.x));
  EXPECT_TRUE(by_id(b.system, b.system.vx) == by_id(a.system, a.system.vx));
  fs::remove(file);
}
