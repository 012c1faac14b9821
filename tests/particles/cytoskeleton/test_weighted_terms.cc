// The network's harmonic bonds and angles with a weight field (particles/core/weight_field.h): the
// checks of tests/particles/weight_checks.h, and the weights of bonds and angles added during the
// run (binding kinetics), removed, and through checkpoints.

#include "../weight_checks.h"
#include "network_fixture.h"

#include "particles/io/hdf5_file.h"

#include <gtest/gtest.h>

#include <filesystem>

using namespace cellmech::particles;
using namespace cellmech::particles::cytoskeleton;
using namespace cellmech::particles::testing;

namespace
{
  /// The small network of network_fixture.h with one of its terms: 0 filament bonds, 1 acp bonds,
  /// 2 filament angles, 3 acp angles.
  template <int which>
  struct NetworkRig
  {
    ParticleSystem system{network_species()};
    Box            box{{{4, 4, 4}}, {{true, true, true}}};

    NetworkRig()
    {
      add_small_network(system, 5, 0.05);
    }
    std::unique_ptr<ForceTerm>
    make()
    {
      SmallNetworkTerms          t;
      std::unique_ptr<ForceTerm> terms[] = {std::move(t.filament_bonds),
                                            std::move(t.acp_bonds),
                                            std::move(t.filament_angles),
                                            std::move(t.acp_angles)};
      return std::move(terms[which]);
    }
    void
    weigh(ForceTerm &t, const WeightField &w)
    {
      if constexpr (which < 2)
        dynamic_cast<BondHarmonic &>(t).set_weight_field(w, system, box);
      else
        dynamic_cast<AngleHarmonic &>(t).set_weight_field(w, system, box);
    }
    void
    weigh_members(ForceTerm &t, const WeightField &w)
    {
      if constexpr (which < 2)
        dynamic_cast<BondHarmonic &>(t).set_weight_field(w, system, box, Blending::force);
      else
        dynamic_cast<AngleHarmonic &>(t).set_weight_field(w, system, box, Blending::force);
    }
    void
    deform()
    {
      jiggle(system, 0.02, 4);
    }
  };

  const char *const names[] = {"filament bonds", "acp bonds", "filament angles", "acp angles"};

  template <int which>
  void
  all_checks()
  {
    for (const double c : {0.3, 0.0, 1.0})
      check_uniform_weight<NetworkRig<which>>(names[which], c);
    check_weighted_gradient<NetworkRig<which>>(names[which], 1e-5);
    check_weight_one_is_identity<NetworkRig<which>>(names[which]);
    check_weights_survive_reorder<NetworkRig<which>>(names[which]);
  }
} // namespace

TEST(WeightedCytoskeletonTerms, UniformScalingGradientIdentityAndReorder)
{
  all_checks<0>();
  all_checks<1>();
  all_checks<2>();
  all_checks<3>();
}

TEST(WeightedCytoskeletonTerms, ForceBlendingWeighsEachMemberOfEveryBondAndAngle)
{
  check_force_blending<NetworkRig<0>>(names[0]);
  check_force_blending<NetworkRig<1>>(names[1]);
  check_force_blending<NetworkRig<2>>(names[2]);
  check_force_blending<NetworkRig<3>>(names[3]);
}

TEST(WeightedCytoskeletonTerms, NewBondsAndAnglesAreWeighedAtTheirCentre)
{
  NetworkRig<0> rig;
  const auto    field = [](const Eigen::Vector3d &x) { return std::clamp(x[0] / 4, 0.0, 1.0); };
  BondHarmonic  bonds("bonds", 100);
  AngleHarmonic angles("angles", 10);
  bonds.add_bond(0, 1, 0.25);
  angles.add_angle(0, 1, 2, M_PI);
  bonds.set_weight_field(field, rig.system, rig.box);
  angles.set_weight_field(field, rig.system, rig.box);
  const auto x = [&](std::uint32_t id) { return rig.system.x[rig.system.index(id)]; };
  EXPECT_NEAR(bonds.weights()[0], 0.5 * (x(0) + x(1)) / 4, 1e-15);
  EXPECT_NEAR(angles.weights()[0], (x(0) + x(1) + x(2)) / 3 / 4, 1e-15);

  // A bond made by the kinetics (with positions): weighed now, at its midpoint.
  bonds.add_bond(8, 1, 0.2, rig.system, rig.box);
  EXPECT_NEAR(bonds.weights()[1], 0.5 * (x(8) + x(1)) / 4, 1e-15);
  // Without positions: weighed at the next compute(), in its positions.
  bonds.add_bond(8, 6, 0.2);
  angles.add_angle(0, 1, 8, 0.5 * M_PI);
  EXPECT_TRUE(std::isnan(bonds.weights()[2]));
  evaluate(bonds, rig.system, rig.box);
  evaluate(angles, rig.system, rig.box);
  EXPECT_NEAR(bonds.weights()[2], 0.5 * (x(8) + x(6)) / 4, 1e-15);
  EXPECT_NEAR(angles.weights()[1], (x(0) + x(1) + x(8)) / 3 / 4, 1e-15);

  // Removal keeps the others' weights; checkpoints keep them all.
  const double w2 = bonds.weights()[2];
  EXPECT_EQ(bonds.remove_bonds_if([](std::size_t b) { return b == 1; }), 1u);
  ASSERT_EQ(bonds.weights().size(), 2u);
  EXPECT_EQ(bonds.weights()[1], w2);
  namespace fs        = std::filesystem;
  const fs::path path = fs::temp_directory_path() / "cellmech_weighted_network.h5";
  {
    io::Hdf5File file(path, io::Hdf5File::Mode::create);
    bonds.write_state(file, "bonds/");
    angles.write_state(file, "angles/");
  }
  BondHarmonic  bonds2("bonds", 100);
  AngleHarmonic angles2("angles", 10);
  {
    const io::Hdf5File file(path, io::Hdf5File::Mode::read);
    bonds2.read_state(file, "bonds/");
    angles2.read_state(file, "angles/");
  }
  fs::remove(path);
  EXPECT_TRUE(bonds2.weights() == bonds.weights());
  EXPECT_TRUE(angles2.weights() == angles.weights());
  EXPECT_TRUE(evaluate(bonds2, rig.system, rig.box).f == evaluate(bonds, rig.system, rig.box).f);

  // An unweighted term writes no weights, and reads back unweighted.
  BondHarmonic plain("plain", 100);
  plain.add_bond(0, 1, 0.25);
  {
    io::Hdf5File file(path, io::Hdf5File::Mode::create);
    plain.write_state(file, "plain/");
    EXPECT_FALSE(file.has("plain/bond_weights"));
  }
  fs::remove(path);
  EXPECT_TRUE(plain.weights().empty());
}

