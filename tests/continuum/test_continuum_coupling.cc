// The coupling calls of the viscoelastic solid (issue 16): the point map kept between transfer
// calls, fixed windows against one advance_to, the per-cell material weight, contacts switched
// on and off, and the FE checkpoint. Figures are printed on rank 0 ("[measure] ...").
#include "continuum/viscoelastic_solid.h"
#include "measure.h"

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <random>
#include <sstream>

using namespace cellmech::continuum;
using namespace cellmech::continuum::testing;

namespace
{
  Vec3
  zero(const Vec3 &, double)
  {
    return {0, 0, 0};
  }

  // A locally refined viscoelastic block clamped at the bottom: the coupled runs' set-up.
  Parameters
  coupled_block(const unsigned int global_refinements)
  {
    Parameters p;
    p.geometry.subdivisions            = {2, 2, 2};
    p.geometry.global_refinements      = global_refinements;
    p.geometry.refinement_center       = {0.3, 0.6, 0.7};
    p.geometry.refinement_radius       = 0.2;
    p.geometry.local_refinements       = 1;
    p.material.long_term_shear_modulus = 1.0;
    p.material.branches                = {{0.5, 0.2}};
    p.linear_solver.tolerance          = 1e-10;
    return p;
  }

  std::vector<Vec3>
  random_points(const std::size_t n, const unsigned int seed)
  {
    std::mt19937                           gen(seed);
    std::uniform_real_distribution<double> d(0.05, 0.95);
    std::vector<Vec3>                      pts(n);
    for (auto &x : pts)
      x = {d(gen), d(gen), d(gen)};
    return pts;
  }

  // The solver's J^-1 inverts the finite-difference Jacobian of the residual, at alpha = inf and
  // 20, on the locally refined block clamped at the bottom with a surface membrane on top:
  // `before` configures the solid before setup(), `after` after it; `what` names the figures.
  void
  expect_newton_matrix_is_the_jacobian(const std::string                              &what,
                                       const std::function<void(ViscoelasticSolid &)> &before,
                                       const std::function<void(ViscoelasticSolid &)> &after)
  {
    for (const double a : {std::numeric_limits<double>::infinity(), 20.0})
      {
        Parameters p           = coupled_block(1);
        p.linear_solver.solver = "direct";
        ViscoelasticSolid solid(p, MPI_COMM_WORLD);
        solid.add_dirichlet(4, {true, true, true}, zero, false);
        solid.set_surface_membrane(5, 0.3, 0.8);
        before(solid);
        solid.setup();
        after(solid);
        const double error = solid.jacobian_consistency_error(a, 1e-6, 7);
        measure(what + ", alpha = " + sci(a) +
                ": |J^-1 (FD Jacobian v) - v| / |v| = " + sci(error));
        EXPECT_LT(error, 1e-6);
      }
  }

  /// A volume shared with another body, its stiffness large against the material's.
  void
  share_a_volume(ViscoelasticSolid &solid)
  {
    solid.set_volume_coupling(
        [](const Vec3 &x) { return 0.5 + 0.5 * x[0]; }, {0.5, 0.5, 0.5}, 40.0);
    solid.set_volume_coupling_state(0.3, 1.0);
  }

  double
  max_abs_diff(const std::vector<Vec3> &a, const std::vector<Vec3> &b, double &norm)
  {
    double diff = 0;
    norm        = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
      for (unsigned int d = 0; d < 3; ++d)
        {
          diff = std::max(diff, std::abs(a[i][d] - b[i][d]));
          norm = std::max(norm, std::abs(b[i][d]));
        }
    return diff;
  }
} // namespace

TEST(ContinuumTransfer, PointMapIsSearchedOnlyWhenPointsChange)
{
  Parameters p = coupled_block(1);
  p.material.branches.clear();
  ViscoelasticSolid solid(p, MPI_COMM_WORLD);
  solid.setup();
  solid.interpolate_displacement([](const Vec3 &x, double) {
    return Vec3{std::sin(3 * x[0]) * x[1], std::cos(2 * x[1] + x[2]), x[0] * x[2] * x[2]};
  });
  const auto        pts = random_points(30, 5);
  std::vector<Vec3> forces(pts.size(), Vec3{0.01, 0, -0.02});
  EXPECT_EQ(solid.point_searches(), 0u);
  solid.apply_point_forces(pts, forces);
  EXPECT_EQ(solid.point_searches(), 1u);
  const auto first = solid.evaluate(pts);
  for (unsigned int k = 0; k < 3; ++k)
    {
      solid.apply_point_forces(pts, forces);
      const auto again = solid.evaluate(pts);
      EXPECT_EQ(again.displacement, first.displacement);
    }
  const unsigned long same = solid.point_searches();
  EXPECT_EQ(same, 1u);

  // Points that move a little stay in their cells: re-mapped there, no search; the values are
  // those a fresh search gives.
  auto moved = pts;
  for (auto &x : moved)
    x[0] += 1e-7;
  const auto          shifted     = solid.evaluate(moved);
  const unsigned long after_shift = solid.point_searches();
  EXPECT_EQ(after_shift, 1u);
  ViscoelasticSolid fresh(p, MPI_COMM_WORLD);
  fresh.setup();
  fresh.interpolate_displacement([](const Vec3 &x, double) {
    return Vec3{std::sin(3 * x[0]) * x[1], std::cos(2 * x[1] + x[2]), x[0] * x[2] * x[2]};
  });
  double     norm = 0;
  const auto diff = max_abs_diff(shifted.displacement, fresh.evaluate(moved).displacement, norm);
  EXPECT_LT(diff, 1e-13 * norm);

  // Points elsewhere: one search.
  const auto other = random_points(30, 6);
  solid.evaluate(other);
  const unsigned long after_change = solid.point_searches();
  EXPECT_EQ(after_change, 2u);
  solid.apply_point_forces(other, forces);
  EXPECT_EQ(solid.point_searches(), 2u);
  measure("point map: searches after 1 + 3 x (apply + evaluate) on the same 30 points " +
          std::to_string(same) + ", after a 1e-7 shift " + std::to_string(after_shift) +
          " (re-mapped, |diff| to a fresh search " + sci(diff) + "), after new points " +
          std::to_string(after_change));
}

