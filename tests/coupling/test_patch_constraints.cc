// The coupled cell's volume and area terms on the particle side (coupling/patch_volume.h,
// coupling/patch_area.h): on a closed membrane with weight one each is the membrane's own global
// term, whatever the origin; on a weighted open cap its forces are minus the gradient of its
// energy with the continuum's part held.

#include "../particles/membrane/membrane_fixture.h"

#include "coupling/patch_area.h"
#include "coupling/patch_volume.h"
#include "particles/membrane/membrane_area.h"
#include "particles/membrane/membrane_mesh.h"
#include "particles/membrane/membrane_volume.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

using namespace cellmech;
using namespace cellmech::particles;
using namespace cellmech::particles::testing;

namespace
{
  struct Sphere
  {
    ParticleSystem system{membrane_species()};
    Box            box{{{20, 20, 20}}, {{false, false, false}}};
    MembraneMesh   mesh;

    Sphere()
    {
      mesh = icosphere(1.5, 2, Eigen::Vector3d(10, 10, 10));
      mesh.add_to_system(system, 0);
      jiggle(system, 0.05, 3);
    }
  };

  coupling::HandshakeZone
  zone_around_pole(const double patch_radius, const double width, const double floor)
  {
    coupling::HandshakeZone z;
    z.centre       = Eigen::Vector3d(10, 10, 11.5);
    z.patch_radius = patch_radius;
    z.width        = width;
    z.floor        = floor;
    return z;
  }
  /// The sphere's triangles within 1.7 of the zone's patch.
  std::vector<std::array<std::uint32_t, 3>>
  cap_triangles(const Sphere &m, const coupling::HandshakeZone &zone)
  {
    std::vector<std::array<std::uint32_t, 3>> triangles;
    for (const auto &t : m.mesh.triangle_ids())
      {
        bool inside = true;
        for (const auto id : t)
          {
            const std::size_t i = m.system.index(id);
            inside =
                inside &&
                zone.distance(Eigen::Vector3d(m.system.x[i], m.system.y[i], m.system.z[i])) < 1.7;
          }
        if (inside)
          triangles.push_back(t);
      }
    return triangles;
  }
} // namespace

TEST(CoupledVolume, ClosedSurfaceOfWeightOneIsTheMembraneVolume)
{
  Sphere                m;
  const auto            zone = zone_around_pole(10, 1, 0);
  coupling::PatchVolume cap(
      m.mesh.triangle_ids(), m.system, m.box, zone, Eigen::Vector3d(9.6, 10.3, 10.2), 7500);
  MembraneVolume::Parameters p;
  p.target_volume = 13;
  MembraneVolume closed(m.mesh, m.system, m.box, p);
  cap.set_target(13);
  jiggle(m.system, 0.08, 4);
  const auto a    = evaluate(cap, m.system, m.box);
  const auto b    = evaluate(closed, m.system, m.box);
  double     diff = 0, norm = 0;
  for (std::size_t k = 0; k < a.f.size(); ++k)
    {
      diff = std::max(diff, std::abs(a.f[k] - b.f[k]));
      norm = std::max(norm, std::abs(b.f[k]));
    }
  const double v_cap = cap.patch_part(m.system, m.box), v = closed.volume(m.system, m.box);
  std::cout << "closed sphere, weight 1, origin off centre: volume " << v_cap << " against " << v
            << " (relative " << std::abs(v_cap - v) / v
            << "), max |F - F_membrane| / max |F| = " << diff / norm << ", energy " << a.energy
            << " against " << b.energy << "\n";
  EXPECT_LT(std::abs(v_cap - v), 1e-12 * v);
  EXPECT_GT(norm, 1.0);
  EXPECT_LT(diff, 1e-9 * norm);
  EXPECT_NEAR(a.energy, b.energy, 1e-9 * b.energy);
}

