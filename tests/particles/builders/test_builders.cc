// The whole-cell builders: the cone probe (about 3000 particles at the defaults, the half-angle
// recovered from the particles, every particle in the solid, no overlaps, no gaps at the surface),
// pipette walls (closed annulus, empty bore), the substrate slab, geometry errors naming the
// parameter, and a small linked cell that builds, installs and runs.

#include "particles/builders/cone_probe.h"
#include "particles/builders/pipette.h"
#include "particles/builders/substrate.h"
#include "particles/builders/whole_cell.h"
#include "particles/core/parameter_error.h"
#include "particles/cytoskeleton/bond_harmonic.h"
#include "particles/engine.h"
#include "particles/forces/pair_dpd.h"
#include "particles/membrane/membrane_rupture.h"
#include "particles/membrane/membrane_wlc_pow.h"

#include <deal.II/base/parameter_handler.h>

#include "small_cell.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>

using namespace cellmech::particles;

namespace
{
  double
  nearest_neighbour(const std::vector<Eigen::Vector3d> &p, std::size_t i)
  {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < p.size(); ++j)
      if (j != i)
        best = std::min(best, (p[i] - p[j]).norm());
    return best;
  }

  template <typename F>
  std::string
  error_path(F &&f)
  {
    try
      {
        f();
      }
    catch (const ParameterError &e)
      {
        return e.path();
      }
    return "";
  }
} // namespace

TEST(ConeProbe, DefaultsGiveAboutThreeThousandParticlesAtEighteenDegrees)
{
  ConeProbeGeometry g;
  const auto        points = cone_probe_points(g);
  std::cout << "cone probe at the defaults: " << points.size() << " particles\n";
  EXPECT_GT(points.size(), 2700u);
  EXPECT_LT(points.size(), 3300u);

  // The half-angle from the outermost particle of each level.
  double max_ratio = 0;
  for (const auto &p : points)
    {
      const double h = p.z();
      EXPECT_GE(h, -1e-12);
      EXPECT_LE(h, g.height + 1e-12);
      EXPECT_LE(g.distance(p), 1e-9);
      if (h > 1.0)
        max_ratio = std::max(max_ratio, std::hypot(p.x(), p.y()) / h);
    }
  const double angle = std::atan(max_ratio) * 180 / M_PI;
  std::cout << "half-angle from the particles: " << angle << " deg\n";
  EXPECT_NEAR(angle, 18.0, 0.05);

  // Sampled particles: no two closer than half a spacing.
  for (std::size_t i = 0; i < points.size(); i += 7)
    EXPECT_GT(nearest_neighbour(points, i), 0.5 * g.spacing);
}

TEST(ConeProbe, SurfaceHasNoGapWiderThanTheProbeCellCutoff)
{
  ConeProbeGeometry g;
  const auto        points = cone_probe_points(g);
  // Points just outside the surface (0.05 off it) on a grid of heights and angles: each has a
  // probe particle within the Table 2 cutoff 0.25, so no cell particle reaches the inside unfelt.
  double worst = 0;
  for (double h = 0.3; h < g.height - 0.3; h += 0.137)
    for (double phi = 0; phi < 2 * M_PI; phi += 0.1)
      {
        const double          r = g.radius_at(h) + 0.05 / std::cos(g.half_angle);
        const Eigen::Vector3d q(r * std::cos(phi), r * std::sin(phi), h);
        worst = std::max(worst, min_distance(points, q));
      }
  std::cout << "largest distance from a point 0.05 off the surface to a probe particle: " << worst
            << "\n";
  EXPECT_LT(worst, 0.25);
}

TEST(ConeProbe, BluntTipIsTangentToTheCone)
{
  ConeProbeGeometry g;
  g.tip_radius    = 0.5;
  const double ht = g.tip_radius * (1 - std::sin(g.half_angle));
  EXPECT_NEAR(g.radius_at(ht - 1e-9), g.radius_at(ht + 1e-9), 1e-6);
  EXPECT_NEAR(g.radius_at(ht), g.tip_radius * std::cos(g.half_angle), 1e-12);
  EXPECT_DOUBLE_EQ(g.radius_at(0), 0.0);
  for (const auto &p : cone_probe_points(g))
    EXPECT_LE(g.distance(p), 1e-9);
  EXPECT_NEAR(g.distance(Eigen::Vector3d(0, 0, -1)), 1.0, 1e-9);
}

