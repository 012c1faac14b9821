// The Verlet list holds exactly the pairs within rc + skin (brute force over all pairs, minimum
// image), for periodic, open, mixed and Lees-Edwards boxes, skips inactive and driven-driven
// pairs, and is the same row by row on every SIMD target.

#include "particles/builders/fluid_fill.h"
#include "particles/core/neighbour_list.h"
#include "particles/core/simd_target.h"

#include <gtest/gtest.h>

#include <set>

using namespace cellmech::particles;

namespace
{
  std::set<std::pair<std::uint32_t, std::uint32_t>>
  listed_pairs(const NeighbourList &list)
  {
    std::set<std::pair<std::uint32_t, std::uint32_t>> pairs;
    const auto                                       &order = list.order();
    for (std::size_t s = 0; s < list.row_begins().size(); ++s)
      for (auto k = list.row_begins()[s]; k < list.row_ends()[s]; ++k)
        pairs.insert({order[s], order[list.neighbours()[k]]});
    return pairs;
  }

  std::set<std::pair<std::uint32_t, std::uint32_t>>
  brute_force(const ParticleSystem  &s,
              const Box             &box,
              double                 time,
              const PairCutoffTable &cut,
              double                 skin)
  {
    std::set<std::pair<std::uint32_t, std::uint32_t>> pairs;
    for (std::uint32_t i = 0; i < s.size(); ++i)
      for (std::uint32_t j = 0; j < s.size(); ++j)
        {
          if (i == j || !cut.active(s.species[i], s.species[j]))
            continue;
          if (s.mobility[i] == Mobility::driven && s.mobility[j] == Mobility::driven)
            continue;
          double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], dz = s.z[i] - s.z[j], dv = 0;
          box.minimum_image(dx, dy, dz, dv, time);
          const double r = cut.get(s.species[i], s.species[j]) + skin;
          if (dx * dx + dy * dy + dz * dz < r * r)
            pairs.insert({i, j});
        }
    return pairs;
  }

  void
  check(const Box &box, double time, bool two_species)
  {
    SpeciesTable species;
    species.add("a", 1.0);
    species.add("b", 2.0);
    ParticleSystem s(species);
    const auto    &L = box.lengths();
    fill_block(s, 0, Eigen::Vector3d::Zero(), Eigen::Vector3d(L[0], L[1], L[2]), 2.0, 1.0, 5);
    if (two_species)
      {
        fill_block(s, 1, Eigen::Vector3d::Zero(), Eigen::Vector3d(L[0], L[1], L[2]), 1.0, 1.0, 6);
        for (std::uint32_t i = 0; i < s.size(); i += 7)
          s.set_mobility(i, Mobility::driven);
      }
    PairCutoffTable cut(2);
    cut.set(0, 0, 1.0);
    if (two_species)
      cut.set(0, 1, 0.6); // b-b stays inactive
    const auto expected = brute_force(s, box, time, cut, 0.3);
    // Every SIMD target builds the same list, row by row and in the same order.
    std::vector<std::vector<std::uint32_t>> scalar_rows;
    const auto targets = available_simd_targets(); // best first, scalar last
    for (auto it = targets.rbegin(); it != targets.rend(); ++it)
      {
        const std::string     &t = *it;
        const ScopedSimdTarget on(t);
        NeighbourList          list(cut, 0.3);
        list.build(s, box, time);
        const auto got = listed_pairs(list);
        EXPECT_EQ(got.size(), expected.size()) << t;
        EXPECT_TRUE(got == expected) << t;
        std::vector<std::vector<std::uint32_t>> rows;
        for (std::size_t k = 0; k < list.row_begins().size(); ++k)
          rows.emplace_back(list.neighbours().begin() + list.row_begins()[k],
                            list.neighbours().begin() + list.row_ends()[k]);
        if (t == "scalar")
          scalar_rows = rows;
        else
          EXPECT_TRUE(rows == scalar_rows) << t << " lists differently from scalar";
      }
  }
} // namespace