// Force blending: each end of a bond weighed at its own position, its force there times that
// weight (no longer equal and opposite), through additions, removals and checkpoints.
TEST(WeightedCytoskeletonTerms, ForceBlendingWeighsEachEndOfABond)
{
  NetworkRig<0> rig;
  const auto    field = [](const Eigen::Vector3d &x) { return std::clamp(x[0] / 4, 0.0, 1.0); };
  const auto    x     = [&](std::uint32_t id) { return rig.system.x[rig.system.index(id)]; };
  BondHarmonic  plain("bonds", 100), bonds("bonds", 100);
  for (auto *b : {&plain, &bonds})
    {
      b->add_bond(0, 1, 0.25);
      b->add_bond(1, 2, 0.2);
    }
  bonds.set_weight_field(field, rig.system, rig.box, Blending::force);
  EXPECT_EQ(bonds.blending(), Blending::force);
  ASSERT_EQ(bonds.weights().size(), 4u);
  EXPECT_EQ(bonds.weights()[0], x(0) / 4);
  EXPECT_EQ(bonds.weights()[1], x(1) / 4);
  EXPECT_EQ(bonds.weights()[3], x(2) / 4);
  jiggle(rig.system, 0.02, 4);
  const auto f0 = forces_by_id(rig.system, evaluate(plain, rig.system, rig.box));
  const auto f1 = forces_by_id(rig.system, evaluate(bonds, rig.system, rig.box));
  // Particle 1 ends both bonds with one weight; 0 and 2 end one each.
  for (const std::uint32_t id : {0u, 1u, 2u})
    for (int d = 0; d < 3; ++d)
      EXPECT_NEAR(f1[3 * id + d],
                  bonds.weights()[id == 2 ? 3 : id] * f0[3 * id + d],
                  fixed_point_slack + 1e-12 * std::abs(f0[3 * id + d]));
  EXPECT_GT(max_abs(f0), 1e-3);

  // Added without positions: both ends weighed at the next compute(); removal keeps pairs.
  bonds.add_bond(8, 6, 0.2);
  EXPECT_TRUE(std::isnan(bonds.weights()[4]));
  evaluate(bonds, rig.system, rig.box);
  EXPECT_EQ(bonds.weights()[4], field({x(8), 0, 0}));
  EXPECT_EQ(bonds.weights()[5], field({x(6), 0, 0}));
  EXPECT_EQ(bonds.remove_bonds_if([](std::size_t b) { return b == 1; }), 1u);
  ASSERT_EQ(bonds.weights().size(), 4u);
  EXPECT_EQ(bonds.weights()[2], field({x(8), 0, 0}));

  // Checkpoints keep the pairs; a term set for the other blending refuses them.
  namespace fs        = std::filesystem;
  const fs::path path = fs::temp_directory_path() / "cellmech_force_blended_bonds.h5";
  {
    io::Hdf5File file(path, io::Hdf5File::Mode::create);
    bonds.write_state(file, "bonds/");
  }
  BondHarmonic again("bonds", 100), energy("bonds", 100);
  again.set_weight_field(field, rig.system, rig.box, Blending::force);
  energy.set_weight_field(field, rig.system, rig.box);
  {
    const io::Hdf5File file(path, io::Hdf5File::Mode::read);
    again.read_state(file, "bonds/");
    EXPECT_THROW(energy.read_state(file, "bonds/"), std::runtime_error);
  }
  fs::remove(path);
  EXPECT_TRUE(again.weights() == bonds.weights());
  EXPECT_TRUE(evaluate(again, rig.system, rig.box).f == evaluate(bonds, rig.system, rig.box).f);
}