namespace
{
  struct WindowRun
  {
    std::vector<Vec3> values; ///< u at the points, then du/dt
    SolverStatistics  stats;
  };

  WindowRun
  sampled(const ViscoelasticSolid &solid, const std::vector<Vec3> &pts)
  {
    WindowRun  run;
    const auto v = solid.evaluate(pts);
    run.values   = v.displacement;
    run.values.insert(run.values.end(), v.velocity.begin(), v.velocity.end());
    run.stats = solid.statistics();
    return run;
  }

  // Point forces at t = 0, changed once at t = 0.5 * t_end; windows of dt or one advance_to per
  // load period.
  WindowRun
  windowed_run(const bool windows, const unsigned int n_windows, const double dt)
  {
    ViscoelasticSolid solid(coupled_block(1), MPI_COMM_WORLD);
    solid.add_dirichlet(4, {true, true, true}, zero);
    solid.setup();
    solid.reset_statistics();
    const auto pts = random_points(10, 3);
    solid.apply_point_forces(pts, std::vector<Vec3>(pts.size(), Vec3{0.01, -0.02, 0.005}));
    const unsigned int half = n_windows / 2;
    if (windows)
      for (unsigned int k = 0; k < half; ++k)
        solid.advance_window(dt);
    else
      solid.advance_to(half * dt);
    solid.apply_point_forces(pts, std::vector<Vec3>(pts.size(), Vec3{0, 0, 0.01}));
    if (windows)
      for (unsigned int k = half; k < n_windows; ++k)
        solid.advance_window(dt);
    else
      solid.advance_to(n_windows * dt);
    return sampled(solid, pts);
  }
} // namespace

TEST(ContinuumCoupling, FixedWindowsMatchAdvanceTo)
{
  const unsigned int n    = 20;
  const double       dt   = 0.02;
  const WindowRun    a    = windowed_run(false, n, dt);
  const WindowRun    w    = windowed_run(true, n, dt);
  double             norm = 0;
  const double       diff = max_abs_diff(w.values, a.values, norm);
  auto               line = [](const std::string &name, const SolverStatistics &s) {
    return name + ": IDA setups " + std::to_string(s.integrator_setups) + ", restarts " +
           std::to_string(s.integrator_reinits) + ", equilibrations " +
           std::to_string(s.equilibrations) + ", steps " + std::to_string(s.time_steps) +
           ", Newton matrices " + std::to_string(s.jacobian_setups) + ", AMG setups " +
           std::to_string(s.preconditioner_setups);
  };
  measure("windows: " + std::to_string(n) + " x " + sci(dt) + " with one load change vs two " +
          "advance_to: max |u_w - u_a| / max |u| (u and du/dt at 10 points) = " + sci(diff / norm) +
          "; " + line("windows", w.stats) + "; " + line("advance_to", a.stats));
  // Both integrate to rtol = 1e-6 with different step sequences.
  EXPECT_LT(diff, 1e-4 * norm);
  EXPECT_EQ(w.stats.integrator_setups, 1u);
  EXPECT_EQ(w.stats.integrator_reinits, 2u); // the start and the load change
  EXPECT_EQ(w.stats.equilibrations, 2u);
  // The Newton matrix changes with IDA's step size only, and a hierarchy serves while G_alg
  // stays within a factor of two: a few AMG setups for the whole run.
  EXPECT_LE(w.stats.preconditioner_setups, 3u);
}

namespace
{
  enum class WindowPath
  {
    ida,
    backward_euler_general, ///< a Dirichlet value flagged time-dependent: the Newton path
    backward_euler_linear   ///< all constant: the linear shortcut (linear_window.cc)
  };

  // The coupled runs' continuum: point forces changed once half-way, point springs to moving
  // anchors, a material weight and a surface membrane; n windows of dt.
  WindowRun
  scheme_run(const WindowPath   path,
             const unsigned int n,
             const double       dt,
             const std::string &direct,
             const bool         shared = false)
  {
    Parameters p                          = coupled_block(1);
    p.linear_solver.solver                = "direct";
    p.linear_solver.direct_solver         = direct;
    p.time_integration.relative_tolerance = 1e-9;
    p.time_integration.absolute_tolerance = 1e-12;
    if (path != WindowPath::ida)
      p.time_integration.window_scheme = "backward-euler";
    ViscoelasticSolid solid(p, MPI_COMM_WORLD);
    solid.add_dirichlet(4, {true, true, true}, zero, path == WindowPath::backward_euler_general);
    solid.set_material_weight([](const Vec3 &x) { return x[0] < 0.5 ? 1.0 : 0.4; });
    solid.set_surface_membrane(5, 0.3, 0.8);
    solid.setup();
    solid.reset_statistics();
    const auto pts     = random_points(10, 3);
    const auto springs = random_points(6, 11);
    solid.set_point_springs(springs, std::vector<double>(springs.size(), 2.0));
    solid.apply_point_forces(pts, std::vector<Vec3>(pts.size(), Vec3{0.01, -0.02, 0.005}));
    // A volume and an area shared with another body whose parts change every window (a coupled
    // cell's cap): the pressure is several times the point loads, the two constraints' stiffness
    // joins each solve as a rank-two update.
    if (shared)
      {
        solid.set_volume_coupling(
            [](const Vec3 &x) { return x[2] > 0.5 ? 1.0 : 0.5; }, {0.5, 0.4, 0.6}, 3.0);
        solid.set_area_coupling([](const Vec3 &x) { return x[1] > 0.5 ? 1.0 : 0.3; }, 2.0);
      }
    for (unsigned int k = 0; k < n; ++k)
      {
        if (k == n / 2)
          solid.apply_point_forces(pts, std::vector<Vec3>(pts.size(), Vec3{0, 0, 0.01}));
        const double      s = 0.01 * (k + 1);
        std::vector<Vec3> anchors(springs.size(), Vec3{s, 0.5 * s, -s});
        solid.set_point_spring_anchors(anchors);
        if (shared)
          {
            solid.set_volume_coupling_state(0.2 + 0.01 * k, 1.2);
            solid.set_area_coupling_state(0.5 - 0.02 * k, 4.6);
          }
        solid.advance_window(dt);
      }
    return sampled(solid, pts);
  }
} // namespace

