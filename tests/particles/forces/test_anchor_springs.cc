// The adhesion springs (particles/forces/anchor_springs): U = k/2 |x - a|^2 per tied particle,
// F = -grad U by central differences, the virial x F, the reaction on the anchors equal to minus
// the forces, a checkpoint that keeps the anchors, a particle that crossed a periodic boundary
// tied to its own anchor, and bad input refused.

#include "particles/forces/anchor_springs.h"

#include "../membrane/membrane_fixture.h"

#include <gtest/gtest.h>

#include <filesystem>

using namespace cellmech::particles;
using cellmech::particles::testing::check_gradient;
using cellmech::particles::testing::evaluate;
using cellmech::particles::testing::hash_uniform;

namespace
{
  struct Rig
  {
    ParticleSystem system{species()};
    Box            box{{{10, 10, 10}}, {{true, true, false}}};

    Rig()
    {
      for (std::uint64_t k = 0; k < 6; ++k)
        system.add_particle(0,
                            5 + 2 * hash_uniform(3 * k),
                            5 + 2 * hash_uniform(3 * k + 1),
                            5 + 2 * hash_uniform(3 * k + 2));
    }
    static SpeciesTable
    species()
    {
      SpeciesTable s;
      s.add("membrane", 1.0);
      return s;
    }
  };

  /// Particles 1, 3 and 4 tied to points 0.1-0.3 away from them.
  AnchorSprings
  tie_three(const Rig &rig, const double k)
  {
    AnchorSprings                springs("adhesion", k);
    std::vector<Eigen::Vector3d> anchors;
    for (const std::uint32_t id : {1u, 3u, 4u})
      anchors.emplace_back(
          rig.system.x[id] + 0.1 * id, rig.system.y[id] - 0.05 * id, rig.system.z[id] + 0.02);
    springs.set_anchors({1, 3, 4}, anchors);
    return springs;
  }
} // namespace

TEST(AnchorSprings, EnergyForcesAndVirialOfThreeTiedParticles)
{
  Rig        rig;
  const auto springs = tie_three(rig, 250);
  auto       term    = springs;
  const auto e       = evaluate(term, rig.system, rig.box);
  double     energy = 0, virial_xz = 0;
  for (const std::uint32_t id : {1u, 3u, 4u})
    {
      const Eigen::Vector3d d(-0.1 * id, 0.05 * id, -0.02);
      energy += 0.5 * 250 * d.squaredNorm();
      EXPECT_NEAR(e.f[3 * id], -250 * d.x(), 1e-9) << id;
      EXPECT_NEAR(e.f[3 * id + 1], -250 * d.y(), 1e-9) << id;
      EXPECT_NEAR(e.f[3 * id + 2], -250 * d.z(), 1e-9) << id;
      virial_xz += rig.system.x[id] * (-250 * d.z());
    }
  for (const std::uint32_t id : {0u, 2u, 5u})
    EXPECT_EQ(e.f[3 * id] * e.f[3 * id] + e.f[3 * id + 1] * e.f[3 * id + 1], 0.0) << id;
  EXPECT_NEAR(e.energy, energy, 1e-12);
  EXPECT_NEAR(e.tally.conservative[4], virial_xz, 1e-9);
  // The anchors take minus the forces on the particles.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < rig.system.size(); ++i)
    sum += Eigen::Vector3d(e.f[3 * i], e.f[3 * i + 1], e.f[3 * i + 2]);
  EXPECT_NEAR((term.reaction() + sum).norm(), 0.0, 1e-9);
}

TEST(AnchorSprings, ForceIsMinusTheEnergyGradient)
{
  Rig        rig;
  auto       term  = tie_three(rig, 1000);
  const auto e0    = evaluate(term, rig.system, rig.box);
  const auto check = check_gradient(term, rig.system, rig.box, e0);
  EXPECT_GT(check.norm2, 0.0);
  EXPECT_LT(check.error, 1e-6) << "[measure] |F + grad U| / |grad U| = " << check.error;
}

TEST(AnchorSprings, ParticleAcrossAPeriodicBoundaryPullsTowardItsOwnAnchor)
{
  Rig           rig;
  AnchorSprings term("adhesion", 100);
  term.set_anchors({0}, {Eigen::Vector3d(9.9, 5, 5)});
  // Moved by +0.2 across x = 10: wrapped to 0.1 with image 1.
  rig.system.x[0]       = 0.1;
  rig.system.y[0]       = 5;
  rig.system.z[0]       = 5;
  rig.system.image_x[0] = 1;
  const auto e          = evaluate(term, rig.system, rig.box);
  EXPECT_NEAR(e.f[0], -100 * 0.2, 1e-9);
  EXPECT_NEAR(e.energy, 0.5 * 100 * 0.04, 1e-12);
}

TEST(AnchorSprings, ACheckpointKeepsTheAnchors)
{
  Rig        rig;
  auto       term     = tie_three(rig, 100);
  const auto e        = evaluate(term, rig.system, rig.box);
  namespace fs        = std::filesystem;
  const fs::path path = fs::temp_directory_path() / "cellmech_anchor_springs.h5";
  {
    io::Hdf5File file(path, io::Hdf5File::Mode::create);
    term.write_state(file, "adhesion/");
  }
  AnchorSprings restored("adhesion", 100);
  {
    const io::Hdf5File file(path, io::Hdf5File::Mode::read);
    restored.read_state(file, "adhesion/");
  }
  fs::remove(path);
  EXPECT_EQ(restored.ids(), term.ids());
  const auto again = evaluate(restored, rig.system, rig.box);
  EXPECT_TRUE(again.f == e.f);
  EXPECT_EQ(again.energy, e.energy);
  EXPECT_EQ(restored.reaction(), term.reaction());
}

TEST(AnchorSprings, RefusesBadInput)
{
  EXPECT_THROW(AnchorSprings("adhesion", 0), std::invalid_argument);
  AnchorSprings term("adhesion", 10);
  EXPECT_THROW(term.set_anchors({1, 2}, {Eigen::Vector3d::Zero()}), std::invalid_argument);
  EXPECT_THROW(term.set_anchors({1, 1}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}),
               std::invalid_argument);
  Rig rig;
  term.set_anchors({17}, {Eigen::Vector3d::Zero()});
  EXPECT_THROW(evaluate(term, rig.system, rig.box), std::invalid_argument);
}
