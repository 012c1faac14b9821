// The holding pipette's suction (particles/forces/suction_force): dP pi R^2 in all, shared equally
// by the chosen particles in the bore region, along the axis; nothing on other species or outside,
// and the total stays the same whatever number of particles is inside.

#include "particles/engine.h"
#include "particles/forces/suction_force.h"

#include <gtest/gtest.h>

#include <memory>

using namespace cellmech::particles;

namespace
{
  struct BoreScene
  {
    ParticleSystem          system;
    std::unique_ptr<Engine> engine;
    SuctionForce           *suction = nullptr;

    /// Bore along +y from the mouth (5, 2, 5), radius 1, length 3, reach 0.5; total force 12.
    explicit BoreScene(const std::vector<std::pair<std::uint8_t, Eigen::Vector3d>> &particles)
        : system(species())
    {
      for (const auto &[s, x] : particles)
        system.add_particle(s, x[0], x[1], x[2]);
      Engine::Parameters p;
      p.time_step = 1e-3;
      engine    = std::make_unique<Engine>(system, Box({{10, 10, 10}}, {{false, false, false}}), p);
      auto term = std::make_unique<SuctionForce>(std::vector<bool>{true, false},
                                                 Eigen::Vector3d(5, 2, 5),
                                                 Eigen::Vector3d(0, 2, 0), // normalised inside
                                                 1.0,
                                                 3.0,
                                                 0.5,
                                                 12.0);
      suction   = term.get();
      engine->add_force_term(std::move(term));
      engine->setup();
    }
    static SpeciesTable
    species()
    {
      SpeciesTable s;
      s.add("membrane", 1.0);
      s.add("other", 1.0);
      return s;
    }
    Eigen::Vector3d
    force_on(std::uint32_t id) const
    {
      const auto i = system.index(id);
      return {from_fixed_point(system.force.fx[i]),
              from_fixed_point(system.force.fy[i]),
              from_fixed_point(system.force.fz[i])};
    }
  };
} // namespace

TEST(SuctionForce, SharesTheTotalAmongTheParticlesInTheBore)
{
  BoreScene scene({{0, {5, 3, 5}},     // in the bore
                   {0, {5.5, 4.5, 5}}, // in the bore, off axis
                   {0, {5, 1.7, 5.2}}, // in front of the mouth, within reach
                   {0, {5, 1.2, 5}},   // in front, beyond reach
                   {0, {6.5, 3, 5}},   // beside the bore (r = 1.5 > 1)
                   {0, {5, 5.5, 5}},   // behind the bore's end
                   {1, {5, 3.5, 5}}}); // in the bore, not a membrane particle
  EXPECT_EQ(scene.suction->particles_pulled(), 3u);
  EXPECT_DOUBLE_EQ(scene.suction->force_per_particle(), 4.0);
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (std::uint32_t id = 0; id < 7; ++id)
    {
      const Eigen::Vector3d f = scene.force_on(id);
      total += f;
      if (id < 3)
        EXPECT_NEAR((f - Eigen::Vector3d(0, 4, 0)).norm(), 0.0, 1e-9) << "particle " << id;
      else
        EXPECT_EQ(f.norm(), 0.0) << "particle " << id;
    }
  EXPECT_NEAR((total - Eigen::Vector3d(0, 12, 0)).norm(), 0.0, 1e-9);
}

TEST(SuctionForce, TheTotalDoesNotGrowWithTheAspiratedTongue)
{
  // A force dP a_p on each particle would double with twice the particles; the share halves.
  std::vector<std::pair<std::uint8_t, Eigen::Vector3d>> few, many;
  for (int k = 0; k < 4; ++k)
    few.push_back({0, Eigen::Vector3d(5, 2.2 + 0.3 * k, 5)});
  many = few;
  for (int k = 0; k < 4; ++k)
    many.push_back({0, Eigen::Vector3d(5.3, 3.5 + 0.3 * k, 5)});
  BoreScene a(few), b(many);
  EXPECT_EQ(a.suction->particles_pulled(), 4u);
  EXPECT_EQ(b.suction->particles_pulled(), 8u);
  EXPECT_DOUBLE_EQ(a.suction->force_per_particle(), 3.0);
  EXPECT_DOUBLE_EQ(b.suction->force_per_particle(), 1.5);
  double sum_b = 0;
  for (std::uint32_t id = 0; id < 8; ++id)
    sum_b += b.force_on(id)[1];
  EXPECT_NEAR(sum_b, 12.0, 1e-9);
}

TEST(SuctionForce, NothingInsideNothingPulledAndBadBoresAreErrors)
{
  BoreScene scene({{0, {1, 1, 1}}});
  EXPECT_EQ(scene.suction->particles_pulled(), 0u);
  EXPECT_EQ(scene.force_on(0).norm(), 0.0);
  EXPECT_THROW(SuctionForce({true}, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1, 1, 0, 1),
               std::invalid_argument);
  EXPECT_THROW(SuctionForce({true}, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), 0, 1, 0, 1),
               std::invalid_argument);
}
