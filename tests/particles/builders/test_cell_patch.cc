// The particle patch of a whole cell (particles/builders/cell_patch.h): open membrane meshes (cut,
// boundary loops, Euler characteristic), the fine cap under the tool, the cytoskeleton of the
// region, and the patch's force terms on the as-built state.

#include "particles/builders/whole_cell.h"
#include "particles/engine.h"
#include "particles/forces/pair_dpd.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <iostream>
#include <memory>

using namespace cellmech::particles;

namespace
{
  SpeciesTable
  cell_species()
  {
    SpeciesTable s;
    s.add("membrane", 1.0);
    s.add("actin", 1.0);
    s.add("acp", 1.0);
    return s;
  }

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
  ParticleSystem      system(cell_species());
  WholeCellParameters p;
  p.radius                = 3.0;
  p.vertices              = 200;
  p.network.n_beads       = 120;
  p.network.n_acps        = 40;
  p.centre                = Eigen::Vector3d(5, 5, 5);
  p.link_reach            = 1.5;
  WholeCell          cell = build_whole_cell(system, p);
  Engine::Parameters ep;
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
