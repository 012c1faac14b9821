// The seed ensemble behind the thresholds of the two growth tests of test_polymerization.cc: the
// same protocols over engine seeds 11 ... 11 + N - 1 (N = CELLMECH_ENSEMBLE_SIZE, default 16),
// with the ensemble's mean, standard deviation and range of each outcome. Every seed must pass the
// tests' thresholds; if one does not, the thresholds are too tight for the physics and the tests
// would fail on some CPU or code change for no fault. A bench (ctest label `bench`, about ten
// seconds a seed on one core), not part of `make test`:
//   build/tests/particles/cytoskeleton/bench_polymerization_ensemble

#include "polymerization_fixture.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <vector>

using namespace cellmech::particles;
using namespace cellmech::particles::cytoskeleton;
using namespace cellmech::particles::testing;

namespace
{
  struct EnsembleStatistic
  {
    double mean = 0, sd = 0, min = 0, max = 0;
  };

  EnsembleStatistic
  statistic(const std::vector<double> &v)
  {
    EnsembleStatistic s;
    s.min = *std::min_element(v.begin(), v.end());
    s.max = *std::max_element(v.begin(), v.end());
    for (const double x : v)
      s.mean += x / static_cast<double>(v.size());
    for (const double x : v)
      s.sd += (x - s.mean) * (x - s.mean) / static_cast<double>(v.size() - 1);
    s.sd = std::sqrt(s.sd);
    return s;
  }

  void
  print(const char *what, const std::vector<double> &v)
  {
    const auto s = statistic(v);
    std::cout << what << ": mean " << s.mean << ", sd " << s.sd << ", min " << s.min << ", max "
              << s.max << "\n";
  }
} // namespace

TEST(DiffusivePolymerization, SeedEnsembleOfTheGrowthTests)
{
  Threads     one(1);
  const char *size_text = std::getenv("CELLMECH_ENSEMBLE_SIZE");
  const int   size      = size_text ? std::atoi(size_text) : 16;
  ASSERT_GE(size, 2) << "CELLMECH_ENSEMBLE_SIZE";
  std::vector<double> small_links, small_cluster, small_steps, small_reached, one_cluster,
      one_reached, one_links;
  for (int k = 0; k < size; ++k)
    {
      const auto seed = static_cast<std::uint32_t>(11 + k);
      {
        Assembly a(300, 3, seed);
        small_box_growth_protocol(a.phase);
        const auto r =
            diffusive_polymerization(*a.engine, a.net, *a.acp_bonds, a.phase, a.thermostat);
        small_links.push_back(static_cast<double>(r.final.n_crosslinks));
        small_cluster.push_back(r.final.largest_cluster_fraction);
        small_steps.push_back(static_cast<double>(r.steps));
        small_reached.push_back(r.end == PolymerizationEnd::target ? 1 : 0);
        EXPECT_GE(r.final.n_crosslinks, min_small_box_crosslinks) << "engine seed " << seed;
        if (r.end == PolymerizationEnd::target)
          {
            EXPECT_GE(r.final.largest_cluster_fraction, a.phase.target_fraction)
                << "engine seed " << seed;
          }
      }
      {
        Assembly a(300, 3, seed, true);
        one_link_growth_protocol(a.phase);
        const auto r =
            diffusive_polymerization(*a.engine, a.net, *a.acp_bonds, a.phase, a.thermostat);
        one_cluster.push_back(r.final.largest_cluster_fraction);
        one_links.push_back(static_cast<double>(r.final.n_crosslinks));
        one_reached.push_back(r.end == PolymerizationEnd::target ? 1 : 0);
        EXPECT_GE(r.final.largest_cluster_fraction, min_one_link_cluster) << "engine seed " << seed;
        EXPECT_GE(r.final.n_crosslinks, min_one_link_crosslinks) << "engine seed " << seed;
      }
      std::cout << "seed " << seed << ": small box " << small_links.back()
                << " cross-links, largest cluster " << small_cluster.back() << " at step "
                << small_steps.back() << (small_reached.back() ? " (target)" : " (limit)")
                << "; one link per pair: largest cluster " << one_cluster.back() << ", "
                << one_links.back() << " cross-links"
                << (one_reached.back() ? " (target)" : " (limit)") << std::endl;
    }
  print("small box: cross-links at the end", small_links);
  print("small box: largest cluster at the end", small_cluster);
  print("small box: steps", small_steps);
  print("small box: target reached", small_reached);
  print("one link per pair: largest cluster", one_cluster);
  print("one link per pair: cross-links", one_links);
  print("one link per pair: target reached", one_reached);
}