TEST(ContinuumCoupling, BackwardEulerWindowsConvergeAndTheLinearShortcutIsExact)
{
  const unsigned int n         = 16;
  const double       dt        = 0.02;
  const WindowRun    reference = scheme_run(WindowPath::ida, n, dt, "klu");
  const WindowRun    general   = scheme_run(WindowPath::backward_euler_general, n, dt, "klu");
  const WindowRun    linear    = scheme_run(WindowPath::backward_euler_linear, n, dt, "klu");
  const WindowRun    cholmod   = scheme_run(WindowPath::backward_euler_linear, n, dt, "cholmod");
  // Halved windows: the same loads (changed at the same times) over twice the windows.
  double       norm = 0, n2 = 0, n3 = 0;
  const double shortcut = max_abs_diff(linear.values, general.values, norm);
  const double factor   = max_abs_diff(cholmod.values, linear.values, n2);
  // Displacements only: IDA's velocity at a window end is the rate after the jump at the
  // window's start, backward Euler's the mean over the window (jump included).
  const std::vector<Vec3> u_linear(linear.values.begin(), linear.values.begin() + 10);
  const std::vector<Vec3> u_reference(reference.values.begin(), reference.values.begin() + 10);
  const double            error = max_abs_diff(u_linear, u_reference, n3);
  measure("backward-Euler windows (" + std::to_string(n) + " x " + sci(dt) +
          ", springs, weight, membrane): linear shortcut vs Newton path max |du| / max |u| = " +
          sci(shortcut / norm) + "; CHOLMOD vs KLU = " + sci(factor / n2) +
          "; displacement against IDA at rtol 1e-9: " + sci(error / n3) +
          "; matrix setups: shortcut " + std::to_string(linear.stats.preconditioner_setups) +
          ", Newton path " + std::to_string(general.stats.preconditioner_setups));
  EXPECT_LT(shortcut, 1e-10 * norm);
  EXPECT_LT(factor, 1e-10 * n2);
  // First order, window 0.1 of the relaxation time (0.2): a few per cent at most.
  EXPECT_LT(error, 5e-2 * n3);
  // One factorisation for the whole run: same window length, same stiffness.
  EXPECT_EQ(linear.stats.preconditioner_setups, 1u);
  EXPECT_EQ(cholmod.stats.preconditioner_setups, 1u);
}

TEST(ContinuumCoupling, VolumeCouplingIsExactForAffineFieldsAndInTheNewtonMatrix)
{
  {
    // Weight one over the whole boundary of the unit cube: V_s0 is its volume and l . u the
    // flux int u . N of an affine field, 3 e V for u = e (x - c), both exact on flat faces.
    Parameters p = coupled_block(1);
    p.material.branches.clear();
    ViscoelasticSolid solid(p, MPI_COMM_WORLD);
    solid.setup();
    solid.set_volume_coupling({}, {0.3, 0.4, 0.5}, 10.0);
    const double V_s0 = solid.coupled_volume().first;
    const double e    = 1e-3;
    solid.interpolate_displacement([e](const Vec3 &x, double) {
      return Vec3{e * (x[0] - 0.2), e * (x[1] - 0.7), e * (x[2] + 0.1)};
    });
    const double flux = solid.coupled_volume().first - V_s0;
    measure("volume coupling on the unit cube: V_s0 - 1 = " + sci(V_s0 - 1) +
            ", flux of u = e (x - c) against 3 e: " + sci(flux / (3 * e) - 1) + " relative");
    EXPECT_NEAR(V_s0, 1.0, 1e-12);
    EXPECT_NEAR(flux, 3 * e, 1e-12 * e);
  }
  {
    // An open weighted surface, w = x: V_s is int w (x - o) . n da / 3 of the moved boundary, so
    // a rotation about o leaves it and a translation t changes it by t . int w N dA / 3 =
    // t_x / 3 (int x N dA = (1, 0, 0) on the unit cube).
    Parameters p = coupled_block(1);
    p.material.branches.clear();
    ViscoelasticSolid solid(p, MPI_COMM_WORLD);
    solid.setup();
    const Vec3 o{0.3, 0.4, 0.5};
    solid.set_volume_coupling([](const Vec3 &x) { return x[0]; }, o, 10.0);
    const double V_s0 = solid.coupled_volume().first;
    const double e    = 1e-3;
    solid.interpolate_displacement([](const Vec3 &, double) { return Vec3{2e-3, -1e-3, 3e-3}; });
    const double translation = solid.coupled_volume().first - V_s0;
    solid.interpolate_displacement([&](const Vec3 &x, double) {
      const Vec3 r{x[0] - o[0], x[1] - o[1], x[2] - o[2]};
      return Vec3{e * (0.3 * r[2] - 0.5 * r[1]),
                  e * (0.5 * r[0] - 0.2 * r[2]),
                  e * (0.2 * r[1] - 0.3 * r[0])};
    });
    const double rotation = solid.coupled_volume().first - V_s0;
    measure("volume coupling, weight x on the unit cube: translation " + sci(translation) +
            " against 2e-3 / 3; rotation about o " + sci(rotation));
    EXPECT_NEAR(translation, 2e-3 / 3, 1e-14);
    EXPECT_NEAR(rotation, 0.0, 1e-15);
  }
  // The pressure's rank-one stiffness (k / V0) l l^T is in every Newton solve (Sherman-
  // Morrison).
  expect_newton_matrix_is_the_jacobian(
      "volume coupling", [](ViscoelasticSolid &) {}, share_a_volume);
}