TEST(ConeProbe, BadGeometryNamesTheParameter)
{
  ConeProbeGeometry g;
  g.half_angle = 0;
  EXPECT_EQ(error_path([&] { g.validate("Probe/"); }), "Probe/Half angle");
  g         = ConeProbeGeometry();
  g.spacing = -1;
  EXPECT_EQ(error_path([&] { g.validate("Probe/"); }), "Probe/Spacing");
  g        = ConeProbeGeometry();
  g.height = 0.1;
  EXPECT_EQ(error_path([&] { g.validate("Probe/"); }), "Probe/Height");
  g            = ConeProbeGeometry();
  g.tip_radius = 100;
  EXPECT_EQ(error_path([&] { g.validate("Probe/"); }), "Probe/Tip radius");
}

TEST(Pipette, WallIsClosedAndBoreIsEmpty)
{
  PipetteGeometry g;
  const auto      points = pipette_points(g);
  std::cout << "pipette (radius 2, wall 0.4, length 6): " << points.size() << " particles\n";
  for (const auto &p : points)
    {
      EXPECT_LE(g.distance(p), 1e-9);
      EXPECT_FALSE(g.in_bore(p));
    }
  // Distances to the wall.
  EXPECT_NEAR(g.distance(g.mouth + 3 * g.axis), g.inner_radius, 1e-12);
  EXPECT_NEAR(g.distance(g.mouth - 1 * g.axis + Eigen::Vector3d(2.2, 0, 0)), 1.0, 1e-12);
  EXPECT_TRUE(g.in_bore(g.mouth + 1 * g.axis));
  // The mouth annulus: a point just in front of the wall has a particle within 0.25.
  for (double phi = 0; phi < 2 * M_PI; phi += 0.05)
    {
      const Eigen::Vector3d q =
          g.mouth - 0.05 * g.axis + 2.1 * Eigen::Vector3d(std::cos(phi), 0, std::sin(phi));
      EXPECT_LT(min_distance(points, q), 0.25);
    }
  g.inner_radius = 0;
  EXPECT_EQ(error_path([&] { g.validate("Holding pipette/"); }), "Holding pipette/Inner radius");
  g        = PipetteGeometry();
  g.length = 0;
  EXPECT_EQ(error_path([&] { g.validate("Holding pipette/"); }), "Holding pipette/Length");
}

TEST(Substrate, SlabBelowTheTopFace)
{
  SubstrateGeometry g;
  g.lower      = Eigen::Vector2d(0, 0);
  g.upper      = Eigen::Vector2d(2, 1);
  const auto p = substrate_points(g);
  EXPECT_EQ(p.size(), 11u * 6u + 10u * 5u);
  double zmax = -1e9, zmin = 1e9;
  for (const auto &q : p)
    zmax = std::max(zmax, q.z()), zmin = std::min(zmin, q.z());
  EXPECT_DOUBLE_EQ(zmax, 0.0);
  EXPECT_DOUBLE_EQ(zmin, -0.1);
  g.layers = 0;
  EXPECT_EQ(error_path([&] { g.validate("Substrate/"); }), "Substrate/Layers");
}

namespace
{
  using test_cells::cell_species;
  using test_cells::small_cell_parameters;

  /// The engine of the small cell with Table 2's cell pairs.
  std::unique_ptr<Engine>
  small_cell_engine(ParticleSystem &system)
  {
    Engine::Parameters ep;
    ep.time_step = 5e-4;
    auto engine =
        std::make_unique<Engine>(system, Box({{10, 10, 10}}, {{false, false, false}}), ep);
    std::vector<DpdCoefficients> table(9, DpdCoefficients{100, 45, 0.5});
    for (std::size_t a = 1; a < 3; ++a)
      for (std::size_t b = 1; b < 3; ++b)
        table[a * 3 + b] = DpdCoefficients{100, 65, 0.25};
    engine->add_force_term(std::make_unique<PairDpd>(1.0, 3, table));
    return engine;
  }
} // namespace

