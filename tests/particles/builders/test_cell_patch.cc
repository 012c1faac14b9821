// The particle patch of a whole cell (particles/builders/cell_patch.h): open membrane meshes (cut,
// boundary loops, Euler characteristic), the fine cap under the tool, the cytoskeleton of the
// region, and the patch's force terms on the as-built state.

#include "particles/builders/cell_patch.h"
#include "particles/builders/whole_cell.h"
#include "particles/core/parameter_error.h"
#include "particles/engine.h"
#include "particles/forces/pair_dpd.h"

#include <deal.II/base/parameter_handler.h>

#include "small_cell.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <set>

using namespace cellmech::particles;

namespace
{
  using test_cells::cell_species;

  /// FNV-1a over the bits of the doubles: equal iff every value is bit-identical.
  std::uint64_t
  fingerprint(const std::vector<double> &values)
  {
    std::uint64_t h = 1469598103934665603ull;
    for (const double v : values)
      {
        std::uint64_t bits;
        std::memcpy(&bits, &v, sizeof bits);
        for (int k = 0; k < 8; ++k)
          h = (h ^ ((bits >> (8 * k)) & 0xffu)) * 1099511628211ull;
      }
    return h;
  }
} // namespace

// Not a check by itself: prints a fingerprint of a small whole cell after build, install and 50
// steps, to compare builds bit for bit (the refactor of whole_cell.cc must not change it).
TEST(WholeCellFingerprint, BuildInstallAndStepsArePrinted)
{
  ParticleSystem            system(cell_species());
  const WholeCellParameters p    = test_cells::small_cell_parameters();
  WholeCell                 cell = build_whole_cell(system, p);
  Engine::Parameters        ep;
  ep.time_step = 5e-4;
  Engine                       engine(system, Box({{10, 10, 10}}, {{false, false, false}}), ep);
  std::vector<DpdCoefficients> table(9, DpdCoefficients{100, 45, 0.5});
  engine.add_force_term(std::make_unique<PairDpd>(1.0, 3, table));
  install(cell, engine, p);
  engine.setup();
  for (int k = 0; k < 50; ++k)
    engine.step();
  std::vector<double> v;
  for (std::size_t id = 0; id < system.size(); ++id)
    {
      const auto i = system.index(static_cast<std::uint32_t>(id));
      v.insert(v.end(), {system.x[i], system.y[i], system.z[i], system.vx[i]});
    }
  for (const auto &e : cell.mesh.edges)
    v.insert(v.end(), {double(e[0]), double(e[1])});
  for (const auto &q : cell.mesh.dihedrals)
    v.insert(v.end(), {double(q[0]), double(q[1]), double(q[2]), double(q[3])});
  std::cout << "whole-cell fingerprint: " << std::hex << fingerprint(v) << std::dec << " ("
            << cell.links.size() << " links)\n";
}

// Not a check by itself: the default 1500-vertex sphere's positions and triangles, bit for bit.
TEST(WholeCellFingerprint, DefaultSphereMeshIsPrinted)
{
  const auto          mesh = sphere_mesh(8.0, 1500, Eigen::Vector3d(1, 2, 3));
  std::vector<double> v;
  for (const auto &x : mesh.positions)
    v.insert(v.end(), {x[0], x[1], x[2]});
  for (const auto &t : mesh.triangles)
    v.insert(v.end(), {double(t[0]), double(t[1]), double(t[2])});
  for (const auto &q : mesh.dihedrals)
    v.insert(v.end(), {double(q[0]), double(q[1]), double(q[2]), double(q[3])});
  std::cout << "sphere-mesh fingerprint: " << std::hex << fingerprint(v) << std::dec << "\n";
}