TEST(ContinuumCoupling, AreaCouplingIsExactForAffineFieldsAndJoinsTheVolumeInTheNewtonMatrix)
{
  {
    // Weight one over the unit cube's boundary: A_s0 = 6, and m . u the tangential divergence
    // of u over the faces, exact on flat faces for affine fields: 2 e per unit area for a
    // dilation, e on the four faces parallel to x for a stretch along x, 0 for a rotation.
    Parameters p = coupled_block(1);
    p.material.branches.clear();
    ViscoelasticSolid solid(p, MPI_COMM_WORLD);
    solid.setup();
    solid.set_area_coupling({}, 10.0);
    const double A_s0 = solid.coupled_area().first;
    const double e    = 1e-3;
    solid.interpolate_displacement([e](const Vec3 &x, double) {
      return Vec3{e * (x[0] - 0.2), e * (x[1] - 0.7), e * (x[2] + 0.1)};
    });
    const double dilation = solid.coupled_area().first - A_s0;
    solid.interpolate_displacement([e](const Vec3 &x, double) {
      return Vec3{e * (x[0] - 0.3), 0, 0};
    });
    const double stretch = solid.coupled_area().first - A_s0;
    solid.interpolate_displacement([e](const Vec3 &x, double) {
      return Vec3{e * (0.3 * x[2] - 0.5 * x[1]),
                  e * (0.5 * x[0] - 0.2 * x[2]),
                  e * (0.2 * x[1] - 0.3 * x[0])};
    });
    const double rotation = solid.coupled_area().first - A_s0;
    measure("area coupling on the unit cube: A_s0 - 6 = " + sci(A_s0 - 6) + ", dilation against " +
            "12 e: " + sci(dilation / (12 * e) - 1) + " relative, stretch along x against 4 e: " +
            sci(stretch / (4 * e) - 1) + " relative, rotation " + sci(rotation));
    EXPECT_NEAR(A_s0, 6.0, 1e-12);
    EXPECT_NEAR(dilation, 12 * e, 1e-12 * e);
    EXPECT_NEAR(stretch, 4 * e, 1e-12 * e);
    EXPECT_NEAR(rotation, 0.0, 1e-15);
  }
  // Both constraints' stiffness, (k_V / V0) l l^T + (k_A / A0) m m^T, is in every Newton solve
  // (Woodbury).
  expect_newton_matrix_is_the_jacobian(
      "volume and area coupling",
      [](ViscoelasticSolid &) {},
      [](ViscoelasticSolid &solid) {
        share_a_volume(solid);
        solid.set_area_coupling([](const Vec3 &x) { return 0.2 + 0.8 * x[1]; }, 30.0);
        solid.set_area_coupling_state(1.5, 4.0);
      });
}

TEST(ContinuumCoupling, BackwardEulerWindowsCarryTheVolumeAndAreaCouplings)
{
  const unsigned int n         = 16;
  const double       dt        = 0.02;
  const WindowRun    reference = scheme_run(WindowPath::ida, n, dt, "klu", true);
  const WindowRun    general   = scheme_run(WindowPath::backward_euler_general, n, dt, "klu", true);
  const WindowRun    linear = scheme_run(WindowPath::backward_euler_linear, n, dt, "cholmod", true);
  const WindowRun    without = scheme_run(WindowPath::backward_euler_linear, n, dt, "cholmod");
  double             norm = 0, n2 = 0, n3 = 0;
  const double       shortcut = max_abs_diff(linear.values, general.values, norm);
  const std::vector<Vec3> u_linear(linear.values.begin(), linear.values.begin() + 10);
  const std::vector<Vec3> u_reference(reference.values.begin(), reference.values.begin() + 10);
  const std::vector<Vec3> u_without(without.values.begin(), without.values.begin() + 10);
  const double            error  = max_abs_diff(u_linear, u_reference, n2);
  const double            effect = max_abs_diff(u_linear, u_without, n3);
  measure("backward-Euler windows with the volume and area couplings: linear shortcut vs Newton "
          "path " +
          sci(shortcut / norm) + "; displacement against IDA " + sci(error / n2) +
          "; the constraints' share of the displacement " + sci(effect / n2) +
          "; matrix setups of the shortcut " + std::to_string(linear.stats.preconditioner_setups));
  EXPECT_LT(shortcut, 1e-10 * norm);
  EXPECT_LT(error, 5e-2 * n2);
  EXPECT_GT(effect, 0.1 * n2);
  EXPECT_EQ(linear.stats.preconditioner_setups, 1u);
}

