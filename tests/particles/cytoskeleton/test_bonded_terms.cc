// Force-style tests of the network's bonded terms (bonds, angles, ACP torsion), in the manner of
// tests/particles/forces/test_pair_dpd.cc: F = -grad U by central differences, zero net force and
// torque, virial = sum x (x) F, stored references, degenerate angles, and checkpoint + restart.

#include "../fluid_fixture.h"
#include "../reference_file.h"
#include "network_fixture.h"

#include "particles/engine.h"
#include "particles/forces/pair_dpd.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>

using namespace cellmech::particles;
using namespace cellmech::particles::cytoskeleton;
using cellmech::particles::testing::add_small_network;
using cellmech::particles::testing::by_id;
using cellmech::particles::testing::network_species;
using cellmech::particles::testing::ReferenceFile;
using cellmech::particles::testing::SmallNetworkTerms;

namespace
{
  /// A system of the small network and an engine holding the terms picked by `which` (bit mask:
  /// 1 filament bonds, 2 acp bonds, 4 filament angles, 8 acp angles, 16 torsion).
  struct Rig
  {
    ParticleSystem          system{network_species()};
    std::unique_ptr<Engine> engine;

    explicit Rig(unsigned which, std::uint32_t seed = 7, double jitter = 0.04, bool dpd = false)
    {
      add_small_network(system, seed, jitter);
      Engine::Parameters p;
      p.time_step = 1e-4;
      p.seed      = seed;
      engine      = std::make_unique<Engine>(system, Box({{4, 4, 4}}, {{true, true, true}}), p);
      SmallNetworkTerms t;
      if (which & 1)
        engine->add_force_term(std::move(t.filament_bonds));
      if (which & 2)
        engine->add_force_term(std::move(t.acp_bonds));
      if (which & 4)
        engine->add_force_term(std::move(t.filament_angles));
      if (which & 8)
        engine->add_force_term(std::move(t.acp_angles));
      if (which & 16)
        engine->add_force_term(std::move(t.torsion));
      if (dpd)
        // Table 2: actin/ACP pairs 100/65/0.25.
        engine->add_force_term(std::make_unique<PairDpd>(
            1.0, 2, std::vector<DpdCoefficients>(4, DpdCoefficients{100, 65, 0.25})));
      engine->setup();
    }

    double
    energy()
    {
      Observables obs;
      engine->observe_now(obs);
      return obs.total.potential.energy;
    }
  };

  /// max_i |F_i - F_fd,i| / max_i |F_fd,i| over the particles, F_fd by central differences of the
  /// engine's own energy tally.
  double
  gradient_error(Rig &rig, double h = 1e-6)
  {
    ParticleSystem &s = rig.system;
    rig.energy();
    std::vector<double> f(3 * s.size());
    for (std::size_t i = 0; i < s.size(); ++i)
      f[3 * i] = s.force.x(i), f[3 * i + 1] = s.force.y(i), f[3 * i + 2] = s.force.z(i);
    double diff = 0, scale = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
      for (int d = 0; d < 3; ++d)
        {
          std::vector<double> &c    = d == 0 ? s.x : d == 1 ? s.y : s.z;
          const double         keep = c[i];
          c[i]                      = keep + h;
          const double up           = rig.energy();
          c[i]                      = keep - h;
          const double down         = rig.energy();
          c[i]                      = keep;
          const double fd           = -(up - down) / (2 * h);
          diff                      = std::max(diff, std::abs(fd - f[3 * i + d]));
          scale                     = std::max(scale, std::abs(fd));
        }
    rig.energy();
    return diff / scale;
  }
} // namespace

TEST(CytoskeletonTerms, ForceIsMinusGradientOfEnergy)
{
  const char *names[] = {
      "filament bonds", "acp bonds", "filament angles", "acp angles", "acp torsion"};
  for (unsigned t = 0; t < 5; ++t)
    for (const std::uint32_t seed : {3u, 11u})
      {
        Rig          rig(1u << t, seed, 0.05);
        const double e = gradient_error(rig);
        std::cout << names[t] << " (seed " << seed << "): max |F - F_fd| / max |F_fd| = " << e
                  << ", U = " << rig.energy() << '\n';
        EXPECT_LE(e, 1e-5) << names[t];
      }
}