TEST(OpenMesh, CutOfAnIcosphereIsADisc)
{
  const MembraneMesh sphere = icosphere(8.0, 4, Eigen::Vector3d::Zero());
  const auto         cap    = sphere.cut(
      [](const Eigen::Vector3d &x) { return (x - Eigen::Vector3d(0, 0, 8)).norm() < 4.0; });
  const auto loops = cap.boundary_loops();
  std::cout << "icosphere cap: " << cap.n_vertices() << " vertices, " << cap.triangles.size()
            << " triangles, " << cap.boundary_edges.size() << " boundary edges\n";
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(cap.euler_characteristic(), 1);
  EXPECT_EQ(loops[0].size(), cap.boundary_edges.size());
  EXPECT_EQ(
      static_cast<std::size_t>(std::count(cap.on_boundary.begin(), cap.on_boundary.end(), true)),
      loops[0].size());
  // Every interior edge in two triangles, every boundary edge in one; a dihedral per interior
  // edge only.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
  for (const auto &t : cap.triangles)
    for (int e = 0; e < 3; ++e)
      ++uses[{std::min(t[e], t[(e + 1) % 3]), std::max(t[e], t[(e + 1) % 3])}];
  EXPECT_EQ(uses.size(), cap.edges.size());
  std::size_t interior = 0;
  for (const auto &e : cap.edges)
    {
      const int n = uses[{e[0], e[1]}];
      if (cap.on_boundary[e[0]] && cap.on_boundary[e[1]] && n == 1)
        continue;
      EXPECT_EQ(n, 2);
      ++interior;
    }
  EXPECT_EQ(cap.dihedrals.size(), interior);
  EXPECT_EQ(cap.edges.size() - cap.boundary_edges.size(), interior);
  for (const auto &x : cap.positions)
    EXPECT_LT((x - Eigen::Vector3d(0, 0, 8)).norm(), 4.0);
  // Keeping everything gives the closed sphere back.
  const auto all = sphere.cut([](const Eigen::Vector3d &) { return true; });
  EXPECT_TRUE(all.boundary_loops().empty());
  EXPECT_EQ(all.euler_characteristic(), 2);
  EXPECT_EQ(all.dihedrals, sphere.dihedrals);
}

TEST(OpenMesh, ClosedMeshStillThrowsOnANonManifoldInput)
{
  MembraneMesh mesh = icosphere(1.0, 1, Eigen::Vector3d::Zero());
  mesh.triangles.pop_back(); // a hole: three edges of one triangle
  EXPECT_THROW(mesh.build_topology(), std::runtime_error);
  EXPECT_NO_THROW(mesh.build_topology(true));
  EXPECT_EQ(mesh.boundary_loops().size(), 1u);
  EXPECT_EQ(mesh.boundary_loops()[0].size(), 3u);
  // An edge of three triangles, or two boundary loops through one vertex, is no open mesh either.
  MembraneMesh three = icosphere(1.0, 1, Eigen::Vector3d::Zero());
  three.positions.push_back(Eigen::Vector3d(2, 2, 2));
  const auto t = three.triangles[0];
  three.triangles.push_back({{t[0], t[1], static_cast<std::uint32_t>(three.positions.size() - 1)}});
  EXPECT_THROW(three.build_topology(), std::runtime_error);
  EXPECT_THROW(three.build_topology(true), std::runtime_error);
  MembraneMesh bowtie;
  bowtie.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  bowtie.triangles = {{{0, 1, 2}}, {{0, 3, 4}}};
  EXPECT_THROW(bowtie.build_topology(true), std::runtime_error);
  // cut() keeps one of the fans (the first of equal ones).
  const auto fan = bowtie.cut([](const Eigen::Vector3d &) { return true; });
  EXPECT_EQ(fan.triangles.size(), 1u);
  EXPECT_EQ(fan.n_vertices(), 3u);
  EXPECT_EQ(fan.euler_characteristic(), 1);
}