TEST(NeighbourList, PeriodicCube)
{
  check(Box({{6, 6, 6}}, {{true, true, true}}), 0, false);
}

TEST(NeighbourList, OpenBox)
{
  check(Box({{5, 4, 6}}, {{false, false, false}}), 0, false);
}

TEST(NeighbourList, MixedBoundariesAndSmallPeriodicDirection)
{
  // 2.7 is just over two list radii: fewer than three cells in x.
  check(Box({{2.7, 7, 5}}, {{true, false, true}}), 0, false);
}

TEST(NeighbourList, SpeciesRulesAndDrivenPairs)
{
  check(Box({{6, 6, 6}}, {{true, true, true}}), 0, true);
}

TEST(NeighbourList, LeesEdwardsOffset)
{
  Box box({{7, 6, 5}}, {{true, true, true}});
  box.set_lees_edwards(LeesEdwardsMode::steady, 0.37, 0, 0);
  check(box, 3.3, false);
  check(box, 11.0, true);
}

TEST(NeighbourList, BoxTooSmallIsRejected)
{
  SpeciesTable species;
  species.add("a", 1.0);
  ParticleSystem s(species);
  s.add_particle(0, 0.5, 0.5, 0.5);
  PairCutoffTable cut(1);
  cut.set(0, 0, 1.0);
  NeighbourList list(cut, 0.3);
  EXPECT_THROW(list.build(s, Box({{2.0, 5, 5}}, {{true, true, true}}), 0), std::invalid_argument);
}

TEST(NeighbourList, RebuildsOnlyWhenNeeded)
{
  SpeciesTable species;
  species.add("a", 1.0);
  ParticleSystem s(species);
  fill_block(s, 0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(5.0), 3.0, 1.0, 2);
  PairCutoffTable cut(1);
  cut.set(0, 0, 1.0);
  NeighbourList list(cut, 0.4);
  const Box     box({{5, 5, 5}}, {{true, true, true}});
  EXPECT_TRUE(list.needs_rebuild(s, box, 0));
  list.build(s, box, 0);
  s.permute(list.order()); // what the engine does after every build
  s.x[3] += 0.19;          // 2 x 0.19 < 0.4
  EXPECT_FALSE(list.needs_rebuild(s, box, 0));
  s.x[3] += 0.02;
  EXPECT_TRUE(list.needs_rebuild(s, box, 0));
  EXPECT_EQ(list.n_builds(), 1u);
}

// Each block of 1024 particles gets room sized from its last build; a block that outgrows it
// (here: the particles of a dilute gas are packed four times closer) is listed into a row of its
// own and appended. The rows must stay exactly the brute-force pairs, and a build after the
// packing must fit in the rooms again.
TEST(NeighbourList, BlockThatOutgrowsItsRoomIsListedAgain)
{
  SpeciesTable species;
  species.add("a", 1.0);
  ParticleSystem s(species);
  fill_block(s, 0, Eigen::Vector3d::Zero(), Eigen::Vector3d(16, 16, 16), 0.75, 1.0, 3);
  PairCutoffTable cut(1);
  cut.set(0, 0, 1.0);
  NeighbourList list(cut, 0.3);
  Box           wide({{16, 16, 16}}, {{true, true, true}});
  list.build(s, wide, 0);
  EXPECT_TRUE(listed_pairs(list) == brute_force(s, wide, 0, cut, 0.3));
  // Pack the first half of the particles (by memory order, so whole blocks grow) into a quarter
  // of the volume.
  for (std::uint32_t i = 0; i < s.size() / 2; ++i)
    s.x[i] *= 0.25;
  for (int build = 0; build < 2; ++build)
    {
      list.build(s, wide, 0);
      const auto got = listed_pairs(list);
      EXPECT_TRUE(got == brute_force(s, wide, 0, cut, 0.3)) << "build " << build;
      EXPECT_EQ(list.n_entries(), got.size());
    }
}