TEST(CoupledVolume, ForceOnAWeightedCapIsMinusTheEnergyGradient)
{
  Sphere m;
  // A cap of the sphere around its top pole, weights falling from 1 to the floor 0.3 across the
  // shell: the continuum's part (3.2) is held, V0 = 4.
  const auto            zone      = zone_around_pole(0.9, 0.8, 0.3);
  const auto            triangles = cap_triangles(m, zone);
  coupling::PatchVolume cap(triangles, m.system, m.box, zone, Eigen::Vector3d(10, 10, 10), 7500);
  cap.set_target(4);
  cap.set_continuum_part(3.2, 0, 0, false);
  jiggle(m.system, 0.08, 5);
  const auto   e0    = evaluate(cap, m.system, m.box);
  const auto   check = check_gradient(cap, m.system, m.box, e0);
  const double error = check.error;
  const double norm  = check.norm2;
  std::cout << "weighted cap of " << triangles.size() << " triangles: V_p "
            << cap.patch_part(m.system, m.box) << ", pressure " << cap.last_pressure()
            << ", |F - F_fd| / |F_fd| = " << error << "\n";
  EXPECT_GT(triangles.size(), 20u);
  EXPECT_GT(norm, 1e-6);
  EXPECT_LT(error, 1e-6);
}

TEST(CoupledArea, ClosedSurfaceOfWeightOneIsTheMembraneGlobalAreaTerm)
{
  Sphere              m;
  const auto          zone = zone_around_pole(10, 1, 0);
  coupling::PatchArea cap(
      m.mesh.triangle_ids(), m.system, m.box, zone, Eigen::Vector3d(10, 10, 10), 7500);
  MembraneArea::Parameters p;
  p.kd = 0;
  MembraneArea closed(m.mesh, m.system, m.box, p);
  cap.set_target(closed.target_area());
  jiggle(m.system, 0.08, 4);
  const auto a    = evaluate(cap, m.system, m.box);
  const auto b    = evaluate(closed, m.system, m.box);
  double     diff = 0, norm = 0, net[3] = {0, 0, 0};
  for (std::size_t k = 0; k < a.f.size(); ++k)
    {
      diff = std::max(diff, std::abs(a.f[k] - b.f[k]));
      norm = std::max(norm, std::abs(b.f[k]));
      net[k % 3] += a.f[k];
    }
  const double a_cap = cap.patch_part(m.system, m.box), area = closed.area(m.system, m.box);
  std::cout << "closed sphere, weight 1: area " << a_cap << " against " << area << " (relative "
            << std::abs(a_cap - area) / area
            << "), max |F - F_membrane| / max |F| = " << diff / norm << ", energy " << a.energy
            << " against " << b.energy << ", net force " << std::hypot(net[0], net[1], net[2])
            << "\n";
  EXPECT_LT(std::abs(a_cap - area), 1e-12 * area);
  EXPECT_GT(norm, 1.0);
  EXPECT_LT(diff, 1e-9 * norm);
  EXPECT_NEAR(a.energy, b.energy, 1e-9 * b.energy);
  EXPECT_LT(std::hypot(net[0], net[1], net[2]), 1e-9 * norm);
}

TEST(CoupledArea, ForceOnAWeightedCapIsMinusTheEnergyGradientAndBalances)
{
  Sphere m;
  // The cap of the volume test, the continuum's part of the area (20) held, A0 = 24.
  const auto          zone      = zone_around_pole(0.9, 0.8, 0.3);
  const auto          triangles = cap_triangles(m, zone);
  coupling::PatchArea cap(triangles, m.system, m.box, zone, Eigen::Vector3d(10, 10, 10), 7500);
  cap.set_target(24);
  cap.set_continuum_part(20, 0, 0, false);
  jiggle(m.system, 0.08, 5);
  const auto e0     = evaluate(cap, m.system, m.box);
  const auto check  = check_gradient(cap, m.system, m.box, e0);
  double     net[3] = {0, 0, 0}, norm = 0;
  for (std::size_t k = 0; k < e0.f.size(); ++k)
    {
      net[k % 3] += e0.f[k];
      norm = std::max(norm, std::abs(e0.f[k]));
    }
  std::cout << "weighted cap of " << triangles.size() << " triangles: A_p "
            << cap.patch_part(m.system, m.box) << ", tension " << cap.last_pressure()
            << ", |F - F_fd| / |F_fd| = " << check.error
            << ", |net force| / max |F| = " << std::hypot(net[0], net[1], net[2]) / norm << "\n";
  EXPECT_GT(triangles.size(), 20u);
  EXPECT_GT(check.norm2, 1e-6);
  EXPECT_LT(check.error, 1e-6);
  EXPECT_LT(std::hypot(net[0], net[1], net[2]), 1e-10 * norm);
}

