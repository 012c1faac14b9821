// The network generator: counts and filament lengths, non-intersecting filaments, inside the cell
// or wrapped in the box, capacity rules of the initial cross-links, reproducibility from the seed,
// connectivity figures, and the whole-cell assembly hook (network in a sphere linked to given
// membrane particles).

#include "particles/cytoskeleton/network_generator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

using namespace cellmech::particles;
using namespace cellmech::particles::cytoskeleton;

namespace
{
  SpeciesTable
  species()
  {
    SpeciesTable s;
    s.add("membrane", 1.0);
    s.add("actin", 1.0);
    s.add("acp", 1.0);
    return s;
  }

  Eigen::Vector3d
  position(const ParticleSystem &s, std::uint32_t id)
  {
    const auto i = s.index(id);
    return {s.x[i], s.y[i], s.z[i]};
  }

  /// Closest distance between segments p0-p1 and q0-q1 (sampled finely: a test, not a kernel).
  double
  segment_distance(const Eigen::Vector3d &p0,
                   const Eigen::Vector3d &p1,
                   const Eigen::Vector3d &q0,
                   const Eigen::Vector3d &q1)
  {
    double best = 1e300;
    for (int a = 0; a <= 20; ++a)
      for (int b = 0; b <= 20; ++b)
        best =
            std::min(best, ((p0 + (p1 - p0) * (a / 20.0)) - (q0 + (q1 - q0) * (b / 20.0))).norm());
    return best;
  }

  void
  check_network(const Network &net, const NetworkParameters &p)
  {
    EXPECT_EQ(net.beads.size(), p.n_beads);
    EXPECT_EQ(net.acps.size(), p.n_acps);
    for (const auto &f : net.filaments)
      {
        EXPECT_GE(f.size(), p.min_beads);
        EXPECT_LE(f.size(), p.max_beads);
      }
    std::map<std::uint32_t, std::vector<std::uint32_t>> held;
    std::map<std::uint32_t, int>                        holders;
    for (const auto &[a, b] : net.acp_bonds)
      {
        held[a].push_back(b);
        ++holders[b];
      }
    for (const auto &[a, beads] : held)
      {
        EXPECT_EQ(beads.size(), 2u);
        EXPECT_NE(net.map.filament_of[beads[0]], net.map.filament_of[beads[1]]);
      }
    for (const auto &[b, n] : holders)
      EXPECT_EQ(n, 1);
    EXPECT_EQ(net.torsions.size(), held.size());
  }
} // namespace

TEST(CytoskeletonNetwork, CellDefaultsCountsSeparationConnectivity)
{
  ParticleSystem          s(species());
  const NetworkParameters p; // Table 1: N_a = 2698, N_A = 1000, N_af in [3, 11]
  const Eigen::Vector3d   center(10, 10, 10);
  const double            radius = 8.0;
  const Network           net = generate_network(s, 1, 2, p, NetworkDomain::sphere(center, radius));
  check_network(net, p);
  for (std::uint32_t id = 0; id < s.size(); ++id)
    EXPECT_LE((position(s, id) - center).norm(), radius + p.acp_rest_length);
  // Non-intersecting: no two filaments closer than the separation, up to the sampling of the
  // generator (every spacing/4): at most spacing/8 from the segment.
  double closest = 1e300;
  for (std::size_t f = 0; f < net.filaments.size(); ++f)
    for (std::size_t g = f + 1; g < net.filaments.size(); ++g)
      {
        const auto &a = net.filaments[f], &b = net.filaments[g];
        if ((position(s, a[0]) - position(s, b[0])).norm() > 6)
          continue;
        for (std::size_t i = 0; i + 1 < a.size(); ++i)
          for (std::size_t j = 0; j + 1 < b.size(); ++j)
            closest = std::min(closest,
                               segment_distance(position(s, a[i]),
                                                position(s, a[i + 1]),
                                                position(s, b[j]),
                                                position(s, b[j + 1])));
      }
  const Connectivity c = connectivity(net, net.acp_bonds);
  std::cout << "cell (R = 8): " << c.n_filaments << " filaments, closest approach " << closest
            << ", " << c.n_crosslinks << " cross-links, " << c.n_free_acps << " free ACPs, "
            << c.crosslinks_per_filament << " cross-links per filament, largest cluster "
            << c.largest_cluster_fraction << " of the beads (" << c.largest_cluster_filaments
            << " filaments)\n";
  EXPECT_GE(closest, p.min_separation - p.bead_spacing / 8);
  EXPECT_GT(c.largest_cluster_fraction, 0.5);
  EXPECT_GT(c.crosslinks_per_filament, 2.0);
}