TEST(ContinuumCoupling, BackwardEulerWindowsAreFirstOrder)
{
  // The error against IDA halves with the window: the loads change at the same times (the
  // anchors move with the window index, so both runs see the same anchor at the same time only
  // when they share the schedule: one load change, constant anchors).
  auto run = [](const WindowPath path, const unsigned int n) {
    Parameters p                          = coupled_block(1);
    p.linear_solver.solver                = "direct";
    p.time_integration.relative_tolerance = 1e-10;
    p.time_integration.absolute_tolerance = 1e-13;
    if (path != WindowPath::ida)
      p.time_integration.window_scheme = "backward-euler";
    ViscoelasticSolid solid(p, MPI_COMM_WORLD);
    solid.add_dirichlet(4, {true, true, true}, zero, false);
    solid.setup();
    const auto pts = random_points(10, 3);
    solid.apply_point_forces(pts, std::vector<Vec3>(pts.size(), Vec3{0.01, -0.02, 0.005}));
    const double t_end = 0.4;
    for (unsigned int k = 0; k < n; ++k)
      solid.advance_window(t_end / n);
    const auto v = solid.evaluate(pts);
    return v.displacement;
  };
  const auto   reference = run(WindowPath::ida, 8);
  double       norm = 0, norm2 = 0;
  const double coarse = max_abs_diff(run(WindowPath::backward_euler_linear, 10), reference, norm);
  const double fine   = max_abs_diff(run(WindowPath::backward_euler_linear, 20), reference, norm2);
  measure("backward-Euler creep to t = 0.4 (tau = 0.2): error with 10 windows " +
          sci(coarse / norm) + ", with 20 windows " + sci(fine / norm2) + ", ratio " +
          sci(coarse / fine));
  EXPECT_GT(coarse / fine, 1.7);
  EXPECT_LT(coarse / fine, 2.3);
}

namespace
{
  // One Q1 cube on rollers, stretched by eps0 along x: the reaction on the loaded face.
  double
  stretched_reaction(const double w, const bool after_setup, const unsigned int n = 2)
  {
    Parameters p;
    p.geometry.subdivisions            = {n, n, n};
    p.material.long_term_shear_modulus = 1.0;
    p.material.poisson_ratio           = 0.3;
    p.linear_solver.solver             = "direct";
    ViscoelasticSolid solid(p, MPI_COMM_WORLD);
    solid.add_dirichlet(0, {true, false, false}, zero);
    solid.add_dirichlet(2, {false, true, false}, zero);
    solid.add_dirichlet(4, {false, false, true}, zero);
    solid.add_dirichlet(1, {true, false, false}, [](const Vec3 &, double) {
      return Vec3{0.01, 0, 0};
    });
    auto weight = [w](const Vec3 &) { return w; };
    if (!after_setup && w > 0)
      solid.set_material_weight(weight);
    solid.setup();
    if (after_setup)
      {
        solid.set_material_weight(weight);
        solid.advance_to(1.0);
      }
    return solid.boundary_reaction(1)[0];
  }
} // namespace

TEST(ContinuumMaterial, UniformWeightScalesTheReaction)
{
  const double plain  = stretched_reaction(-1, false); // no weight set
  const double one    = stretched_reaction(1.0, false);
  const double w      = 0.3;
  const double before = stretched_reaction(w, false), after = stretched_reaction(w, true);
  measure("material weight 0.3: reaction / (0.3 x reaction without weight) = " +
          sci(before / (w * plain)) + " (set before setup), " + sci(after / (w * plain)) +
          " (set after setup and re-equilibrated)");
  EXPECT_EQ(one, plain); // weight 1 is today's solid, bit for bit
  EXPECT_NEAR(before, w * plain, 1e-10 * std::abs(plain));
  EXPECT_NEAR(after, w * plain, 1e-8 * std::abs(plain));
}

namespace
{
  // The locally refined viscoelastic block (hanging nodes) with an affine field u = E X held on
  // all six faces and a material weight that varies across it; after two windows of creep the
  // largest deviation of u from E X at interior points, relative to |E X|.
  double
  affine_deviation(const MaterialWeighting weighting,
                   const std::string      &solver,
                   const std::string      &scheme)
  {
    Parameters p                          = coupled_block(1);
    p.linear_solver.solver                = solver;
    p.linear_solver.tolerance             = 1e-13;
    p.time_integration.window_scheme      = scheme;
    p.time_integration.relative_tolerance = 1e-9;
    p.time_integration.absolute_tolerance = 1e-12;
    ViscoelasticSolid solid(p, MPI_COMM_WORLD);
    const auto        affine = [](const Vec3 &x, double) {
      return Vec3{1e-2 * x[0] + 4e-3 * x[1], -3e-3 * x[1] + 2e-3 * x[2], 5e-3 * x[2] - 1e-3 * x[0]};
    };
    for (unsigned int face = 0; face < 6; ++face)
      solid.add_dirichlet(face, {true, true, true}, affine, false);
    solid.set_material_weight([](const Vec3 &x) { return 0.05 + 0.9 * x[0] * x[1]; }, weighting);
    solid.setup();
    for (int k = 0; k < 2; ++k)
      solid.advance_window(0.1);
    const auto        pts = random_points(40, 17);
    const auto        u   = solid.evaluate(pts).displacement;
    std::vector<Vec3> exact;
    for (const auto &x : pts)
      exact.push_back(affine(x, 0));
    double norm = 0;
    return max_abs_diff(u, exact, norm) / norm;
  }
} // namespace