TEST(WholeCell, SmallCellBuildsInstallsAndRuns)
{
  ParticleSystem            system(cell_species());
  const WholeCellParameters p    = small_cell_parameters();
  WholeCell                 cell = build_whole_cell(system, p);
  EXPECT_EQ(cell.membrane_ids().size(), 200u);
  ASSERT_TRUE(cell.network.has_value());
  EXPECT_EQ(cell.network->beads.size(), 120u);
  EXPECT_EQ(cell.network->acps.size(), 40u);
  EXPECT_GT(cell.links.size(), 10u);
  std::cout << "small cell: " << cell.links.size() << " membrane links, mean edge "
            << cell.mean_edge_length << "\n";
  // Every filament bead lies inside the membrane's sphere less the margin.
  for (const auto id : cell.network->beads)
    {
      const auto i = system.index(id);
      EXPECT_LT((Eigen::Vector3d(system.x[i], system.y[i], system.z[i]) - p.centre).norm(),
                p.radius - p.margin + 1e-9);
    }
  EXPECT_NEAR((centroid(system, cell.membrane_ids()) - p.centre).norm(), 0.0, 0.01);

  auto    engine_ptr = small_cell_engine(system);
  Engine &engine     = *engine_ptr;
  install(cell, engine, p);
  ASSERT_NE(cell.wlc, nullptr);
  ASSERT_NE(cell.link_bonds, nullptr);
  EXPECT_EQ(cell.link_bonds->bonds().size(), cell.links.size());
  engine.setup();
  for (int k = 0; k < 300; ++k)
    engine.step();
  EXPECT_EQ(cell.rupture->count(), 0u);
  EXPECT_LT((centroid(system, cell.membrane_ids()) - p.centre).norm(), 0.2);
}

TEST(WholeCell, DeferredLinksFormForceFreeOnceTheNetworkHasContracted)
{
  ParticleSystem      system(cell_species());
  WholeCellParameters p    = small_cell_parameters();
  p.link_after_contraction = true;
  WholeCell cell           = build_whole_cell(system, p);
  auto      engine_ptr     = small_cell_engine(system);
  Engine   &engine         = *engine_ptr;
  install(cell, engine, p);
  EXPECT_FALSE(cell.linked);
  EXPECT_EQ(cell.link_bonds->bonds().size(), 0u);
  double longest = 0;
  for (std::size_t k = 0; k < cell.acp_bonds->bonds().size(); ++k)
    longest = std::max(longest, cell.acp_bonds->rest_length(k));
  const double rate     = 1e-3;
  auto        *assembly = engine.attach(std::make_unique<CellAssembly>(cell, p, rate, true));
  engine.setup();
  EXPECT_FALSE(cell.linked);
  const auto run   = engine.run(5000);
  const int  steps = static_cast<int>(run.steps);
  EXPECT_EQ(run.stop_reason.value_or(""), "cell assembly: cell assembled");
  EXPECT_TRUE(assembly->assembled());
  EXPECT_EQ(assembly->assembled_at_step(), system.step);
  ASSERT_TRUE(cell.linked);
  // The call that brought the longest ACP bond to the rest length (it shrinks `rate` per call)
  // made the links.
  EXPECT_EQ(steps + 1,
            static_cast<int>(std::ceil((longest - p.network.acp_rest_length) / rate - 1e-9)));
  for (std::size_t k = 0; k < cell.acp_bonds->bonds().size(); ++k)
    EXPECT_EQ(cell.acp_bonds->rest_length(k), p.network.acp_rest_length);
  ASSERT_EQ(cell.link_bonds->bonds().size(), cell.links.size());
  std::cout << "deferred links: " << cell.links.size() << " after " << steps << " steps\n";
  for (std::size_t k = 0; k < cell.links.size(); ++k)
    {
      const auto   a = system.index(cell.links[k][0]), b = system.index(cell.links[k][1]);
      const double r = std::sqrt(std::pow(system.x[a] - system.x[b], 2) +
                                 std::pow(system.y[a] - system.y[b], 2) +
                                 std::pow(system.z[a] - system.z[b], 2));
      EXPECT_DOUBLE_EQ(cell.link_bonds->rest_length(k), r); // force-free when made
      EXPECT_LT(r, p.link_reach);
    }
  // Without a shrink the cell is assembled at once, at set-up.
  auto *at_once = engine.attach(std::make_unique<CellAssembly>(cell, p, 0.0, false));
  engine.setup();
  EXPECT_TRUE(at_once->assembled());
  EXPECT_EQ(at_once->assembled_at_step(), system.step);
}

TEST(WholeCell, ParametersCheckLmaxAgainstTheRestLength)
{
  WholeCellParameters p;
  p.max_length = 0.5; // the mean edge of 1500 vertices on radius 8 is ~0.79
  // parse_parameters performs the check; emulate its arithmetic through a ParameterHandler.
  dealii::ParameterHandler prm;
  WholeCellParameters::declare_parameters(prm);
  prm.enter_subsection("Membrane");
  prm.set("Maximum length", "0.5");
  prm.leave_subsection();
  EXPECT_EQ(error_path([&] { p.parse_parameters(prm); }), "Membrane/Maximum length");
  prm.enter_subsection("Membrane");
  prm.set("Maximum length", "1.8");
  prm.leave_subsection();
  EXPECT_NO_THROW(p.parse_parameters(prm));
}