TEST(CytoskeletonTerms, NetForceAndTorqueVanishVirialIsSumOfXF)
{
  Rig         rig(31, 5, 0.05);
  Observables obs;
  rig.engine->observe_now(obs);
  const ParticleSystem &s   = rig.system;
  Eigen::Vector3d       net = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
  double                fmax     = 0;
  double                w[6]     = {0, 0, 0, 0, 0, 0};
  const int             ab[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  for (std::size_t i = 0; i < s.size(); ++i)
    {
      // The network sits inside the box without crossing it: positions are unwrapped.
      const Eigen::Vector3d x(s.x[i], s.y[i], s.z[i]), f(s.force.x(i), s.force.y(i), s.force.z(i));
      net += f;
      torque += x.cross(f);
      fmax = std::max(fmax, f.norm());
      for (int c = 0; c < 6; ++c)
        w[c] += x[ab[c][0]] * f[ab[c][1]];
    }
  std::cout << "max |F_i| = " << fmax << ", |sum F| = " << net.norm()
            << ", |sum x x F| = " << torque.norm() << '\n';
  // Each force is rounded to 2^-32 on its own, so the sums vanish to a few 1e-10 times n.
  EXPECT_LE(net.norm(), 1e-8);
  EXPECT_LE(torque.norm(), 1e-8 * std::max(1.0, fmax));
  for (int c = 0; c < 6; ++c)
    EXPECT_NEAR(obs.total.potential.conservative[c], w[c], 1e-7 * std::max(1.0, std::abs(w[c])))
        << "virial component " << c;
}

TEST(CytoskeletonTerms, ReferenceEnergyForcesVirialThenStepsAndRestart)
{
  namespace fs = std::filesystem;
  ReferenceFile ref(fs::path(CELLMECH_TEST_REFERENCE_DIR) / "cytoskeleton_terms.txt");
  Rig           rig(31, 9, 0.04, true);
  auto          record = [&](const std::string &prefix) {
    Observables obs;
    rig.engine->observe_now(obs);
    for (const auto &[term, e] : obs.term_energy)
      {
        std::string key = prefix + "energy_" + term;
        for (auto &ch : key)
          if (ch == ' ')
            ch = '_';
        ref.check(key, e, 1e-7);
      }
    for (int c = 0; c < 6; ++c)
      ref.check(prefix + "virial_conservative_" + std::to_string(c),
                obs.total.potential.conservative[c],
                1e-6);
    for (std::uint32_t id = 0; id < rig.system.size(); ++id)
      {
        const auto i = rig.system.index(id);
        ref.check(prefix + "fx_" + std::to_string(id), rig.system.force.x(i), 1e-6);
        ref.check(prefix + "fy_" + std::to_string(id), rig.system.force.y(i), 1e-6);
        ref.check(prefix + "fz_" + std::to_string(id), rig.system.force.z(i), 1e-6);
      }
  };
  record("init_");
  for (int step = 0; step < 50; ++step)
    rig.engine->step();
  const fs::path checkpoint = fs::temp_directory_path() / "cellmech_cytoskeleton_terms.h5";
  rig.engine->write_checkpoint(checkpoint);
  for (int step = 0; step < 50; ++step)
    rig.engine->step();
  record("run_");

  Rig restarted(31, 9, 0.04, true);
  restarted.engine->read_checkpoint(checkpoint);
  for (int step = 0; step < 50; ++step)
    restarted.engine->step();
  EXPECT_TRUE(by_id(restarted.system, restarted.system.x) == by_id(rig.system, rig.system.x));
  EXPECT_TRUE(by_id(restarted.system, restarted.system.vy) == by_id(rig.system, rig.system.vy));
  fs::remove(checkpoint);
  ref.finish();
}

TEST(CytoskeletonTerms, AnglesAreSafeAtZeroAndPi)
{
  const double k = 350;
  double       fa[3], fb[3], fc[3];
  auto         finite_and_bounded = [&](double theta0, const double u[3], const double v[3]) {
    const double e   = AngleHarmonic::angle_forces(k, theta0, u, v, fa, fb, fc);
    const double lu  = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    const double fan = std::sqrt(fa[0] * fa[0] + fa[1] * fa[1] + fa[2] * fa[2]);
    for (int d = 0; d < 3; ++d)
      {
        EXPECT_TRUE(std::isfinite(fa[d]) && std::isfinite(fb[d]) && std::isfinite(fc[d]));
        EXPECT_NEAR(fa[d] + fb[d] + fc[d], 0, 1e-9);
      }
    // |F_a| = 2 k |theta - theta0| / |u| at most (|cos theta u^ - v^| = sin theta).
    EXPECT_LE(fan, 2 * k * M_PI / lu * (1 + 1e-9));
    return std::make_pair(e, fan);
  };
  // Exactly straight, theta0 = pi: the minimum; zero force.
  {
    const double u[3] = {0.25, 0, 0}, v[3] = {-0.25, 0, 0};
    const auto [e, f] = finite_and_bounded(M_PI, u, v);
    EXPECT_EQ(e, 0);
    EXPECT_EQ(f, 0);
  }
  // Nearly straight: the force is the analytic limit 2k (pi - theta)/|u| (restoring).
  for (const double eps : {1e-4, 1e-7, 1e-10})
    {
      const double u[3] = {0.25, 0, 0}, v[3] = {-0.25 * std::cos(eps), 0.25 * std::sin(eps), 0};
      const auto [e, f] = finite_and_bounded(M_PI, u, v);
      EXPECT_NEAR(e, k * eps * eps, 1e-6 * k * eps * eps);
      EXPECT_NEAR(f, 2 * k * eps / 0.25, 1e-5 * 2 * k * eps / 0.25) << "eps " << eps;
    }
  // Folded back (theta = 0) with theta0 = pi, and straight with theta0 = pi/2 (ACP angle):
  // maxima or undefined directions; finite and bounded.
  {
    const double u[3] = {0.25, 0, 0}, v[3] = {0.2, 0, 0};
    finite_and_bounded(M_PI, u, v);
    const double w[3] = {-0.2, 0, 0};
    finite_and_bounded(0.5 * M_PI, u, w);
    const double z[3] = {0.2, 1e-12, 0};
    finite_and_bounded(M_PI, u, z);
  }
}

TEST(CytoskeletonTerms, TorsionIsSafeNearCollinearArms)
{
  const double k = 470, taper = DihedralTorsion::default_taper;
  double       f[4][3];
  // Arm a at angle alpha from the axis b; alpha -> 0 is the degenerate dihedral, where the
  // untapered eq 8 force grows like 1/sin alpha. Tapered, the force stays finite and goes to zero
  // at the degeneracy; inside the taper it is at most ~4 g_max (g = 1 - cos(phi - phi0) <= 2) times
  // the eq 8 force at the taper's edge, since |dw/ds| |ds/dx| ~ (2/s_c) 2 sqrt(s_c)/|a|.
  auto max_force = [&](double alpha_deg, double &energy) {
    const double alpha = alpha_deg * M_PI / 180;
    const double a[3]  = {0.2 * std::cos(alpha), 0.2 * std::sin(alpha), 0};
    const double b[3]  = {0.4, 0, 0};
    const double c[3]  = {0.1, 0, 0.2};
    energy             = DihedralTorsion::torsion_forces(k, 1.0, taper, a, b, c, f);
    double fmax        = 0;
    for (int m = 0; m < 4; ++m)
      for (int d = 0; d < 3; ++d)
        {
          EXPECT_TRUE(std::isfinite(f[m][d])) << alpha_deg;
          fmax = std::max(fmax, std::abs(f[m][d]));
        }
    EXPECT_TRUE(std::isfinite(energy));
    return fmax;
  };
  double e = 0, outside = 0, inside = 0;
  for (double alpha = 10.5; alpha <= 40; alpha += 0.5)
    outside = std::max(outside, max_force(alpha, e));
  for (double alpha = 0.01; alpha <= 10.5; alpha += 0.01)
    inside = std::max(inside, max_force(alpha, e));
  const double near0 = max_force(1e-3, e), at0 = max_force(0, e);
  std::cout << "torsion, arm 10.5-40 deg from the axis: max |F| = " << outside
            << "; 0.01-10.5 deg (taper): max |F| = " << inside << "; at 1e-3 deg: " << near0
            << "; collinear: " << at0 << '\n';
  EXPECT_LE(inside, 8 * outside);
  EXPECT_LE(near0, 1e-2 * outside);
  EXPECT_EQ(at0, 0);
  // Inside the taper F = -grad U still holds: central differences on the closed form.
  const double a0[3] = {0.2 * std::cos(0.1), 0.2 * std::sin(0.1), 0.01}, b0[3] = {0.4, 0.02, 0},
               c0[3] = {0.1, -0.05, 0.2};
  double x[4][3];
  for (int d = 0; d < 3; ++d)
    {
      x[0][d] = 0;
      x[1][d] = a0[d];
      x[2][d] = a0[d] + b0[d];
      x[3][d] = a0[d] + b0[d] + c0[d];
    }
  auto energy_of = [&](double p[4][3], double g[4][3]) {
    double a[3], b[3], c[3];
    for (int d = 0; d < 3; ++d)
      a[d] = p[1][d] - p[0][d], b[d] = p[2][d] - p[1][d], c[d] = p[3][d] - p[2][d];
    return DihedralTorsion::torsion_forces(k, 1.0, taper, a, b, c, g);
  };
  double g[4][3], scratch[4][3];
  energy_of(x, g);
  double err = 0, scale = 0;
  for (int m = 0; m < 4; ++m)
    for (int d = 0; d < 3; ++d)
      {
        const double keep = x[m][d], h = 1e-7;
        x[m][d]           = keep + h;
        const double up   = energy_of(x, scratch);
        x[m][d]           = keep - h;
        const double down = energy_of(x, scratch);
        x[m][d]           = keep;
        err               = std::max(err, std::abs(-(up - down) / (2 * h) - g[m][d]));
        scale             = std::max(scale, std::abs(g[m][d]));
      }
  std::cout << "inside the taper: max |F - F_fd| / max |F| = " << err / scale << '\n';
  EXPECT_LE(err / scale, 1e-5);
}

TEST(CytoskeletonTerms, TorsionIsSafeWhenTheCrossLinkedBeadsMeet)
{
  // The axis b = x_b2 - x_b1 -> 0 (the two cross-linked beads meet): the untapered gradient on b1,
  // b2 grows like 1/|b| (this blew up the Table 1 network: 5.4e5 on one bead). With the axis
  // taper w_b(|b|^2 / b_c^2) the force stays bounded and vanishes with |b|; F = -grad U holds
  // inside the taper, and outside it (|b| >= b_c) the term is eq 8 unchanged.
  const double k = 470, taper = DihedralTorsion::default_taper,
               bc   = DihedralTorsion::default_axis_cutoff;
  const double a[3] = {0.05, 0.24, 0.02}, c[3] = {0.03, -0.1, 0.22};
  auto         max_force = [&](double length, double &energy) {
    const double b[3] = {length * 0.8, length * 0.36, length * 0.48};
    double       f[4][3];
    energy      = DihedralTorsion::torsion_forces(k, 0.3, taper, a, b, c, f, bc);
    double fmax = 0;
    for (int m = 0; m < 4; ++m)
      for (int d = 0; d < 3; ++d)
        {
          EXPECT_TRUE(std::isfinite(f[m][d])) << length;
          fmax = std::max(fmax, std::abs(f[m][d]));
        }
    return fmax;
  };
  double e = 0, outside = 0, inside = 0;
  for (double l = bc; l <= 0.4; l += 0.005)
    outside = std::max(outside, max_force(l, e));
  for (double l = 1e-4; l < bc; l += 1e-4)
    inside = std::max(inside, max_force(l, e));
  const double tiny = max_force(1e-6, e);
  std::cout << "torsion, axis 0.1-0.4: max |F| = " << outside
            << "; axis 1e-4-0.1 (taper): max |F| = " << inside << "; at |b| = 1e-6: " << tiny
            << '\n';
  EXPECT_LE(inside, 4 * outside);
  EXPECT_LE(tiny, 1e-3 * outside);
  // Outside the cutoff the default and a tiny cutoff give the same term.
  {
    const double b[3] = {0.2, 0.05, 0.1};
    double       f1[4][3], f2[4][3];
    const double e1 = DihedralTorsion::torsion_forces(k, 0.3, taper, a, b, c, f1, bc);
    const double e2 = DihedralTorsion::torsion_forces(k, 0.3, taper, a, b, c, f2, 1e-6);
    EXPECT_EQ(e1, e2);
    for (int m = 0; m < 4; ++m)
      for (int d = 0; d < 3; ++d)
        EXPECT_EQ(f1[m][d], f2[m][d]);
  }
  // F = -grad U inside the axis taper, central differences.
  const double b0[3] = {0.04, 0.02, 0.03};
  double       x[4][3];
  for (int d = 0; d < 3; ++d)
    {
      x[0][d] = 0;
      x[1][d] = a[d];
      x[2][d] = a[d] + b0[d];
      x[3][d] = a[d] + b0[d] + c[d];
    }
  auto energy_of = [&](double p[4][3], double g[4][3]) {
    double aa[3], bb[3], cc[3];
    for (int d = 0; d < 3; ++d)
      aa[d] = p[1][d] - p[0][d], bb[d] = p[2][d] - p[1][d], cc[d] = p[3][d] - p[2][d];
    return DihedralTorsion::torsion_forces(k, 0.3, taper, aa, bb, cc, g, bc);
  };
  double g[4][3], scratch[4][3];
  energy_of(x, g);
  double err = 0, scale = 0;
  for (int m = 0; m < 4; ++m)
    for (int d = 0; d < 3; ++d)
      {
        const double keep = x[m][d], h = 1e-7;
        x[m][d]           = keep + h;
        const double up   = energy_of(x, scratch);
        x[m][d]           = keep - h;
        const double down = energy_of(x, scratch);
        x[m][d]           = keep;
        err               = std::max(err, std::abs(-(up - down) / (2 * h) - g[m][d]));
        scale             = std::max(scale, std::abs(g[m][d]));
      }
  std::cout << "inside the axis taper: max |F - F_fd| / max |F| = " << err / scale << '\n';
  EXPECT_LE(err / scale, 1e-5);
}