namespace
{
  /// Force blending weighs the force on each corner by alpha at its position as built: on a
  /// weighted cap each particle's force is alpha(X_i) times that of the cap of weight one under
  /// the same conjugate (pressure, tension). Energy blending (alpha at the centroids) is not.
  template <typename Term>
  void
  expect_corner_weighted(const char *what, const double k, const double other_part, double target)
  {
    Sphere                m;
    const auto            zone      = zone_around_pole(0.9, 0.8, 0.3);
    const auto            whole     = zone_around_pole(10, 1, 0);
    const auto            triangles = cap_triangles(m, zone);
    const Eigen::Vector3d o(10, 10, 10);
    Term                  force(triangles, m.system, m.box, zone, o, k, Blending::force);
    Term                  energy(triangles, m.system, m.box, zone, o, k, Blending::energy);
    Term                  unweighted(triangles, m.system, m.box, whole, o, k);
    std::vector<double>   alpha(m.system.size());
    for (std::size_t i = 0; i < m.system.size(); ++i)
      alpha[i] = zone.alpha(Eigen::Vector3d(m.system.x[i], m.system.y[i], m.system.z[i]));
    jiggle(m.system, 0.08, 5);
    for (Term *t : {&force, &energy})
      {
        t->set_target(target);
        t->set_continuum_part(other_part, 0, 0, false);
      }
    // The same conjugate for the cap of weight one: its continuum part makes up the difference
    // of the measures.
    unweighted.set_target(target);
    unweighted.set_continuum_part(other_part + force.patch_part(m.system, m.box) -
                                      unweighted.patch_part(m.system, m.box),
                                  0,
                                  0,
                                  false);
    const auto f = evaluate(force, m.system, m.box), e = evaluate(energy, m.system, m.box),
               u      = evaluate(unweighted, m.system, m.box);
    double force_diff = 0, energy_diff = 0, norm = 0;
    for (std::size_t k3 = 0; k3 < f.f.size(); ++k3)
      {
        const double expected = alpha[k3 / 3] * u.f[k3];
        force_diff            = std::max(force_diff, std::abs(f.f[k3] - expected));
        energy_diff           = std::max(energy_diff, std::abs(e.f[k3] - expected));
        norm                  = std::max(norm, std::abs(expected));
      }
    std::cout << what << ", force blending: conjugate " << force.last_pressure() << " against "
              << unweighted.last_pressure()
              << ", max |F - alpha(X_i) F_1| / max |F| = " << force_diff / norm
              << " (energy blending " << energy_diff / norm << ")\n";
    EXPECT_EQ(force.blending(), Blending::force);
    EXPECT_NEAR(force.last_pressure(),
                unweighted.last_pressure(),
                1e-12 * std::abs(unweighted.last_pressure()));
    EXPECT_NEAR(force.last_patch_part(), energy.last_patch_part(), 0.0);
    EXPECT_GT(norm, 1e-3);
    // The forces are summed in the engine's fixed point (unit 2^-32): a few units apart.
    EXPECT_LT(force_diff, 8 * std::ldexp(1.0, -32) + 1e-12 * norm);
    EXPECT_GT(energy_diff, 1e-3 * norm);
  }
} // namespace

TEST(CoupledVolume, ForceBlendingWeighsEachCorner)
{
  expect_corner_weighted<coupling::PatchVolume>("volume", 7500, 3.2, 4);
}

TEST(CoupledArea, ForceBlendingWeighsEachCornerAndNoLongerBalances)
{
  expect_corner_weighted<coupling::PatchArea>("area", 7500, 20, 24);
  Sphere                    m;
  const auto                zone = zone_around_pole(0.9, 0.8, 0.3);
  const coupling::PatchArea force(cap_triangles(m, zone),
                                  m.system,
                                  m.box,
                                  zone,
                                  Eigen::Vector3d(10, 10, 10),
                                  7500,
                                  Blending::force);
  EXPECT_FALSE(force.conserves_momentum());
}