// Force-based (nodal) weighting keeps an affine field in equilibrium wherever the weight varies,
// hanging nodes included; the energy-based (per-cell) weighting does not (its ghost force
// sigma grad w moves the interior). IDA with CG asked for (GMRES solves, the matrix being
// nonsymmetric) and with KLU; backward-Euler windows with KLU (the Newton path: nonzero
// Dirichlet values keep the linear shortcut out, see linear_window.cc).
TEST(ContinuumCoupling, NodalForceWeightingKeepsAnAffineFieldExact)
{
  const double cell_weighted = affine_deviation(MaterialWeighting::stiffness, "direct", "ida");
  const double ida_iterative = affine_deviation(MaterialWeighting::nodal_force, "cg-amg", "ida");
  const double ida_direct    = affine_deviation(MaterialWeighting::nodal_force, "direct", "ida");
  const double euler_direct =
      affine_deviation(MaterialWeighting::nodal_force, "direct", "backward-euler");
  measure("affine field under a varying material weight, largest deviation / |u|: per-cell "
          "(energy) weighting " +
          sci(cell_weighted) + "; nodal (force) weighting: IDA + GMRES " + sci(ida_iterative) +
          ", IDA + KLU " + sci(ida_direct) + ", backward Euler + KLU " + sci(euler_direct));
  EXPECT_GT(cell_weighted, 1e-3);
  EXPECT_LT(ida_iterative, 1e-9);
  EXPECT_LT(ida_direct, 1e-10);
  EXPECT_LT(euler_direct, 1e-10);
}

// The nonsymmetric Newton matrix of the nodal weighting is the Jacobian of its residual, with a
// surface membrane of its own weight, point springs and shared volume and area constraints
// besides, all weighted node by node (Woodbury on a nonsymmetric J and rank-two term).
TEST(ContinuumCoupling, NodalForceWeightingJacobianMatchesTheResidual)
{
  expect_newton_matrix_is_the_jacobian(
      "nodal (force) weighting",
      [](ViscoelasticSolid &solid) {
        solid.set_material_weight([](const Vec3 &x) { return 0.1 + 0.8 * x[0] * x[2]; },
                                  MaterialWeighting::nodal_force);
        solid.set_surface_membrane(5, 0.3, 0.8, [](const Vec3 &x) { return 0.9 - 0.8 * x[1]; });
      },
      [](ViscoelasticSolid &solid) {
        const auto springs = random_points(6, 11);
        solid.set_point_springs(springs, std::vector<double>(springs.size(), 2.0));
        share_a_volume(solid);
        solid.set_area_coupling([](const Vec3 &x) { return 0.2 + 0.8 * x[1]; }, 30.0);
        solid.set_area_coupling_state(1.5, 4.0);
        solid.interpolate_displacement([](const Vec3 &x, double) {
          return Vec3{0.01 * std::sin(3 * x[1]), 0.02 * x[0] * x[2], -0.01 * x[1]};
        });
      });
}

// Nodal weighting moves the shared constraints' and the membrane's weights from the integrals
// onto the nodal forces, not onto the measures: V_s and A_s of a displaced solid are those of
// the per-cell weighting, before and after the weighting is switched.
TEST(ContinuumCoupling, NodalForceWeightingKeepsTheSharedMeasures)
{
  const auto parts = [](const MaterialWeighting mode) {
    Parameters p = coupled_block(1);
    p.material.branches.clear();
    ViscoelasticSolid solid(p, MPI_COMM_WORLD);
    solid.set_material_weight([](const Vec3 &x) { return 0.1 + 0.8 * x[0] * x[2]; }, mode);
    solid.setup();
    share_a_volume(solid);
    solid.set_area_coupling([](const Vec3 &x) { return 0.2 + 0.8 * x[1]; }, 30.0);
    solid.interpolate_displacement([](const Vec3 &x, double) {
      return Vec3{0.01 * std::sin(3 * x[1]), 0.02 * x[0] * x[2], -0.01 * x[1]};
    });
    return std::array<double, 2>{solid.coupled_volume().first, solid.coupled_area().first};
  };
  const auto per_cell = parts(MaterialWeighting::stiffness);
  const auto nodal    = parts(MaterialWeighting::nodal_force);
  measure("shared measures under nodal against per-cell weighting: V_s " + sci(nodal[0]) +
          " against " + sci(per_cell[0]) + ", A_s " + sci(nodal[1]) + " against " +
          sci(per_cell[1]));
  EXPECT_NEAR(nodal[0], per_cell[0], 1e-14 * std::abs(per_cell[0]));
  EXPECT_NEAR(nodal[1], per_cell[1], 1e-14 * std::abs(per_cell[1]));
}

TEST(ContinuumInput, NodalForceWeightingIsRefusedForFiniteStrain)
{
  Parameters p                   = coupled_block(0);
  p.discretization.finite_strain = true;
  ViscoelasticSolid solid(p, MPI_COMM_WORLD);
  EXPECT_THROW(
      solid.set_material_weight([](const Vec3 &) { return 0.5; }, MaterialWeighting::nodal_force),
      std::invalid_argument);
}

namespace
{
  // An elastic block clamped at its bottom under a 70-degree cone on its top face (contact
  // "indenter"), set up; `configure` acts before setup().
  std::unique_ptr<ViscoelasticSolid>
  block_under_cone(const unsigned int                              local_refinements,
                   std::function<Vec3(double)>                     apex,
                   const std::function<void(ViscoelasticSolid &)> &configure = {})
  {
    Parameters p;
    p.geometry.block_min    = {-2, -2, -2};
    p.geometry.block_max    = {2, 2, 0};
    p.geometry.subdivisions = {4, 4, 2};
    if (local_refinements > 0)
      {
        p.geometry.refinement_radius = 1;
        p.geometry.local_refinements = local_refinements;
      }
    p.linear_solver.solver = "direct";
    auto solid             = std::make_unique<ViscoelasticSolid>(p, MPI_COMM_WORLD);
    solid->add_dirichlet(4, {true, true, true}, zero);
    ConeIndenter cone;
    cone.half_angle   = 70 * M_PI / 180;
    cone.penalty      = 100;
    cone.boundary_ids = {5};
    cone.apex         = std::move(apex);
    solid->set_indenter(cone);
    if (configure)
      configure(*solid);
    solid->setup();
    return solid;
  }

