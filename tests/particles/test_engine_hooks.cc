// The engine's support for stateful bonded terms and between-step hooks: id-based topologies that
// survive particle reordering, term and hook state in checkpoints (restart stays bit-identical),
// and an instability raised inside a term stopping the run with step, time and the last good state.

#include "fluid_fixture.h"

#include "particles/core/random.h"
#include "particles/core/topology.h"
#include "particles/io/hdf5_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

using namespace cellmech::particles;
using namespace cellmech::particles::testing;

namespace
{
  /// Harmonic bonds k (r - r0)^2 / 2 between listed particles; throws on a bond longer than
  /// `limit`.
  class TestBonds : public ForceTerm
  {
  public:
    TestBonds(double k, double r0, double limit)
        : k(k)
        , r0(r0)
        , limit(limit)
    {
    }
    std::string
    name() const override
    {
      return "test bonds";
    }
    void
    on_reorder(const ParticleSystem &system) override
    {
      bonds.refresh(system);
    }
    void
    compute(const ForceContext &c, ForceBuffer &forces) override
    {
      for (std::size_t b = 0; b < bonds.size(); ++b)
        {
          const auto [i, j] = bonds.indices(b);
          double dx = c.system.x[j] - c.system.x[i], dy = c.system.y[j] - c.system.y[i],
                 dz = c.system.z[j] - c.system.z[i], dvx = 0;
          c.box.minimum_image(dx, dy, dz, dvx, c.time);
          const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
          if (r > limit)
            throw InstabilityError("bond " + std::to_string(bonds.ids(b)[0]) + "-" +
                                   std::to_string(bonds.ids(b)[1]) + " over-stretched");
          const double f = -k * (r - r0) / r;
          forces.add(j, f * dx, f * dy, f * dz);
          forces.add(i, -f * dx, -f * dy, -f * dz);
        }
    }
    void
    write_state(io::Hdf5File &file, const std::string &group) const override
    {
      bonds.write(file, group + "bonds");
    }
    void
    read_state(const io::Hdf5File &file, const std::string &group) override
    {
      bonds.read(file, group + "bonds");
    }

    Topology<2> bonds;

  private:
    double k, r0, limit;
  };

  /// Every step, each bond breaks with probability p (counter-based draw keyed on the bond's
  /// ids); counts the breaks.
  class RandomBreaker : public EnginePlugin
  {
  public:
    RandomBreaker(TestBonds &bonds, double p)
        : term(bonds)
        , probability(p)
    {
    }
    std::string
    name() const override
    {
      return "random breaker";
    }
    void
    end_of_step(PluginContext &c) override
    {
      const auto key = stream_key(c.seed, c.step, RandomStream::user);
      breaks += term.bonds.keep_if([&](std::size_t b) {
        const auto &ids = term.bonds.ids(b);
        return uniform_01(pair_random_bits(key, ids[0], ids[1])) >= probability;
      });
    }
    void
    write_state(io::Hdf5File &file, const std::string &group) const override
    {
      file.write(group + "breaks", std::vector<std::uint32_t>{breaks});
    }
    void
    read_state(const io::Hdf5File &file, const std::string &group) override
    {
      breaks = file.read<std::uint32_t>(group + "breaks").at(0);
    }

    std::uint32_t breaks = 0;

  private:
    TestBonds &term;
    double     probability;
  };

  struct BondedFluid
  {
    Fluid          fluid;
    TestBonds     *bonds   = nullptr;
    RandomBreaker *breaker = nullptr;

    explicit BondedFluid(double limit = 10.0)
        : fluid(6.0, 3.0, 25.0, 4.5, 0.01, 5)
    {
      auto term = std::make_unique<TestBonds>(50.0, 0.5, limit);
      // Chain consecutive ids: after the cell sort they are scattered in memory.
      auto &system = fluid.system;
      for (std::uint32_t id = 0; id + 1 < 200; id += 2)
        {
          term->bonds.add({id, id + 1});
          const auto i = system.index(id), j = system.index(id + 1);
          system.x[j] = std::fmod(system.x[i] + 0.5, 6.0);
          system.y[j] = system.y[i], system.z[j] = system.z[i];
        }
      bonds     = term.get();
      auto hook = std::make_unique<RandomBreaker>(*term, 2e-3);
      breaker   = hook.get();
      fluid.engine->add_force_term(std::move(term));
      fluid.engine->add_plugin(std::move(hook));
      fluid.engine->setup();
    }
  };
} // namespace

TEST(EngineHooks, TopologyIndicesFollowTheReorder)
{
  BondedFluid b;
  for (int s = 0; s < 300; ++s)
    b.fluid.engine->step();
  const auto &system = b.fluid.system;
  for (std::size_t k = 0; k < b.bonds->bonds.size(); ++k)
    for (int c = 0; c < 2; ++c)
      EXPECT_EQ(system.id[b.bonds->bonds.indices(k)[c]], b.bonds->bonds.ids(k)[c]);
}

TEST(EngineHooks, HookAndTermStateSurviveRestartBitIdentically)
{
  namespace fs              = std::filesystem;
  const fs::path checkpoint = fs::temp_directory_path() / "cellmech_hooks_restart.h5";
  BondedFluid    continuous;
  for (int s = 0; s < 200; ++s)
    continuous.fluid.engine->step();
  continuous.fluid.engine->write_checkpoint(checkpoint);
  const auto bonds_at_checkpoint = continuous.bonds->bonds.size();
  for (int s = 0; s < 200; ++s)
    continuous.fluid.engine->step();
  ASSERT_GT(continuous.breaker->breaks, 0u);
  ASSERT_LT(continuous.bonds->bonds.size(), bonds_at_checkpoint);

  BondedFluid restarted;
  restarted.fluid.engine->read_checkpoint(checkpoint);
  EXPECT_EQ(restarted.bonds->bonds.size(), bonds_at_checkpoint);
  for (int s = 0; s < 200; ++s)
    restarted.fluid.engine->step();
  EXPECT_EQ(restarted.breaker->breaks, continuous.breaker->breaks);
  EXPECT_EQ(restarted.bonds->bonds.all_ids(), continuous.bonds->bonds.all_ids());
  EXPECT_TRUE(by_id(restarted.fluid.system, restarted.fluid.system.x) ==
              by_id(continuous.fluid.system, continuous.fluid.system.x));
  fs::remove(checkpoint);
}

TEST(EngineHooks, InstabilityInsideATermNamesStepAndSavesLastGoodState)
{
  namespace fs        = std::filesystem;
  const fs::path last = fs::temp_directory_path() / "cellmech_hooks_last_good.h5";
  fs::remove(last);
  BondedFluid b(1.2); // bonds of rest length 0.5 in a fluid at kBT = 1 soon exceed 1.2
  b.fluid.engine->set_failure_state_path(last);
  try
    {
      for (int s = 0; s < 5000; ++s)
        b.fluid.engine->step();
      FAIL() << "no over-stretched bond detected";
    }
  catch (const InstabilityError &e)
    {
      const std::string what = e.what();
      EXPECT_NE(what.find("over-stretched"), std::string::npos) << what;
      EXPECT_NE(what.find("at step"), std::string::npos) << what;
      EXPECT_NE(what.find("saved to"), std::string::npos) << what;
    }
  ASSERT_TRUE(fs::exists(last));
  io::Hdf5File h5(last, io::Hdf5File::Mode::read);
  EXPECT_TRUE(h5.has("terms/1_test_bonds/bonds"));
  fs::remove(last);
}
