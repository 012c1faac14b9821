// PlateauWatch (cases/common/plateau_criterion.h): when a phase counts as settled. A small fluid is
// the engine; the check is a scripted sequence of pass/fail, so the step at which the watch asks
// for the stop is known exactly.

#include "cases/common/errors.h"
#include "cases/common/plateau_criterion.h"
#include "particles/builders/fluid_fill.h"
#include "particles/engine.h"
#include "particles/forces/pair_dpd.h"

#include <deal.II/base/parameter_handler.h>

#include <gtest/gtest.h>

#include <vector>

using namespace cellmech;
using namespace cellmech::particles;

namespace
{
  struct SmallFluid
  {
    ParticleSystem          system;
    std::unique_ptr<Engine> engine;

    SmallFluid()
        : system([] {
          SpeciesTable s;
          s.add("fluid", 1.0);
          return s;
        }())
    {
      const Box box({{3, 3, 3}}, {{true, true, true}});
      fill_block(system, 0, Eigen::Vector3d::Zero(), Eigen::Vector3d(3, 3, 3), 3.0, 1.0, 7);
      Engine::Parameters p;
      p.time_step = 0.01;
      engine      = std::make_unique<Engine>(system, box, p);
      engine->add_force_term(
          std::make_unique<PairDpd>(1.0, 1, std::vector<DpdCoefficients>{{25, 4.5, 1.0}}));
    }
  };
} // namespace

TEST(PlateauWatch, StopsAfterConsecutivePassesPastTheMinimumWhenReady)
{
  // Checks every 10 steps: fail, pass, pass, fail, pass, pass, pass, ... Three passes in a row
  // first hold at the check of step 70; Min steps 40 is already past; ready from step 50 on.
  SmallFluid                 f;
  PlateauCriterion           c{40, 1000, 10, 3};
  std::vector<bool>          script = {false, true, true, false, true, true, true, true, true};
  std::vector<std::uint64_t> checked;
  PlateauWatch::Hooks        hooks;
  unsigned int               k = 0;
  hooks.observables            = true;
  hooks.check                  = [&](PluginContext &ctx) {
    EXPECT_NE(ctx.observables, nullptr);
    checked.push_back(ctx.step);
    return script.at(k++);
  };
  bool started = false;
  hooks.start  = [&](PluginContext &ctx) { started = ctx.observables != nullptr; };
  hooks.ready  = [&] { return f.system.step >= 50; };
  auto *watch  = f.engine->attach(std::make_unique<PlateauWatch>(c, hooks));
  f.engine->setup();
  EXPECT_TRUE(started) << "the start hook needs the set-up's observables";
  const auto r = f.engine->run(c.max_steps);
  EXPECT_TRUE(watch->reached());
  EXPECT_EQ(r.steps, 70u);
  EXPECT_EQ(checked, (std::vector<std::uint64_t>{10, 20, 30, 40, 50, 60, 70}));
  ASSERT_TRUE(r.stop_reason.has_value());
  EXPECT_EQ(*r.stop_reason, "plateau: plateau reached after 70 steps");
}

TEST(PlateauWatch, ChecksAtMaxStepsAfterAShortLastIntervalAndSamplesInBetween)
{
  // Max steps 25 with checks every 10: checks at 10, 20 and 25; samples every 5 steps of an
  // interval (5, 10, 15, 20, 25). Never settles (the check always fails).
  SmallFluid                 f;
  PlateauCriterion           c{0, 25, 10, 1};
  std::vector<std::uint64_t> checked, sampled;
  PlateauWatch::Hooks        hooks;
  hooks.check = [&](PluginContext &ctx) {
    EXPECT_EQ(ctx.observables, nullptr);
    checked.push_back(ctx.step);
    return false;
  };
  hooks.sample       = [&](PluginContext &ctx) { sampled.push_back(ctx.step); };
  hooks.sample_every = 5;
  auto *watch        = f.engine->attach(std::make_unique<PlateauWatch>(c, hooks));
  f.engine->setup();
  const auto r = f.engine->run(c.max_steps);
  EXPECT_FALSE(watch->reached());
  EXPECT_FALSE(r.stop_reason.has_value());
  EXPECT_EQ(r.steps, 25u);
  EXPECT_EQ(checked, (std::vector<std::uint64_t>{10, 20, 25}));
  EXPECT_EQ(sampled, (std::vector<std::uint64_t>{5, 10, 15, 20, 25}));
}

TEST(PlateauCriterion, DeclaresParsesAndRejectsMaxBelowMin)
{
  dealii::ParameterHandler prm;
  prm.enter_subsection("Relaxation");
  PlateauCriterion{2000, 20000, 500, 3}.declare_parameters(prm);
  prm.leave_subsection();
  prm.parse_input_from_string("subsection Relaxation\n  set Max steps = 100\n  set Min steps = "
                              "200\nend\n");
  PlateauCriterion c;
  prm.enter_subsection("Relaxation");
  try
    {
      c.parse_parameters(prm, "Relaxation");
      FAIL() << "Max steps below Min steps was accepted";
    }
  catch (const InputError &e)
    {
      EXPECT_EQ(std::string(e.what()),
                "Relaxation/Max steps: must be at least Relaxation/Min steps");
    }
  prm.set("Max steps", "300");
  c.parse_parameters(prm, "Relaxation");
  prm.leave_subsection();
  EXPECT_EQ(c.min_steps, 200u);
  EXPECT_EQ(c.max_steps, 300u);
  EXPECT_EQ(c.check_interval, 500u);
  EXPECT_EQ(c.consecutive_checks, 3u);
}