  // The block indented 0.1 deep at t = 1.
  struct Indented
  {
    double force = 0, depth = 0;
  };

  Indented
  indent(const std::function<void(ViscoelasticSolid &)> &configure)
  {
    auto solid = block_under_cone(
        1,
        [](double t) {
          return Vec3{0, 0, -0.1 * t};
        },
        configure);
    solid->advance_to(1.0);
    return {-solid->indenter_force()[2], -solid->evaluate({{0, 0, 0}}).displacement[0][2]};
  }
} // namespace

TEST(ContinuumContact, ContactsCanBeSwitchedAndRestricted)
{
  const Indented on = indent([](ViscoelasticSolid &) {});
  const Indented off =
      indent([](ViscoelasticSolid &s) { s.set_contact_enabled("indenter", false); });
  const Indented anywhere = indent([](ViscoelasticSolid &s) {
    s.set_contact_region("indenter", [](const Vec3 &) { return true; });
  });
  const Indented far      = indent([](ViscoelasticSolid &s) {
    s.set_contact_region("indenter", [](const Vec3 &x) { return x[0] > 1.0; });
  });
  measure("contact switches: cone force " + sci(on.force) + ", depth " + sci(on.depth) +
          "; disabled " + sci(off.force) + "; region x > 1 (away from the tip) " + sci(far.force));
  EXPECT_GT(on.force, 0);
  EXPECT_GT(on.depth, 0);
  EXPECT_EQ(off.force, 0);
  EXPECT_EQ(off.depth, 0);
  EXPECT_EQ(anywhere.force, on.force);
  EXPECT_EQ(far.force, 0);

  // Switched off and on again between windows of one solid.
  auto  solid_owner = block_under_cone(0, [](double) { return Vec3{0, 0, -0.3}; });
  auto &solid       = *solid_owner;
  EXPECT_GT(-solid.indenter_force()[2], 0);
  solid.set_contact_enabled("indenter", false);
  solid.advance_window(0.1);
  EXPECT_EQ(solid.indenter_force()[2], 0);
  EXPECT_NEAR(solid.evaluate({{0, 0, 0}}).displacement[0][2], 0, 1e-14);
  solid.set_contact_enabled("indenter", true);
  solid.advance_window(0.1);
  EXPECT_GT(-solid.indenter_force()[2], 0);
  EXPECT_THROW(solid.set_contact_enabled("pipette", false), std::invalid_argument);
}

namespace
{
  std::unique_ptr<ViscoelasticSolid>
  checkpoint_solid(MPI_Comm comm)
  {
    auto solid = std::make_unique<ViscoelasticSolid>(coupled_block(1), comm);
    solid->add_dirichlet(4, {true, true, true}, zero);
    solid->add_dirichlet(5, {true, false, false}, [](const Vec3 &, double t) {
      return Vec3{0.01 * std::sin(t), 0, 0};
    });
    solid->setup();
    return solid;
  }

  std::vector<Vec3>
  state_at(ViscoelasticSolid &solid, const std::vector<Vec3> &pts)
  {
    auto v = solid.evaluate(pts);
    v.displacement.insert(v.displacement.end(), v.velocity.begin(), v.velocity.end());
    return v.displacement;
  }
} // namespace

TEST(ContinuumCheckpoint, RestartContinuesTheUninterruptedRun)
{
  const auto        pts = random_points(10, 9);
  const std::string path =
      (std::filesystem::temp_directory_path() / "cellmech_continuum_checkpoint.h5").string();
  const double t1 = 0.3, t2 = 0.6;
  for (const bool windows : {false, true})
    {
      auto advance = [&](ViscoelasticSolid &s, const double t) {
        if (windows)
          while (s.time() < t - 1e-12)
            s.advance_window(0.05);
        else
          s.advance_to(t);
      };
      auto uninterrupted = checkpoint_solid(MPI_COMM_WORLD);
      uninterrupted->apply_point_forces(pts, std::vector<Vec3>(pts.size(), Vec3{0, 0.01, 0}));
      advance(*uninterrupted, t1);
      uninterrupted->write_checkpoint(path);
      advance(*uninterrupted, t2);

      auto restarted = checkpoint_solid(MPI_COMM_WORLD);
      restarted->read_checkpoint(path);
      EXPECT_EQ(restarted->time(), t1);
      advance(*restarted, t2);
      double       norm = 0;
      const double diff =
          max_abs_diff(state_at(*restarted, pts), state_at(*uninterrupted, pts), norm);
      measure(std::string("checkpoint at t1 = 0.3, continued to 0.6 with ") +
              (windows ? "windows of 0.05" : "advance_to") +
              ": max |restarted - uninterrupted| / max |u| (u and du/dt at 10 points) = " +
              sci(diff / norm));
      if (windows)
        EXPECT_LT(diff, 1e-4 * norm); // the restart drops IDA's history: rtol-level change
      else
        EXPECT_EQ(diff, 0.0); // advance_to starts every call afresh: the same path exactly
    }
  std::remove(path.c_str());
}