TEST(CytoskeletonNetwork, PeriodicBoxIsReproducibleAndWrapped)
{
  NetworkParameters p;
  p.n_beads         = 600;
  p.n_acps          = 220;
  p.seed            = 4;
  const double L    = std::cbrt(600 / 1.26); // the cell's bead density
  auto         make = [&](std::uint32_t seed, ParticleSystem &s) {
    NetworkParameters q = p;
    q.seed              = seed;
    return generate_network(s, 1, 2, q, NetworkDomain::box({{L, L, L}}));
  };
  ParticleSystem a(species()), b(species()), c(species());
  const Network  na = make(4, a);
  make(4, b);
  make(5, c);
  EXPECT_TRUE(a.x == b.x && a.y == b.y && a.z == b.z);
  EXPECT_FALSE(a.x == c.x);
  check_network(na, p);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (const double v : {a.x[i], a.y[i], a.z[i]})
      {
        EXPECT_GE(v, 0);
        EXPECT_LT(v, L);
      }
  const Connectivity k = connectivity(na, na.acp_bonds);
  std::cout << "periodic box L = " << L << ": " << k.n_filaments << " filaments, " << k.n_crosslinks
            << " cross-links, " << k.crosslinks_per_filament << " per filament, largest cluster "
            << k.largest_cluster_fraction << '\n';
  EXPECT_GT(k.largest_cluster_fraction, 0.5);
}

TEST(CytoskeletonNetwork, WholeCellAssemblyLinksToGivenMembrane)
{
  ParticleSystem        s(species());
  const Eigen::Vector3d center(0, 0, 0);
  const double          radius = 4.0;
  // A stand-in membrane: Fibonacci points on the sphere (the membrane room builds the real one).
  std::vector<std::uint32_t> membrane;
  const int                  n_membrane = 800;
  for (int k = 0; k < n_membrane; ++k)
    {
      const double z = 1 - 2 * (k + 0.5) / n_membrane, r = std::sqrt(1 - z * z);
      const double phi = k * M_PI * (3 - std::sqrt(5.0));
      membrane.push_back(
          s.add_particle(0, radius * r * std::cos(phi), radius * r * std::sin(phi), radius * z));
    }
  NetworkParameters p;
  p.n_beads         = 330;
  p.n_acps          = 120;
  const Network net = assemble_in_cell(s, 1, 2, p, center, radius, 0.3);
  check_network(net, p);
  for (const auto id : net.beads)
    EXPECT_LE(position(s, id).norm(), radius - 0.3 + 1e-12);
  const double            reach = 0.6;
  const auto              links = link_to_membrane(s, net, membrane, reach);
  std::set<std::uint32_t> beads_linked;
  for (const auto &[m, b] : links)
    {
      EXPECT_LT((position(s, m) - position(s, b)).norm(), reach);
      EXPECT_TRUE(net.map.is_bead(b));
      EXPECT_TRUE(beads_linked.insert(b).second) << "bead " << b << " linked twice";
    }
  const BellDemboParameters cell = membrane_link_parameters();
  std::cout << links.size() << " membrane links within " << reach << "; cell switch strength "
            << cell.sigma_off << '\n';
  EXPECT_GT(links.size(), 10u);
  EXPECT_EQ(cell.sigma_off, 1e-4);
  EXPECT_EQ(cell.ligand_capacity, 1u);
}

TEST(CytoskeletonNetwork, TorsionsAddedLaterMatchTheGeneratorsAtTheSameGeometry)
{
  // The case adds the dihedral constraints after the relaxation (the paper's order): on the
  // unrelaxed geometry, add_crosslink_torsions must give the generator's own torsions, id for id
  // and angle for angle (in a periodic box, across its boundaries).
  NetworkParameters p;
  p.n_beads           = 600;
  p.n_acps            = 220;
  p.seed              = 4;
  const double      L = std::cbrt(600 / 1.26);
  ParticleSystem    s(species());
  const Network     net = generate_network(s, 1, 2, p, NetworkDomain::box({{L, L, L}}));
  const Box         box({{L, L, L}}, {{true, true, true}});
  DihedralTorsion   later("later", p.k_torsion);
  const std::size_t added = add_crosslink_torsions(s, box, 0.0, net, net.acp_bonds, later);
  ASSERT_EQ(added, net.torsions.size());
  std::map<std::array<std::uint32_t, 4>, double> generated;
  for (std::size_t t = 0; t < net.torsions.size(); ++t)
    generated[net.torsions[t]] = net.torsion_rest[t];
  double worst = 0;
  for (std::size_t t = 0; t < later.dihedrals().size(); ++t)
    {
      const auto it = generated.find(later.dihedrals().ids(t));
      ASSERT_NE(it, generated.end());
      worst = std::max(worst, std::abs(later.rest_angle(t) - it->second));
    }
  std::cout << added << " torsions added later; max |phi0 - generator's| = " << worst << '\n';
  EXPECT_LE(worst, 1e-12);
}