namespace
{
  /// The patch of the default cell (radius 8, Table 1 network) under a tip on the +z axis,
  /// R_patch 3, w 1, built once for the tests below (the fine sphere takes seconds).
  class CellPatchTest : public ::testing::Test
  {
  protected:
    static void
    SetUpTestSuite()
    {
      system                        = std::make_unique<ParticleSystem>(cell_species());
      cell_parameters               = WholeCellParameters();
      cell_parameters.centre        = Eigen::Vector3d(12, 12, 12);
      patch_parameters              = CellPatchParameters();
      patch_parameters.patch_radius = 3.0;
      patch_parameters.shell_width  = 1.0;
      const auto t0                 = std::chrono::steady_clock::now();
      patch =
          std::make_unique<CellPatch>(build_cell_patch(*system, cell_parameters, patch_parameters));
      build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    static void
    TearDownTestSuite()
    {
      patch.reset();
      system.reset();
    }

    static inline std::unique_ptr<ParticleSystem> system;
    static inline WholeCellParameters             cell_parameters;
    static inline CellPatchParameters             patch_parameters;
    static inline std::unique_ptr<CellPatch>      patch;
    static inline double                          build_seconds = 0;
  };
} // namespace

TEST_F(CellPatchTest, CapUnderTheTipIsAFineDisc)
{
  const MembraneMesh &mesh = patch->cell.mesh;
  const MeshQuality   q    = mesh_quality(mesh, Box({{24, 24, 24}}, {{false, false, false}}));
  std::cout << "patch built in " << build_seconds << " s (sphere of "
            << sphere_vertices_for_edge(8.0, 0.35) << " vertices cut); cap: " << q.report() << "\n";
  EXPECT_LE(patch->cell.mean_edge_length, 0.35);
  EXPECT_NEAR(q.edge_mean, patch->cell.mean_edge_length, 1e-12);
  EXPECT_GT(q.angle_min, 30 * M_PI / 180);
  EXPECT_EQ(mesh.boundary_loops().size(), 1u);
  EXPECT_EQ(mesh.euler_characteristic(), 1);
  // The cap is the sphere's within R_patch + w of c: its area ~ 2 pi R h, h = d^2 / (2 R).
  const double d = patch->outer_radius(), expected = M_PI * d * d;
  EXPECT_NEAR(q.area_mean * q.n_triangles / expected, 1.0, 0.08);
  const Eigen::Vector3d c = cell_parameters.centre + Eigen::Vector3d(0, 0, 8);
  EXPECT_NEAR((patch->centre - c).norm(), 0.0, 1e-12);
}

TEST_F(CellPatchTest, EveryParticleIsInTheRegionAndRecorded)
{
  const auto &net = *patch->cell.network;
  std::cout << "patch: " << patch->cell.mesh.n_vertices() << " membrane vertices, "
            << net.beads.size() << " beads in " << net.filaments.size() << " filaments (of "
            << patch->network_beads << " in " << patch->network_filaments << "), "
            << net.acps.size() << " ACPs (of " << patch->network_acps << "), "
            << net.acp_bonds.size() << " ACP bonds, " << net.torsions.size() << " torsions, "
            << patch->cell.links.size() << " membrane links\n";
  EXPECT_EQ(system->size(), patch->ids.size());
  EXPECT_EQ(patch->ids.size(), patch->cell.mesh.n_vertices() + net.beads.size() + net.acps.size());
  ASSERT_EQ(patch->reference_positions.size(), patch->ids.size());
  ASSERT_EQ(patch->distance.size(), patch->ids.size());
  for (std::size_t k = 0; k < patch->ids.size(); ++k)
    {
      const auto            i = system->index(patch->ids[k]);
      const Eigen::Vector3d x(system->x[i], system->y[i], system->z[i]);
      EXPECT_EQ(x, patch->reference_positions[k]);
      EXPECT_DOUBLE_EQ(patch->distance[k], (x - patch->centre).norm());
      EXPECT_LT(patch->distance[k], patch->outer_radius());
    }
  EXPECT_GT(net.beads.size(), 20u);
  EXPECT_GT(net.acps.size(), 5u);
  for (const auto &f : net.filaments)
    EXPECT_GE(f.size(), 2u);
  // Every kept bond joins kept particles of the right kinds.
  for (const auto &[acp, bead] : net.acp_bonds)
    {
      EXPECT_TRUE(std::count(net.acps.begin(), net.acps.end(), acp));
      EXPECT_TRUE(net.map.is_bead(bead));
    }
  for (const auto &t : net.torsions)
    for (const auto id : t)
      EXPECT_TRUE(net.map.is_bead(id));
  // Links: a cap vertex to a bead, each bead at most once, within the reach.
  EXPECT_GT(patch->cell.links.size(), 0u);
  std::set<std::uint32_t> linked_beads;
  const auto             &m = patch->cell.mesh.particle_id;
  for (const auto &[vertex, bead] : patch->cell.links)
    {
      EXPECT_TRUE(std::count(m.begin(), m.end(), vertex));
      EXPECT_TRUE(net.map.is_bead(bead));
      EXPECT_TRUE(linked_beads.insert(bead).second);
      const auto a = system->index(vertex), b = system->index(bead);
      EXPECT_LT(std::hypot(system->x[a] - system->x[b],
                           system->y[a] - system->y[b],
                           system->z[a] - system->z[b]),
                cell_parameters.link_reach);
    }
}

namespace
{
  double
  force_norm(const ParticleSystem &system, std::uint32_t id)
  {
    const auto i = system.index(id);
    return std::sqrt(std::pow(system.force.x(i), 2) + std::pow(system.force.y(i), 2) +
                     std::pow(system.force.z(i), 2));
  }
} // namespace

TEST_F(CellPatchTest, InstalledTermsGiveFiniteForcesAndAStressFreeMembrane)
{
  Engine::Parameters ep;
  ep.time_step = 5e-4;
  const Box box({{24, 24, 24}}, {{false, false, false}});
  {
    Engine          engine(*system, box, ep);
    CellPatch       local = *patch; // install writes term pointers; the fixture's patch stays bare
    const CellTerms terms = install_patch(local, engine, cell_parameters);
    EXPECT_EQ(terms.area, nullptr);
    EXPECT_EQ(terms.volume, nullptr);
    ASSERT_NE(terms.wlc, nullptr);
    ASSERT_NE(terms.bending, nullptr);
    ASSERT_NE(terms.viscous, nullptr);
    ASSERT_NE(terms.rupture, nullptr);
    ASSERT_NE(terms.link_bonds, nullptr);
    ASSERT_NE(terms.acp_bonds, nullptr);
    ASSERT_NE(terms.acp_kinetics, nullptr);
    ASSERT_NE(terms.link_kinetics, nullptr);
    EXPECT_EQ(terms.wlc->bonds().size(), local.cell.mesh.edges.size());
    EXPECT_EQ(terms.link_bonds->bonds().size(), local.cell.links.size());
    EXPECT_EQ(terms.acp_bonds->bonds().size(), local.cell.network->acp_bonds.size());
    for (const auto &term : engine.force_terms())
      {
        EXPECT_NE(term->name(), "membrane area");
        EXPECT_NE(term->name(), "membrane volume");
      }
    engine.setup();
    double largest = 0;
    for (const auto id : local.ids)
      {
        EXPECT_TRUE(std::isfinite(force_norm(*system, id)));
        largest = std::max(largest, force_norm(*system, id));
      }
    // The largest: the ACP angles, built at whatever angle the cross-link made (rest 90 deg), and
    // the membrane's thermal viscous-bond forces.
    std::cout << "as built, every term: largest force " << largest << "\n";
  }
  // Without the thermal viscous bonds, every membrane term starts stress-free: the interior
  // vertices (boundary ones too) feel nothing but rounding.
  WholeCellParameters cold = cell_parameters;
  cold.viscous.eta_m       = 0;
  Engine    engine(*system, box, ep);
  CellPatch local = *patch;
  install_patch(local, engine, cold);
  engine.setup();
  double      largest_interior = 0;
  const auto &mesh             = local.cell.mesh;
  for (std::size_t v = 0; v < mesh.n_vertices(); ++v)
    if (!mesh.on_boundary[v])
      largest_interior = std::max(largest_interior, force_norm(*system, mesh.particle_id[v]));
  std::cout << "as built, no viscous bonds: largest force on an interior membrane vertex "
            << largest_interior << "\n";
  EXPECT_LT(largest_interior, 1e-6);
}

TEST(CellPatchParameters, DeclaredParsedAndValidated)
{
  dealii::ParameterHandler prm;
  CellPatchParameters::declare_parameters(prm);
  // The coupling's handshake zone declares these two (coupling/handshake_zone.h).
  prm.enter_subsection("Coupling");
  prm.declare_entry("Patch radius", "3", dealii::Patterns::Double(0));
  prm.declare_entry("Handshake width", "2", dealii::Patterns::Double(0));
  prm.set("Patch radius", "2.5");
  prm.set("Handshake width", "0.75");
  prm.set("Patch edge length", "0.3");
  prm.leave_subsection();
  CellPatchParameters p;
  p.parse_parameters(prm);
  EXPECT_EQ(p.patch_radius, 2.5);
  EXPECT_EQ(p.shell_width, 0.75);
  EXPECT_EQ(p.edge_length, 0.3);
  EXPECT_NO_THROW(p.validate(8.0));
  auto path = [](const CellPatchParameters &q) {
    try
      {
        q.validate(8.0);
      }
    catch (const ParameterError &e)
      {
        return e.path();
      }
    return std::string();
  };
  CellPatchParameters whole = p;
  whole.patch_radius        = 16;
  EXPECT_EQ(path(whole), "Coupling/Patch radius");
  CellPatchParameters coarse = p;
  coarse.edge_length         = 2;
  EXPECT_EQ(path(coarse), "Coupling/Patch edge length");
  // 7582 vertices on radius 8 (equilateral 0.350) gave a mean edge of 0.3525: the count asks ~2 %
  // more.
  EXPECT_GT(sphere_vertices_for_edge(8.0, 0.35), 7582u * 1.015);
}

TEST(CellPatch, OffAxisPatchOfABareMembraneIsADiscInItsRegion)
{
  ParticleSystem      system(cell_species());
  WholeCellParameters p;
  p.radius       = 4.0;
  p.centre       = Eigen::Vector3d(6, 6, 6);
  p.cytoskeleton = false;
  CellPatchParameters pp;
  pp.centre_direction   = Eigen::Vector3d(1, 1, -1); // normalised by the builder
  pp.patch_radius       = 1.5;
  pp.shell_width        = 0.5;
  const CellPatch patch = build_cell_patch(system, p, pp);
  EXPECT_FALSE(patch.cell.network.has_value());
  EXPECT_NEAR((patch.centre - p.centre).norm(), p.radius, 1e-12);
  EXPECT_NEAR((patch.centre - p.centre).normalized().dot(Eigen::Vector3d(1, 1, -1).normalized()),
              1.0,
              1e-12);
  EXPECT_EQ(patch.cell.mesh.boundary_loops().size(), 1u);
  EXPECT_EQ(patch.cell.mesh.euler_characteristic(), 1);
  EXPECT_LE(patch.cell.mean_edge_length, 0.35);
  EXPECT_EQ(patch.ids.size(), patch.cell.mesh.n_vertices());
  for (const double d : patch.distance)
    EXPECT_LT(d, patch.outer_radius());
  std::cout << "off-axis bare patch: " << patch.cell.mesh.n_vertices() << " vertices, mean edge "
            << patch.cell.mean_edge_length << "\n";
}