// Two solids in one process, the second destroyed while the first is inside its windows:
// deal.II 9.4's triangulation destructor empties the vector pools that the first solid's IDA
// took its vectors from, so the first releases its IDA memory beforehand and restarts at its
// next window (WindowIntegrator::release_all). Without that, it went on with deleted vectors
// (and deal.II's Debug build stopped at their release).
TEST(ContinuumCheckpoint, DestroyingAnotherSolidLeavesTheWindowsIntact)
{
  const auto pts    = random_points(10, 9);
  auto       run_to = [&](ViscoelasticSolid &s, const double t) {
    while (s.time() < t - 1e-12)
      s.advance_window(0.05);
  };
  auto alone = checkpoint_solid(MPI_COMM_WORLD);
  alone->apply_point_forces(pts, std::vector<Vec3>(pts.size(), Vec3{0, 0.01, 0}));
  run_to(*alone, 0.6);

  auto survivor = checkpoint_solid(MPI_COMM_WORLD);
  survivor->apply_point_forces(pts, std::vector<Vec3>(pts.size(), Vec3{0, 0.01, 0}));
  run_to(*survivor, 0.3);
  {
    auto other = checkpoint_solid(MPI_COMM_WORLD);
    run_to(*other, 0.1);
  }
  run_to(*survivor, 0.6);
  double       norm = 0;
  const double diff = max_abs_diff(state_at(*survivor, pts), state_at(*alone, pts), norm);
  measure("another solid destroyed at t = 0.3, continued to 0.6 in windows of 0.05: max |survivor "
          "- alone| / max |u| = " +
          sci(diff / norm));
  EXPECT_LT(diff, 1e-4 * norm); // the restart drops IDA's history: rtol-level change
}

TEST(ContinuumParallel, CheckpointIsWrittenOnOneRankAndRefusedOnSeveral)
{
  // One rank writes and reads back (ContinuumCheckpoint tests the restart itself); several ranks
  // are refused with a message instead of writing a file that holds one rank's part.
  auto              solid = checkpoint_solid(MPI_COMM_WORLD);
  const std::string path =
      (std::filesystem::temp_directory_path() / "cellmech_continuum_checkpoint_ranks.h5").string();
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) == 1)
    {
      EXPECT_NO_THROW(solid->write_checkpoint(path));
      EXPECT_NO_THROW(solid->read_checkpoint(path));
      std::filesystem::remove(path);
    }
  else
    {
      EXPECT_THROW(solid->write_checkpoint(path), std::runtime_error);
      EXPECT_THROW(solid->read_checkpoint(path), std::runtime_error);
    }
}

// Point springs (the coupling's Robin condition): their stiffness is in the Newton matrix
// (consistency with the finite-difference Jacobian), and at equilibrium their total force is
// what the clamped face takes.
TEST(ContinuumCoupling, PointSpringsAreConsistentAndBalanced)
{
  // Without hanging nodes: the finite-difference Jacobian perturbs the unconstrained dofs only,
  // so a hanging node would not follow its masters (the constraint rows take that up).
  Parameters p                 = coupled_block(1);
  p.geometry.local_refinements = 0;
  p.material.branches          = {};
  p.linear_solver.solver       = "direct";
  ViscoelasticSolid solid(p, MPI_COMM_WORLD);
  solid.add_dirichlet(4, {true, true, true}, zero);
  solid.setup();
  // Away from the clamped face, whose nodes take their share of a spring there directly.
  auto points = random_points(40, 5);
  for (auto &x : points)
    x[2] = 0.4 + 0.55 * x[2];
  std::vector<double> stiffness(points.size());
  std::vector<Vec3>   anchors(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    {
      stiffness[i] = 0.5 + 0.01 * i;
      anchors[i]   = {0.01 * std::sin(double(i)), 0.02, 0.03 * points[i][2]};
    }
  solid.set_point_springs(points, stiffness);
  solid.set_point_spring_anchors(anchors);
  solid.advance_to(1.0);
  const Vec3 spring   = solid.point_spring_force();
  const Vec3 reaction = solid.boundary_reaction(4);
  double     balance = 0, scale = 0;
  for (int c = 0; c < 3; ++c)
    {
      balance = std::max(balance, std::abs(spring[c] + reaction[c]));
      scale   = std::max(scale, std::abs(spring[c]));
    }
  const double e =
      solid.jacobian_consistency_error(std::numeric_limits<double>::infinity(), 1e-6, 3);
  measure("point springs: |F_springs + reaction| / |F_springs| = " + sci(balance / scale) +
          ", |J^-1 (FD Jacobian v) - v| / |v| = " + sci(e));
  EXPECT_LT(balance, 1e-8 * scale);
  EXPECT_LT(e, 1e-6);
}

TEST(ContinuumInput, ClampOnAMissingFlatFaceIsRefused)
{
  // A flat contact narrower than the cells at the dish holds no whole face: the clamp would hold
  // nothing and the ball would float (every coupled indentation run did, before this check).
  auto clamped_ball = [](const double flattening) {
    Parameters p;
    p.geometry.shape               = "ball";
    p.geometry.ball_radius         = 4;
    p.geometry.flattening_fraction = flattening;
    p.geometry.global_refinements  = 2;
    ViscoelasticSolid solid(p, MPI_COMM_WORLD);
    solid.add_dirichlet(1, {true, true, true}, zero, false);
    solid.setup();
    return solid.boundary_reaction(1);
  };
  try
    {
      clamped_ball(0.05);
      FAIL() << "a clamp on a flat face the mesh does not have was accepted";
    }
  catch (const ContinuumInputError &e)
    {
      EXPECT_EQ(e.parameter(), "Flattening fraction");
    }
  EXPECT_NO_THROW(clamped_ball(0.6));
}
