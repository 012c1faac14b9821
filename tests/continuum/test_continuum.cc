// Verification of the finite-element viscoelastic solid: manufactured solutions (rates), locking,
// standard-linear-solid creep and relaxation against the analytic solutions, oscillatory shear
// against G*(omega), AMG iteration counts, transfer operators, 1 vs N ranks, bad input.
// Figures are printed on rank 0 ("[measure] ...") for docs/continuum.md.
#include "cases/analysis/sinusoid_fit.h"
#include "cases/analysis/sneddon_fit.h"
#include "continuum/contacts/cone_indenter.h"
#include "continuum/contacts/pipette.h"
#include "continuum/contacts/placed_contact.h"
#include "continuum/solve_failure.h"
#include "continuum/viscoelastic_solid.h"
#include "measure.h"
#include "oscillatory_shear.h"

#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <filesystem>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <sstream>

using namespace cellmech::continuum;
using namespace cellmech::continuum::testing;

namespace
{
  Parameters
  unit_cube(const unsigned int n, const unsigned int degree)
  {
    Parameters p;
    p.geometry.shape        = "block";
    p.geometry.subdivisions = {n, n, n};
    p.discretization.degree = degree;
    return p;
  }

  void
  clamp_all_faces(ViscoelasticSolid &solid)
  {
    for (unsigned int b = 0; b < 6; ++b)
      solid.add_dirichlet(b, {true, true, true}, [](const Vec3 &, double) {
        return Vec3{0, 0, 0};
      });
  }

  // b = -div sigma(u) for isotropic elasticity, second derivatives by central differences of the
  // exact field (truncation ~1e-6 relative: far below the discretization errors measured here).
  VectorField
  manufactured_body_force(const VectorField &u,
                          const double       lambda,
                          const double       mu,
                          const bool         divergence_free)
  {
    return [=](const Vec3 &x, double t) {
      const double h = 1e-3;
      double       H[3][3][3]; // H[i][j][k] = d_j d_k u_i
      for (unsigned int j = 0; j < 3; ++j)
        for (unsigned int k = j; k < 3; ++k)
          {
            auto at = [&](double sj, double sk) {
              Vec3 y = x;
              y[j] += sj * h;
              y[k] += sk * h;
              return u(y, t);
            };
            const Vec3 pp = at(1, 1), pm = at(1, -1), mp = at(-1, 1), mm = at(-1, -1);
            for (unsigned int i = 0; i < 3; ++i)
              H[i][j][k] = H[i][k][j] = (pp[i] - pm[i] - mp[i] + mm[i]) / (4 * h * h);
          }
      Vec3 b;
      for (unsigned int i = 0; i < 3; ++i)
        {
          double lap = 0, grad_div = 0;
          for (unsigned int j = 0; j < 3; ++j)
            {
              lap += H[i][j][j];
              grad_div += H[j][j][i];
            }
          b[i] = -(mu * lap + (divergence_free ? 0.0 : (lambda + mu) * grad_div));
        }
      return b;
    };
  }

  Vec3
  smooth_field(const Vec3 &x, double)
  {
    const double s = std::sin(M_PI * x[0]) * std::sin(M_PI * x[1]) * std::sin(M_PI * x[2]);
    return {s, 2 * s * x[0], 3 * s * (1 - x[1])};
  }

  // Divergence-free, zero on the boundary of the unit cube: u = curl(0, 0, psi), psi = phi^2.
  Vec3
  solenoidal_field(const Vec3 &x, double)
  {
    const double sx = std::sin(M_PI * x[0]), sy = std::sin(M_PI * x[1]), sz = std::sin(M_PI * x[2]);
    const double cx = std::cos(M_PI * x[0]), cy = std::cos(M_PI * x[1]);
    const double phi = sx * sy * sz;
    return {2 * phi * M_PI * sx * cy * sz, -2 * phi * M_PI * cx * sy * sz, 0.0};
  }

  double
  mms_error(const unsigned int n,
            const unsigned int degree,
            const double       nu,
            const bool         reduced,
            const VectorField &exact,
            const bool         divergence_free,
            const std::string &solver = "cg-amg")
  {
    Parameters p                        = unit_cube(n, degree);
    p.material.long_term_shear_modulus  = 1.0;
    p.material.poisson_ratio            = nu;
    p.discretization.reduced_volumetric = reduced;
    p.linear_solver.solver              = solver;
    p.linear_solver.tolerance           = 1e-12;
    const double mu = 1.0, lambda = 2 * mu * nu / (1 - 2 * nu);
    // The test of locking needs the locking element too: validate() refuses it, so construct the
    // material past the check through the bulk modulus.
    if (!reduced && nu > 0.45)
      p.material.bulk_modulus = lambda + 2.0 * mu / 3.0;
    ViscoelasticSolid solid(p, MPI_COMM_WORLD);
    clamp_all_faces(solid);
    solid.set_body_force(manufactured_body_force(exact, lambda, mu, divergence_free));
    solid.setup();
    const auto [e, norm] = solid.l2_error(exact);
    return e / norm;
  }
} // namespace

TEST(ContinuumElasticity, ManufacturedSolutionRatesQ1Q2)
{
  for (const unsigned int degree : {1u, 2u})
    {
      const std::vector<unsigned int> meshes =
          degree == 1 ? std::vector<unsigned int>{4, 8, 16} : std::vector<unsigned int>{2, 4, 8};
      std::vector<double> errors;
      for (const unsigned int n : meshes)
        errors.push_back(mms_error(n, degree, 0.3, false, smooth_field, false));
      for (std::size_t i = 1; i < errors.size(); ++i)
        {
          const double rate = std::log2(errors[i - 1] / errors[i]);
          measure("MMS Q" + std::to_string(degree) + " h=1/" + std::to_string(meshes[i]) +
                  " rel L2 error " + sci(errors[i]) + " rate " + sci(rate));
          if (i + 1 == errors.size())
            {
              EXPECT_NEAR(rate, degree + 1.0, 0.2);
            }
        }
    }
}

TEST(ContinuumElasticity, NearIncompressibleWithoutLocking)
{
  // nu = 0.499, divergence-free exact solution: a locking-free element converges to it whatever
  // the bulk modulus; the displacement-only Q1 element locks.
  const double locked  = mms_error(8, 1, 0.499, false, solenoidal_field, true, "direct");
  const double q1_sri  = mms_error(8, 1, 0.499, true, solenoidal_field, true, "direct");
  const double q2_sri  = mms_error(8, 2, 0.499, true, solenoidal_field, true, "direct");
  const double q1_soft = mms_error(8, 1, 0.3, false, solenoidal_field, true, "direct");
  measure("locking nu=0.499 rel L2 error: Q1 full (8^3) " + sci(locked) + ", Q1 reduced (8^3) " +
          sci(q1_sri) + ", Q2 reduced (8^3) " + sci(q2_sri) + "; Q1 full at nu=0.3 (8^3) " +
          sci(q1_soft));
  EXPECT_LT(q2_sri, 0.02);
  EXPECT_LT(q1_sri, 1.5 * q1_soft);
  EXPECT_GT(locked, 3.0 * q1_sri);
}

namespace
{
  // One Q1 cell with rollers on the x-, y-, z- faces: every field of uniaxial loading is
  // homogeneous, so the only error left is IDA's.
  Parameters
  sls_block(const double rtol)
  {
    Parameters p                          = unit_cube(1, 1);
    p.material.long_term_shear_modulus    = 1.0;
    p.material.poisson_ratio              = 0.3;
    p.material.branches                   = {{2.0, 1.0}};
    p.linear_solver.solver                = "direct";
    p.time_integration.relative_tolerance = rtol;
    p.time_integration.absolute_tolerance = 1e-3 * rtol;
    p.time_integration.initial_step       = 1e-5;
    return p;
  }

  void
  rollers(ViscoelasticSolid &solid)
  {
    auto zero = [](const Vec3 &, double) { return Vec3{0, 0, 0}; };
    solid.add_dirichlet(0, {true, false, false}, zero);
    solid.add_dirichlet(2, {false, true, false}, zero);
    solid.add_dirichlet(4, {false, false, true}, zero);
  }

  double
  creep_error(const double rtol, const bool finite_strain = false, const double sigma0 = 0.1)
  {
    Parameters p                   = sls_block(rtol);
    p.discretization.finite_strain = finite_strain;
    // The absolute tolerance is on the viscous strains, which scale with the load.
    p.time_integration.absolute_tolerance *= sigma0 / 0.1;
    const Material   &m  = p.material;
    const double      G0 = m.long_term_shear_modulus, G1 = m.branches[0].shear_modulus;
    const double      tau_c = m.branches[0].relaxation_time * (G0 + G1) / G0;
    ViscoelasticSolid solid(p, MPI_COMM_WORLD);
    rollers(solid);
    solid.add_traction(1, [=](const Vec3 &, const Vec3 &, double) { return Vec3{sigma0, 0, 0}; });
    solid.setup();
    auto exact = [&](double t) {
      const double J = 1 / G0 - (1 / G0 - 1 / (G0 + G1)) * std::exp(-t / tau_c);
      return sigma0 * (1.0 / (9.0 * m.bulk()) + J / 3.0);
    };
    double worst =
        std::abs(solid.evaluate({{1, 0.5, 0.5}}).displacement[0][0] - exact(0)) / exact(0);
    solid.advance_to(5 * tau_c, 0.25 * tau_c, [&](double t) {
      const double u = solid.evaluate({{1, 0.5, 0.5}}).displacement[0][0];
      worst          = std::max(worst, std::abs(u - exact(t)) / exact(t));
    });
    return worst;
  }

  double
  relaxation_error(const double rtol)
  {
    const Parameters p    = sls_block(rtol);
    const Material  &m    = p.material;
    const double     eps0 = 0.01, G0 = m.long_term_shear_modulus, G1 = m.branches[0].shear_modulus;
    const double     K = m.bulk(), tau = m.branches[0].relaxation_time;
    // Uniaxial stress: E*(s) = 9 K G*(s) / (3 K + G*(s)) is again a one-term Prony series.
    const double E_inf = 9 * K * G0 / (3 * K + G0), E_0 = 9 * K * (G0 + G1) / (3 * K + G0 + G1);
    const double tau_E = tau * (3 * K + G0 + G1) / (3 * K + G0);
    ViscoelasticSolid solid(p, MPI_COMM_WORLD);
    rollers(solid);
    solid.add_dirichlet(1, {true, false, false}, [=](const Vec3 &, double) {
      return Vec3{eps0, 0, 0};
    });
    solid.setup();
    auto   exact = [&](double t) { return eps0 * (E_inf + (E_0 - E_inf) * std::exp(-t / tau_E)); };
    double worst = std::abs(solid.boundary_reaction(1)[0] - exact(0)) / exact(0);
    solid.advance_to(5 * tau_E, 0.25 * tau_E, [&](double t) {
      worst = std::max(worst, std::abs(solid.boundary_reaction(1)[0] - exact(t)) / exact(t));
    });
    return worst;
  }
} // namespace

TEST(ContinuumViscoelasticity, StandardLinearSolidCreepAndRelaxation)
{
  std::vector<double> creep, relax;
  for (const double rtol : {1e-3, 1e-5, 1e-7})
    {
      creep.push_back(creep_error(rtol));
      relax.push_back(relaxation_error(rtol));
      measure("SLS rtol " + sci(rtol) + ": creep max rel error " + sci(creep.back()) +
              ", relaxation max rel error " + sci(relax.back()));
    }
  for (std::size_t i = 0; i < creep.size(); ++i)
    {
      EXPECT_LT(creep[i], 0.01);
      EXPECT_LT(relax[i], 0.01);
    }
  EXPECT_LT(creep[2], creep[0]);
  EXPECT_LT(relax[2], relax[0]);
  EXPECT_LT(creep[2], 1e-4);
  EXPECT_LT(relax[2], 1e-4);
}

TEST(ContinuumViscoelasticity, OscillatoryShearRecoversComplexModulus)
{
  // Homogeneous simple shear u = gamma(t) z e_x imposed on the whole boundary of one cell; the
  // shear stress is the reaction on the top face. Fitted with the rheology cases' sinusoid fit.
  Parameters p                          = unit_cube(1, 1);
  p.material.long_term_shear_modulus    = 1.0;
  p.material.poisson_ratio              = 0.3;
  p.material.branches                   = {{1.0, 1.0}, {2.0, 0.1}};
  p.linear_solver.solver                = "direct";
  p.time_integration.relative_tolerance = 1e-7;
  p.time_integration.absolute_tolerance = 1e-10;
  const double gamma0                   = 0.01;
  double       worst                    = 0;
  for (const double omega : {0.1, 0.316, 1.0, 3.16, 10.0, 31.6, 100.0})
    {
      // Start-up transients decay with the longest relaxation time.
      const double t_skip = std::max(2 * 2 * M_PI / omega, 10.0);
      const auto   fit    = oscillatory_shear_modulus(p, omega, gamma0, t_skip);
      const auto   g      = p.material.complex_shear_modulus(omega);
      const double e1     = std::abs(fit.storage / g.real() - 1),
                   e2     = std::abs(fit.loss / g.imag() - 1);
      measure("G* omega " + sci(omega) + ": G' " + sci(fit.storage) + " (exact " + sci(g.real()) +
              ", rel err " + sci(e1) + "), G'' " + sci(fit.loss) + " (exact " + sci(g.imag()) +
              ", rel err " + sci(e2) + ")");
      worst = std::max({worst, e1, e2});
    }
  EXPECT_LT(worst, 0.02);
}

TEST(ContinuumSolver, AmgIterationsBoundedUnderRefinement)
{
  std::vector<unsigned int> its;
  for (unsigned int level = 0; level < 4; ++level)
    {
      Parameters p                  = unit_cube(4, 1);
      p.geometry.block_max          = {2, 1, 1};
      p.geometry.subdivisions       = {4, 2, 2};
      p.geometry.global_refinements = level;
      // A small coarse level keeps the hierarchy several levels deep on every mesh, so the counts
      // show the asymptotic behaviour rather than the switch from a direct solve to AMG.
      p.linear_solver.amg_coarse_size     = 50;
      p.linear_solver.amg_smoother_sweeps = 3;
      p.linear_solver.amg_w_cycle         = true;
      p.material.long_term_shear_modulus  = 1.0;
      p.material.poisson_ratio            = 0.3;
      p.linear_solver.tolerance           = 1e-8;
      ViscoelasticSolid solid(p, MPI_COMM_WORLD);
      solid.add_dirichlet(0, {true, true, true}, [](const Vec3 &, double) {
        return Vec3{0, 0, 0};
      });
      solid.add_traction(1, [](const Vec3 &, const Vec3 &, double) {
        return Vec3{0.01, 0.005, 0.01};
      });
      const auto start = std::chrono::steady_clock::now();
      solid.setup();
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      its.push_back(solid.statistics().linear_iterations.front());
      measure("AMG-CG level " + std::to_string(level) + " dofs " + std::to_string(solid.n_dofs()) +
              " iterations " + std::to_string(its.back()) + " setup+solve " + sci(seconds) + " s");
    }
  EXPECT_LE(its.back(), 1.5 * its.front());
}

namespace
{
  Parameters
  refined_block()
  {
    Parameters p                       = unit_cube(2, 2);
    p.geometry.global_refinements      = 1;
    p.geometry.refinement_center       = {0.3, 0.6, 0.7};
    p.geometry.refinement_radius       = 0.2;
    p.geometry.local_refinements       = 1;
    p.material.long_term_shear_modulus = 1.0;
    p.material.branches                = {{0.5, 0.2}};
    return p;
  }

  std::vector<Vec3>
  random_points(const std::size_t n, const unsigned int seed)
  {
    std::mt19937                           gen(seed);
    std::uniform_real_distribution<double> d(0.0, 1.0);
    std::vector<Vec3>                      pts(n);
    for (auto &x : pts)
      x = {d(gen), d(gen), d(gen)};
    // Points on a cell face, an edge and a vertex: a point shared by cells is applied once.
    pts.push_back({0.5, 0.25, 0.25});
    pts.push_back({0.5, 0.5, 0.3});
    pts.push_back({0.5, 0.5, 0.5});
    return pts;
  }
} // namespace

TEST(ContinuumTransfer, PointForcesAndEvaluationAreAdjoint)
{
  ViscoelasticSolid solid(refined_block(), MPI_COMM_WORLD);
  solid.setup();
  const auto                       pts = random_points(40, 7);
  std::vector<Vec3>                forces(pts.size());
  Vec3                             total{0, 0, 0};
  std::mt19937                     gen(11);
  std::normal_distribution<double> nd;
  for (auto &f : forces)
    {
      f = {nd(gen), nd(gen), nd(gen)};
      for (unsigned int d = 0; d < 3; ++d)
        total[d] += f[d];
    }
  solid.apply_point_forces(pts, forces);
  solid.interpolate_displacement([](const Vec3 &x, double) {
    return Vec3{std::sin(3 * x[0]) * x[1], std::cos(2 * x[1] + x[2]), x[0] * x[2] * x[2]};
  });
  const auto values   = solid.evaluate(pts);
  double     f_dot_nu = 0, scale = 0;
  for (std::size_t p = 0; p < pts.size(); ++p)
    for (unsigned int d = 0; d < 3; ++d)
      {
        f_dot_nu += forces[p][d] * values.displacement[p][d];
        scale += std::abs(forces[p][d] * values.displacement[p][d]);
      }
  const double nt_f_dot_u = solid.point_load_dot_displacement();
  const Vec3   applied    = solid.total_point_load();
  measure("transfer: <N^T f,u> = " + sci(nt_f_dot_u) + ", <f,N u> = " + sci(f_dot_nu) +
          ", rel diff " + sci(std::abs(nt_f_dot_u - f_dot_nu) / scale) + "; total force error " +
          sci(std::abs(applied[0] - total[0]) + std::abs(applied[1] - total[1]) +
              std::abs(applied[2] - total[2])));
  EXPECT_NEAR(nt_f_dot_u, f_dot_nu, 1e-12 * scale);
  for (unsigned int d = 0; d < 3; ++d)
    EXPECT_NEAR(applied[d], total[d], 1e-12 * pts.size());
  // Evaluation reproduces the interpolated field where it is exactly representable.
  solid.interpolate_displacement([](const Vec3 &x, double) {
    return Vec3{x[0], 2 * x[1] - x[2], x[0] * x[1]};
  });
  const auto lin = solid.evaluate(pts);
  for (std::size_t p = 0; p < pts.size(); ++p)
    EXPECT_NEAR(lin.displacement[p][2], pts[p][0] * pts[p][1], 1e-12);
  EXPECT_THROW(solid.evaluate({{1.5, 0.5, 0.5}}), std::invalid_argument);
}

namespace
{
  // Creep of a locally refined block under point forces, evaluated at points: the comparison of
  // a distributed run against a run on one rank.
  std::string stats_line;

  std::vector<Vec3>
  coupled_like_run(MPI_Comm comm, double &seconds)
  {
    const auto start              = std::chrono::steady_clock::now();
    Parameters p                  = refined_block();
    p.discretization.degree       = 1;
    p.geometry.global_refinements = 2;
    p.linear_solver.tolerance     = 1e-10;
    ViscoelasticSolid solid(p, comm);
    solid.add_dirichlet(4, {true, true, true}, [](const Vec3 &, double) { return Vec3{0, 0, 0}; });
    solid.setup();
    const auto        pts = random_points(20, 3);
    std::vector<Vec3> forces(pts.size(), Vec3{0.01, -0.02, 0.005});
    solid.apply_point_forces(pts, forces);
    solid.advance_to(0.1);
    solid.apply_point_forces(pts, std::vector<Vec3>(pts.size(), Vec3{0, 0, 0.01}));
    solid.advance_to(0.3);
    auto values = solid.evaluate(pts);
    seconds     = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const auto   &st      = solid.statistics();
    unsigned long sum_its = 0;
    for (auto i : st.linear_iterations)
      sum_its += i;
    stats_line = "dofs " + std::to_string(solid.n_dofs()) + " internal variables " +
                 std::to_string(solid.n_internal_variables()) + " steps " +
                 std::to_string(st.time_steps) + " residuals " + std::to_string(st.residuals) +
                 " jacobians " + std::to_string(st.jacobian_setups) + " linear solves " +
                 std::to_string(st.linear_iterations.size()) + " CG iterations " +
                 std::to_string(sum_its);
    values.displacement.insert(
        values.displacement.end(), values.velocity.begin(), values.velocity.end());
    return values.displacement;
  }
} // namespace

TEST(ContinuumParallel, DistributedRunMatchesSingleRank)
{
  double     t_all = 0, t_one = 0;
  const auto distributed = coupled_like_run(MPI_COMM_WORLD, t_all);
  const auto serial      = coupled_like_run(MPI_COMM_SELF, t_one);
  double     diff = 0, norm = 0;
  for (std::size_t i = 0; i < serial.size(); ++i)
    for (unsigned int d = 0; d < 3; ++d)
      {
        diff = std::max(diff, std::abs(distributed[i][d] - serial[i][d]));
        norm = std::max(norm, std::abs(serial[i][d]));
      }
  measure("parallel run statistics: " + stats_line);
  measure("ranks " + std::to_string(dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD)) +
          ": max |u_N - u_1| / max |u| = " + sci(diff / norm) + "; run time " + sci(t_all) +
          " s on all ranks, " + sci(t_one) + " s on one");
  // IDA's step-size decisions see norms that differ by round-off between partitions, so the
  // runs agree to the time-integration tolerance (rtol = 1e-6), not to the linear one.
  EXPECT_LT(diff, 1e-5 * norm);
}

namespace
{
  // A large elastic block (half-space approximation) with its top face at z = 0, clamped at the
  // bottom; the mesh is graded towards the origin, where probe or pipette act.
  Parameters
  half_space(const double half_width, const unsigned int local_refinements)
  {
    Parameters p;
    p.geometry.shape              = "block";
    p.geometry.block_min          = {-half_width, -half_width, -half_width};
    p.geometry.block_max          = {half_width, half_width, 0};
    p.geometry.subdivisions       = {4, 4, 2};
    p.geometry.global_refinements = 1;
    p.geometry.refinement_center  = {0, 0, 0};
    p.geometry.refinement_radius  = 2.5;
    p.geometry.local_refinements  = local_refinements;
    p.linear_solver.tolerance     = 1e-8;
    return p;
  }

  double
  tip_cell_size(const Parameters &p)
  {
    return (p.geometry.block_max[0] - p.geometry.block_min[0]) / p.geometry.subdivisions[0] /
           std::pow(2.0, p.geometry.global_refinements + p.geometry.local_refinements);
  }
} // namespace

namespace
{
  // A rigid cone (half angle in degrees, tip radius) pressed along -z into the elastic
  // half-space (E = 1, nu = 0.3; block 160 x 160 x 80 um, tip cells 0.31 um, 6 x 6 contact points
  // per face) to `depth` at unit speed: the force sampled every `interval`.
  struct HalfSpaceIndentation
  {
    std::vector<double>             depth, force;
    dealii::types::global_dof_index n_dofs = 0;
  };

  HalfSpaceIndentation
  indent_half_space(const double half_angle_deg,
                    const double tip_radius,
                    const double depth,
                    const double interval)
  {
    Parameters   p                     = half_space(80, 6);
    const double nu                    = 0.3;
    const double E                     = 1.0;
    p.material.long_term_shear_modulus = E / (2 * (1 + nu));
    p.material.poisson_ratio           = nu;
    p.discretization.face_quadrature   = 6;
    ViscoelasticSolid solid(p, MPI_COMM_WORLD);
    solid.add_dirichlet(4, {true, true, true}, [](const Vec3 &, double) { return Vec3{0, 0, 0}; });
    ConeIndenter cone;
    cone.half_angle   = half_angle_deg * M_PI / 180;
    cone.tip_radius   = tip_radius;
    cone.penalty      = 20 * E / tip_cell_size(p);
    cone.boundary_ids = {5};
    cone.apex         = [](double t) { return Vec3{0, 0, -t}; };
    solid.set_indenter(cone);
    solid.setup();
    HalfSpaceIndentation run;
    solid.advance_to(depth, interval, [&](double t) {
      run.depth.push_back(t);
      run.force.push_back(-solid.indenter_force()[2]);
    });
    run.n_dofs = solid.n_dofs();
    return run;
  }
} // namespace

// Sneddon: a rigid 70-degree cone pressed 1 um into the elastic half-space (E = 1, nu = 0.3),
// F = (2/pi) E/(1-nu^2) tan(alpha) d^2. The block's contact radius at 1 um depth is 1.75 um. The
// refinement study behind this setting is in docs/continuum.md; a 40 x 40 x 20 block is 7 %
// stiff.
TEST(ContinuumContact, ConeIndentationMatchesSneddon)
{
  auto run = indent_half_space(70, 0, 1.0, 0.1);
  run.depth.insert(run.depth.begin(), 0.0);
  run.force.insert(run.force.begin(), 0.0);
  const auto fit =
      cellmech::analysis::fit_sneddon_cone(run.depth, run.force, 70 * M_PI / 180, 0.3, 0.4, 0.8);
  measure("Sneddon cone, " + std::to_string(run.n_dofs) +
          " dofs: E_fit / E = " + sci(fit.young_modulus) +
          " (least squares 0.4-0.8 um), two-point " + sci(fit.young_modulus_two_point));
  EXPECT_NEAR(fit.young_modulus, 1.0, 0.05);
  EXPECT_NEAR(fit.young_modulus_two_point, 1.0, 0.05);
}

// Hertz: the rounded tip (radius R_t = 2, an 18-degree cone beyond it) pressed 0.5 deep into the
// half-space touches with its spherical cap alone (the cap reaches R_t (1 - sin 18) = 1.38 up),
// F = (4/3) E/(1-nu^2) sqrt(R_t) d^(3/2). Contact radius sqrt(R_t d) = 1 at the end.
TEST(ContinuumContact, RoundedTipIndentationMatchesHertz)
{
  const double R_t = 2.0, nu = 0.3;
  const auto   run = indent_half_space(18, R_t, 0.5, 0.05);
  // Least squares of F = c d^(3/2) over 0.2-0.5.
  double sxy = 0, sxx = 0;
  for (std::size_t k = 0; k < run.depth.size(); ++k)
    if (run.depth[k] >= 0.2 - 1e-12)
      {
        const double x = std::pow(run.depth[k], 1.5);
        sxy += x * run.force[k];
        sxx += x * x;
      }
  const double E_fit = (sxy / sxx) * 3 * (1 - nu * nu) / (4 * std::sqrt(R_t));
  measure("Hertz, rounded tip R_t = 2, " + std::to_string(run.n_dofs) +
          " dofs: E_fit / E = " + sci(E_fit) + " (least squares of F = c d^1.5, 0.2-0.5)");
  EXPECT_NEAR(E_fit, 1.0, 0.05);
}

// Theret et al. 1988: aspirated length L = 3 Phi Delta P R_p / (2 pi E) of an elastic half-space
// (E = 1, nu = 0.49, locking-free integration) under a pipette of radius 1 and wall 1, Phi = 2.1,
// for three suction pressures in sequence (load steps of one `advance_to` each). Block
// 80 x 80 x 40, tip cells 0.31 um. The same run with the flat rim and with the rounded lip
// (capsule rim and inner wall).
namespace
{
  struct AspirationRun
  {
    std::vector<double>         length;
    std::vector<PipetteContact> contact;
    unsigned long               n_dofs = 0;
  };

  AspirationRun
  aspirate(const Pipette::Lip lip, const std::vector<double> &dp, const double wall)
  {
    Parameters   p                      = half_space(40, 5);
    const double nu                     = 0.49;
    const double E                      = 1.0;
    p.material.long_term_shear_modulus  = E / (2 * (1 + nu));
    p.material.poisson_ratio            = nu;
    p.discretization.reduced_volumetric = true;
    ViscoelasticSolid solid(p, MPI_COMM_WORLD);
    solid.add_dirichlet(4, {true, true, true}, [](const Vec3 &, double) { return Vec3{0, 0, 0}; });
    Pipette pipette;
    pipette.inner_radius     = 1;
    pipette.wall_thickness   = wall;
    pipette.penalty          = 20 * E / tip_cell_size(p);
    pipette.boundary_ids     = {5};
    pipette.lip              = lip;
    pipette.suction_pressure = [dp](double t) {
      return dp[std::min(static_cast<std::size_t>(t), dp.size() - 1)];
    };
    solid.set_pipette(pipette);
    solid.setup();
    AspirationRun run;
    run.n_dofs = solid.n_dofs();
    for (std::size_t i = 0; i < dp.size(); ++i)
      {
        solid.advance_to(i + 0.5);
        run.length.push_back(solid.evaluate({{0, 0, 0}}).displacement[0][2]);
        run.contact.push_back(solid.pipette_contact());
      }
    return run;
  }
} // namespace

TEST(ContinuumContact, AspirationMatchesTheret)
{
  const std::vector<double> dp{0.05, 0.1, 0.2};
  for (const auto lip : {Pipette::Lip::flat, Pipette::Lip::rounded})
    {
      const AspirationRun run  = aspirate(lip, dp, 1.0);
      const std::string   name = lip == Pipette::Lip::flat ? "flat rim" : "rounded lip";
      for (std::size_t i = 0; i < dp.size(); ++i)
        {
          const double theret = 3 * 2.1 * dp[i] / (2 * M_PI);
          const auto  &c      = run.contact[i];
          measure("Theret, " + name + ", Delta P = " + sci(dp[i]) + ", " +
                  std::to_string(run.n_dofs) + " dofs: L = " + sci(run.length[i]) +
                  ", L / L_Theret = " + sci(run.length[i] / theret) + "; rim force " +
                  sci(-c.force[2]) + " vs Delta P pi R_p^2 " + sci(dp[i] * M_PI) + "; lip " +
                  sci(c.lip_force) + ", wall " + sci(c.wall_force));
          if (lip == Pipette::Lip::flat)
            {
              EXPECT_GT(run.length[i] / theret, 0.9);
              EXPECT_LT(run.length[i] / theret, 1.1);
            }
          else
            {
              // Theret's formula is for a sharp flat rim. The rounded lip (radius w/2 = 0.5)
              // touches the flat surface first at r = R_p + w/2 and the surface between R_p and
              // R_p + w/2 is free to rise, so the tongue lies between Theret's length at R_p and
              // at R_p + w/2 (L is proportional to the radius): measured 1.19-1.21 x L_Theret(R_p).
              EXPECT_GT(run.length[i] / theret, 1.0);
              EXPECT_LT(run.length[i] / theret, 1.5);
            }
        }
    }
}

// The rounded lip in the (r, z) half-plane (R_p = 1, w = 1, mouth at z = 0, wall up to z = 5):
// gap and normal below the lip, beside the inner wall and around the lip's corner; the normal is
// continuous along a vertical line through the corner region; the normal is the gradient of the
// gap and the normal-normal penalty tangent eps n n^T matches finite differences of the force.
TEST(ContinuumContact, RoundedLipGapAndNormal)
{
  Pipette pipette;
  pipette.inner_radius   = 1;
  pipette.wall_thickness = 1;
  pipette.wall_length    = 5;
  pipette.lip            = Pipette::Lip::rounded;
  // Below the lip's lowest point (1.5, 0): vertical normal, gap = distance to z = 0.
  LipGap g = rounded_lip_gap(pipette, 1.5, -0.2);
  EXPECT_NEAR(g.gap, 0.2, 1e-14);
  EXPECT_NEAR(g.normal_r, 0.0, 1e-14);
  EXPECT_NEAR(g.normal_z, -1.0, 1e-14);
  EXPECT_FALSE(g.on_wall);
  // Beside the inner wall r = 1: radial normal towards the axis.
  g = rounded_lip_gap(pipette, 0.9, 2.0);
  EXPECT_NEAR(g.gap, 0.1, 1e-14);
  EXPECT_NEAR(g.normal_r, -1.0, 1e-14);
  EXPECT_NEAR(g.normal_z, 0.0, 1e-14);
  EXPECT_TRUE(g.on_wall);
  // Penetrating the wall: negative gap.
  g = rounded_lip_gap(pipette, 1.02, 3.0);
  EXPECT_NEAR(g.gap, -0.02, 1e-14);
  EXPECT_TRUE(g.on_wall);
  // Around the lip's lower half, from the inner wall (phi = pi) through the lowest point
  // (phi = 3 pi / 2) to the outer side: points at distance 0.6 from the circle's centre (1.5, 0.5).
  for (double phi = M_PI; phi <= 2 * M_PI + 1e-12; phi += M_PI / 12)
    {
      g = rounded_lip_gap(pipette, 1.5 + 0.6 * std::cos(phi), 0.5 + 0.6 * std::sin(phi));
      EXPECT_NEAR(g.gap, 0.1, 1e-13) << "phi = " << phi;
      EXPECT_NEAR(g.normal_r, std::cos(phi), 1e-13);
      EXPECT_NEAR(g.normal_z, std::sin(phi), 1e-13);
      if (phi > M_PI + 1e-9) // phi = pi is where the lip meets the straight wall
        {
          EXPECT_FALSE(g.on_wall);
        }
    }
  // Continuity along r = 0.95 from below the mouth to beside the wall: the normal turns from
  // (-0.83, -0.55) to (-1, 0) with |dn/dz| <= 1 / distance to the segment (>= 0.55).
  const double h     = 1e-3;
  double       worst = 0;
  LipGap       prev  = rounded_lip_gap(pipette, 0.95, -1.0);
  for (double z = -1.0 + h; z <= 2.0; z += h)
    {
      const LipGap next = rounded_lip_gap(pipette, 0.95, z);
      worst =
          std::max(worst, std::hypot(next.normal_r - prev.normal_r, next.normal_z - prev.normal_z));
      EXPECT_LT(std::abs(next.gap - prev.gap), 1.0001 * h);
      prev = next;
    }
  measure("rounded lip: largest normal change along r = 0.95 per dz = 1e-3: " + sci(worst));
  EXPECT_LT(worst, 1.01 * h / 0.55); // attained at z = 0.5, where the normal turns fastest
  // Gradient of the gap and the penalty tangent by central differences at penetrating points
  // below the lip, in the corner and beside the wall.
  const double eps   = 10;
  auto         force = [&](const double r, const double z) {
    const LipGap l = rounded_lip_gap(pipette, r, z);
    const double d = std::max(-l.gap, 0.0);
    return std::array<double, 2>{eps * d * l.normal_r, eps * d * l.normal_z};
  };
  double worst_grad = 0, worst_tangent = 0;
  for (const auto &[r, z] : std::vector<std::pair<double, double>>{
           {1.5, 0.01}, {1.3, 0.05}, {1.05, 0.3}, {1.02, 0.5}, {1.01, 2.0}, {1.2, 0.2}})
    {
      const double fd = 1e-6;
      g               = rounded_lip_gap(pipette, r, z);
      ASSERT_LT(g.gap, 0.0);
      const double dg_dr =
          (rounded_lip_gap(pipette, r + fd, z).gap - rounded_lip_gap(pipette, r - fd, z).gap) /
          (2 * fd);
      const double dg_dz =
          (rounded_lip_gap(pipette, r, z + fd).gap - rounded_lip_gap(pipette, r, z - fd).gap) /
          (2 * fd);
      worst_grad = std::max(worst_grad, std::hypot(dg_dr - g.normal_r, dg_dz - g.normal_z));
      // n . dF/dp . n = -eps: the body's residual -F has the tangent eps n n^T along n.
      const auto   fp = force(r + fd * g.normal_r, z + fd * g.normal_z);
      const auto   fm = force(r - fd * g.normal_r, z - fd * g.normal_z);
      const double nn = ((fp[0] - fm[0]) * g.normal_r + (fp[1] - fm[1]) * g.normal_z) / (2 * fd);
      worst_tangent   = std::max(worst_tangent, std::abs(-nn - eps) / eps);
    }
  measure("rounded lip: |grad g - n| <= " + sci(worst_grad) + ", normal-normal tangent error " +
          sci(worst_tangent));
  EXPECT_LT(worst_grad, 1e-6);
  EXPECT_LT(worst_tangent, 1e-6);
}

// A large suction (Delta P = 1.5 E on the half-space of AspirationMatchesTheret, aspirated length
// about 1.5 R_p, a soft-body stand-in) with a thin rounded wall (w = 0.5) pushes the tongue against
// the inner wall: nonzero force from wall points; the deepest penetration is the penalty depth of a
// contact pressure below 2 Delta P (suction pulls the tongue onto the lip with about Delta P, with
// a concentration at the inner edge) and a fifth of the lip radius w/2.
TEST(ContinuumContact, AspiratedTongueTouchesInnerWall)
{
  const AspirationRun run = aspirate(Pipette::Lip::rounded, {1.5}, 0.5);
  const auto         &c   = run.contact[0];
  const double        eps = 20 / tip_cell_size(half_space(40, 5));
  measure("tongue against the wall, Delta P = 1.5: L = " + sci(run.length[0]) + "; lip force " +
          sci(c.lip_force) + ", wall force " + sci(c.wall_force) + ", net z " + sci(-c.force[2]) +
          " vs Delta P pi R_p^2 " + sci(1.5 * M_PI) + "; deepest " + sci(c.max_depth) +
          ", largest traction " + sci(c.max_traction) + " (eps = " + sci(eps) + ")");
  EXPECT_GT(c.wall_force, 0.0);
  EXPECT_NEAR(c.max_depth, c.max_traction / eps, 1e-12);
  EXPECT_LT(c.max_depth, 2 * 1.5 / eps);
  EXPECT_LT(c.max_depth, 0.2 * 0.25);
}

// ------------------------------------------------------------------ finite strain
namespace
{
  Vec3
  deformation_field(const Vec3 &x, const double amplitude)
  {
    return {amplitude * std::sin(x[0] + 0.5 * x[1]) * x[0],
            amplitude * x[0] * (x[2] - 0.3),
            amplitude * std::cos(x[1]) * x[0] * x[2]};
  }
} // namespace

// The Newton matrix (with the branch strains eliminated) against central differences of the
// residual, on a strongly deformed state (|grad u| ~ 0.3): for Q1 and Q2, alpha = 10 (an IDA step)
// and alpha = infinity (the instantaneous matrix of the equilibrium Newton).
TEST(ContinuumFiniteStrain, NewtonMatrixMatchesFiniteDifferences)
{
  for (const unsigned int degree : {1u, 2u})
    for (const bool finite : {true, false})
      {
        Parameters p                       = unit_cube(degree == 1 ? 2 : 1, degree);
        p.discretization.finite_strain     = finite;
        p.material.long_term_shear_modulus = 1.0;
        p.material.poisson_ratio           = 0.3;
        p.material.branches                = {{0.5, 0.2}, {0.3, 2.0}};
        p.linear_solver.solver             = "direct";
        ViscoelasticSolid solid(p, MPI_COMM_WORLD);
        solid.add_dirichlet(0, {true, true, true}, [](const Vec3 &, double) {
          return Vec3{0, 0, 0};
        });
        solid.setup();
        solid.interpolate_displacement(
            [](const Vec3 &x, double) { return deformation_field(x, 0.3); });
        for (const double alpha : {10.0, std::numeric_limits<double>::infinity()})
          {
            const double e = solid.jacobian_consistency_error(alpha, 1e-6, 3);
            measure(std::string(finite ? "finite" : "small") + " strain, Q" +
                    std::to_string(degree) + ", alpha " + sci(alpha) +
                    ": |J^-1 (FD Jacobian v) - v| / |v| = " + sci(e));
            EXPECT_LT(e, 1e-6);
          }
      }
}

// A tiny load: finite and small strain agree to the order of the strain (~1e-5).
TEST(ContinuumFiniteStrain, SmallLoadLimitEqualsSmallStrain)
{
  std::vector<Vec3> points{{2, 0.5, 0.5}, {1, 1, 1}, {1.5, 0.2, 0.8}};
  std::vector<Vec3> u[2];
  for (const bool finite : {false, true})
    {
      Parameters p                       = unit_cube(2, 2);
      p.geometry.block_max               = {2, 1, 1};
      p.geometry.subdivisions            = {4, 2, 2};
      p.discretization.finite_strain     = finite;
      p.material.long_term_shear_modulus = 1.0;
      p.material.poisson_ratio           = 0.3;
      ViscoelasticSolid solid(p, MPI_COMM_WORLD);
      solid.add_dirichlet(0, {true, true, true}, [](const Vec3 &, double) {
        return Vec3{0, 0, 0};
      });
      solid.add_traction(1, [](const Vec3 &, const Vec3 &, double) {
        return Vec3{1e-6, 0.5e-6, 1e-6};
      });
      solid.setup();
      u[finite] = solid.evaluate(points).displacement;
    }
  double diff = 0, norm = 0;
  for (std::size_t i = 0; i < points.size(); ++i)
    for (unsigned int d = 0; d < 3; ++d)
      {
        diff = std::max(diff, std::abs(u[1][i][d] - u[0][i][d]));
        norm = std::max(norm, std::abs(u[0][i][d]));
      }
  measure("small-load limit (traction 1e-6 G): max |u_finite - u_small| / max |u| = " +
          sci(diff / norm) + ", max |u| = " + sci(norm));
  EXPECT_LT(diff, 1e-4 * norm);
}

// Homogeneous uniaxial stretch to lambda = 1.6 (rollers on x-, y-, z-, u_x prescribed on x+,
// lateral faces free) in 5 load steps: the nominal stress P_11 (reaction on the unit reference
// face) and the lateral stretch mu against the analytic compressible neo-Hookean solution,
// S_22 = G (1 - 1/mu^2) + lambda_L ln(lambda mu^2) / mu^2 = 0.
TEST(ContinuumFiniteStrain, UniaxialStretchMatchesNeoHooke)
{
  const double G = 1.0, nu = 0.3, stretch = 1.6;
  Parameters   p                     = unit_cube(1, 1);
  p.discretization.finite_strain     = true;
  p.material.long_term_shear_modulus = G;
  p.material.poisson_ratio           = nu;
  p.linear_solver.solver             = "direct";
  const double      K                = p.material.bulk();
  const double      lam              = K - 2.0 / 3.0 * G;
  ViscoelasticSolid solid(p, MPI_COMM_WORLD);
  auto              zero = [](const Vec3 &, double) { return Vec3{0, 0, 0}; };
  solid.add_dirichlet(0, {true, false, false}, zero);
  solid.add_dirichlet(2, {false, true, false}, zero);
  solid.add_dirichlet(4, {false, false, true}, zero);
  solid.add_dirichlet(1, {true, false, false}, [=](const Vec3 &, double t) {
    return Vec3{(stretch - 1) * t, 0, 0};
  });
  solid.setup();
  double worst_p = 0, worst_mu = 0;
  solid.advance_to(1.0, 0.2, [&](double t) {
    const double l  = 1 + (stretch - 1) * t;
    double       mu = 1;
    for (int it = 0; it < 50; ++it)
      {
        const double f = G * (1 - 1 / (mu * mu)) + lam * std::log(l * mu * mu) / (mu * mu);
        const double df =
            2 * G / (mu * mu * mu) + lam * (2 / mu - 2 * std::log(l * mu * mu)) / (mu * mu * mu);
        mu -= f / df;
      }
    const double S11  = G * (1 - 1 / (l * l)) + lam * std::log(l * mu * mu) / (l * l);
    const double P11  = l * S11;
    const double P_h  = solid.boundary_reaction(1)[0];
    const double mu_h = 1 + solid.evaluate({{1, 1, 1}}).displacement[0][1];
    worst_p           = std::max(worst_p, std::abs(P_h - P11) / P11);
    worst_mu          = std::max(worst_mu, std::abs(mu_h - mu) / (1 - mu));
    if (t > 0.99)
      measure("uniaxial stretch " + sci(l) + ": P_11 = " + sci(P_h) + " (neo-Hooke " + sci(P11) +
              ", small strain " + sci(9 * K * G / (3 * K + G) * (l - 1)) + "), lateral stretch " +
              sci(mu_h) + " (neo-Hooke " + sci(mu) + ")");
  });
  measure("uniaxial stretch to 1.6 in 5 steps: max rel. error P_11 " + sci(worst_p) +
          ", lateral contraction " + sci(worst_mu));
  EXPECT_LT(worst_p, 1e-6);
  EXPECT_LT(worst_mu, 1e-6);
}

// SLS creep of the finite-strain solid under a small load (sigma_0 = 1e-4 G_inf): the small-
// strain analytic creep curve within 1 %, as the small-strain solid.
TEST(ContinuumFiniteStrain, CreepInTheSmallLoadLimit)
{
  const double finite = creep_error(1e-5, true, 1e-4);
  const double small  = creep_error(1e-5, false, 1e-4);
  measure("SLS creep, sigma0 = 1e-4, rtol 1e-5: max rel. error of u(t) finite strain " +
          sci(finite) + ", small strain " + sci(small));
  // Criterion of the issue: 1 %. The small-strain error is IDA's (as in the creep test); the
  // finite-strain solid adds an O(strain) = O(1e-4) difference.
  EXPECT_LT(finite, 1e-2);
  EXPECT_LT(std::abs(finite - small), 1e-3);
}

namespace
{
  // An elastic cube whose CG may take one iteration: any solve with a load fails.
  Parameters
  cube_with_one_cg_iteration()
  {
    Parameters p                       = unit_cube(4, 2);
    p.material.long_term_shear_modulus = 1.0;
    p.material.poisson_ratio           = 0.3;
    p.linear_solver.solver             = "cg-amg";
    p.linear_solver.tolerance          = 1e-12;
    p.linear_solver.max_iterations     = 1;
    return p;
  }
} // namespace

// A linear solve that cannot converge in the iterations it is given is a SolveFailure naming the
// solver, the iterations and residual, the parameter to change and when (docs/reliability.md); the
// program reports it as a failed run (exit 3).
TEST(ContinuumFaults, LinearSolveThatDoesNotConvergeNamesWhatAndWhen)
{
  const Parameters  p = cube_with_one_cg_iteration();
  ViscoelasticSolid solid(p, MPI_COMM_WORLD);
  clamp_all_faces(solid);
  solid.set_body_force([](const Vec3 &x, double) { return Vec3{0, 0, std::sin(M_PI * x[0])}; });
  try
    {
      solid.setup();
      FAIL() << "no SolveFailure with one CG iteration";
    }
  catch (const SolveFailure &failure)
    {
      const std::string what = failure.what();
      std::cout << what << "\n";
      EXPECT_EQ(what.rfind("continuum: the cg-amg linear solve did not converge: 1 iterations, "
                           "residual ",
                           0),
                0u)
          << what;
      EXPECT_NE(what.find("Continuum/Linear solver/Maximum iterations"), std::string::npos) << what;
      EXPECT_NE(what.find("in the initial equilibrium (t = 0)"), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
}

// A solve that fails saves the last good state (docs/reliability.md): the state before the
// failing advance, written atomically as a checkpoint that a solid set up alike reads back.
TEST(ContinuumFaults, FailedSolveSavesTheLastGoodState)
{
  const Parameters  p = cube_with_one_cg_iteration();
  const std::string path =
      (std::filesystem::temp_directory_path() / "cellmech_continuum_last_good.h5").string();
  std::filesystem::remove(path);
  ViscoelasticSolid solid(p, MPI_COMM_WORLD);
  clamp_all_faces(solid);
  solid.set_failure_state_path(path);
  solid.setup(); // no load yet: equilibrium without a solve
  solid.apply_point_forces({Vec3{0.5, 0.5, 0.5}}, {Vec3{0, 0, 1}});
  try
    {
      solid.advance_to(1.0, 0.5, [](double) {});
      FAIL() << "no SolveFailure with one CG iteration";
    }
  catch (const SolveFailure &failure)
    {
      const std::string what = failure.what();
      std::cout << what << "\n";
      EXPECT_NE(what.find("advancing from t = 0 to 1; last good state (t = 0) saved to " + path),
                std::string::npos)
          << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  ASSERT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  EXPECT_EQ(solid.time(), 0.0);
  ViscoelasticSolid reader(p, MPI_COMM_WORLD);
  clamp_all_faces(reader);
  reader.setup();
  reader.read_checkpoint(path);
  EXPECT_EQ(reader.time(), 0.0);
  EXPECT_EQ(reader.evaluate({Vec3{0.5, 0.5, 0.5}}).displacement[0][2], 0.0);
  std::filesystem::remove(path);
}

TEST(ContinuumInput, BadValuesAreRefusedWithTheirParameter)
{
  auto refused = [](const Parameters &p, const std::string &parameter) {
    try
      {
        ViscoelasticSolid solid(p, MPI_COMM_WORLD);
      }
    catch (const ContinuumInputError &e)
      {
        EXPECT_EQ(e.parameter(), parameter) << e.what();
        return;
      }
    ADD_FAILURE() << "accepted bad " << parameter;
  };
  Parameters p                       = unit_cube(1, 1);
  p.material.long_term_shear_modulus = 0;
  refused(p, "Long-term shear modulus");
  p                   = unit_cube(1, 1);
  p.material.branches = {{-1.0, 1.0}};
  refused(p, "Branch shear moduli");
  p.material.branches = {{1.0, 0.0}};
  refused(p, "Branch relaxation times");
  p                        = unit_cube(1, 1);
  p.material.poisson_ratio = 0.5;
  refused(p, "Poisson ratio");
  Parameters finite                        = unit_cube(1, 1);
  finite.discretization.finite_strain      = true;
  finite.discretization.reduced_volumetric = true;
  refused(finite, "Strain");
  p.material.poisson_ratio = 0.49;
  refused(p, "Poisson ratio");
  p.discretization.reduced_volumetric = true;
  EXPECT_NO_THROW(ViscoelasticSolid(p, MPI_COMM_WORLD));
  p.material.poisson_ratio = 0.5;
  refused(p, "Poisson ratio");

  Parameters ball     = unit_cube(1, 1);
  ball.geometry.shape = "ball";
  ViscoelasticSolid solid(ball, MPI_COMM_WORLD);
  Pipette           pipette;
  pipette.inner_radius     = 1.2;
  pipette.wall_thickness   = 0.2;
  pipette.penalty          = 10;
  pipette.suction_pressure = [](double) { return 0.1; };
  try
    {
      solid.set_pipette(pipette);
      ADD_FAILURE() << "a pipette wider than the cell was accepted";
    }
  catch (const ContinuumInputError &e)
    {
      EXPECT_EQ(e.parameter(), "Pipette radius");
    }

  // Through the scene parameters: mismatched branch lists.
  dealii::ParameterHandler prm;
  Parameters::declare_parameters(prm);
  prm.parse_input_from_string(
      "subsection Continuum\n subsection Material\n  set Branch shear moduli = 1, 2\n"
      "  set Branch relaxation times = 1\n end\nend\n");
  Parameters parsed;
  EXPECT_THROW(parsed.parse_parameters(prm), ContinuumInputError);
}

TEST(ContinuumCalibration, PronySeriesFitReproducesData)
{
  Material truth;
  truth.long_term_shear_modulus = 0.5;
  truth.branches                = {{2.0, 1.0}, {1.0, 0.01}};
  std::vector<double> f, g1, g2;
  for (double lf = -2; lf <= 2.001; lf += 0.25)
    {
      f.push_back(std::pow(10.0, lf));
      const auto g = truth.complex_shear_modulus(2 * M_PI * f.back());
      g1.push_back(g.real());
      g2.push_back(g.imag());
    }
  const auto fit = fit_prony_series(f, g1, g2, 4.0, 0.3);
  measure("Prony fit of a 2-branch series over 4 decades: " +
          std::to_string(fit.material.branches.size()) + " branches, rel rms error " +
          sci(fit.relative_rms_error));
  EXPECT_LT(fit.relative_rms_error, 0.02);
  EXPECT_NO_THROW(fit.material.validate(false));
}

// A contact placed on another axis is the same contact seen in its frame: the pipette along +z
// placed with its mouth at m on the axis -y gives, at every body point, the depth of the local
// point and its normal turned back; the suction at the body's pole facing the pipette pulls along
// the pipette axis.
namespace
{
  /// The rounded-lip pipette of the placed-contact tests: bore 1, wall 0.4, wall length 3.
  Pipette
  rounded_test_pipette(const bool linearized, const double penalty, const double suction)
  {
    Pipette pip;
    pip.inner_radius     = 1;
    pip.wall_thickness   = 0.4;
    pip.wall_length      = 3;
    pip.lip              = Pipette::Lip::rounded;
    pip.linearized       = linearized;
    pip.penalty          = penalty;
    pip.suction_pressure = [suction](double) { return suction; };
    pip.boundary_ids     = {0};
    return pip;
  }
} // namespace

namespace
{
  // depth * n of a contact at (X, u), the penalty traction per unit penalty (0 outside).
  dealii::Tensor<1, 3>
  unit_penalty_traction(const ContactBoundary      &contact,
                        const dealii::Point<3>     &X,
                        const dealii::Tensor<1, 3> &u)
  {
    const ContactPoint c = contact.gap(X, u, 0);
    return c.depth > 0 ? dealii::Tensor<1, 3>(c.depth * c.normal) : dealii::Tensor<1, 3>();
  }

  // d(depth n)/du at (X, u) by central differences of step 1e-6.
  dealii::Tensor<2, 3>
  central_difference_jacobian(const ContactBoundary      &contact,
                              const dealii::Point<3>     &X,
                              const dealii::Tensor<1, 3> &u)
  {
    dealii::Tensor<2, 3> fd;
    const double         h = 1e-6;
    for (unsigned int j = 0; j < 3; ++j)
      {
        dealii::Tensor<1, 3> du;
        du[j]                         = h;
        const dealii::Tensor<1, 3> df = (unit_penalty_traction(contact, X, u + du) -
                                         unit_penalty_traction(contact, X, u - du)) /
                                        (2 * h);
        for (unsigned int i = 0; i < 3; ++i)
          fd[i][j] = df[i];
      }
    return fd;
  }

  // The same derivative as the Newton matrix's contact block has it: -n n + depth dn/dx.
  dealii::Tensor<2, 3>
  analytic_jacobian(const ContactPoint &c)
  {
    return -outer_product(c.normal, c.normal) + c.depth * c.normal_derivative;
  }
} // namespace

// The penalty traction eps * depth * n of the rounded lip, placed on an axis: its derivative in
// u is eps (-n n + depth dn/dx) (the Newton matrix's contact block). Central differences at
// penetrating points around the lip's end, the corner and the inner wall, for the displaced
// radius and the linearized one. Without dn/dx the coupled microinjection's Newton converged
// linearly (a third per iteration) once the ball pressed on the rim.
TEST(ContinuumContact, PenaltyTractionTangentMatchesFiniteDifferences)
{
  for (const bool linearized : {false, true})
    {
      const Pipette       pip = rounded_test_pipette(linearized, 1, 0);
      const Vec3          m{1, 2, 3}, axis{0.3, -2, 0.5};
      const PlacedContact placed(std::make_shared<PipetteBoundary>(pip), {0}, m, axis);
      std::mt19937        gen(7);
      std::uniform_real_distribution<double> U(-1.5, 1.5);
      double                                 worst = 0, worst_without = 0;
      int                                    tested = 0;
      for (int k = 0; k < 20000 && tested < 200; ++k)
        {
          const dealii::Point<3>     X(m[0] + U(gen), m[1] + U(gen), m[2] + U(gen));
          const dealii::Tensor<1, 3> u({0.1 * U(gen), 0.1 * U(gen), 0.1 * U(gen)});
          const ContactPoint         c = placed.gap(X, u, 0);
          // Inside, away from the contact edge and from the core segment itself.
          if (!(c.depth > 0.01 && c.depth < 0.15))
            continue;
          ++tested;
          const dealii::Tensor<2, 3> analytic = analytic_jacobian(c);
          const dealii::Tensor<2, 3> without  = -outer_product(c.normal, c.normal);
          const dealii::Tensor<2, 3> fd       = central_difference_jacobian(placed, X, u);
          worst                               = std::max(worst, (analytic - fd).norm());
          worst_without                       = std::max(worst_without, (without - fd).norm());
        }
      measure(std::string("placed rounded lip, ") + (linearized ? "linearized" : "displaced") +
              " radius: " + std::to_string(tested) + " points, |d(depth n)/du - FD| <= " +
              sci(worst) + " (without dn/dx: " + sci(worst_without) + ")");
      EXPECT_GE(tested, 100);
      EXPECT_LT(worst, 1e-6);
      EXPECT_GT(worst_without, 0.05); // the term matters at these depths
    }
}

// The rounded cone tip (the particle probe's spherical cap, tip radius R_t): the profile is
// the sphere out to r = R_t cos(alpha) and the flank beyond, continuous with its slope; far
// from the axis it is the sharp cone lowered by R_t (1/sin(alpha) - 1), the cone's virtual
// apex lying that far below the cap's lowest point. For the displaced
// point's gap, depth = R_t - |x - c| in the cap and the flank's distance outside it, and the
// traction's derivative matches central differences in both parts.
TEST(ContinuumContact, RoundedConeTipProfileAndTangent)
{
  ConeIndenter cone;
  cone.half_angle   = 18 * M_PI / 180;
  cone.tip_radius   = 0.5;
  cone.penalty      = 1;
  cone.boundary_ids = {0};
  cone.apex         = [](double) { return Vec3{0.2, -0.1, 1.0}; };
  const ConeIndenterBoundary rounded(cone);
  ConeIndenter               sharp_cone = cone;
  sharp_cone.tip_radius                 = 0;
  const ConeIndenterBoundary sharp(sharp_cone);
  const double               th = cone.half_angle, R = cone.tip_radius;
  const double               rt = R * std::cos(th);
  EXPECT_NEAR(
      rounded.profile_height(rt * (1 - 1e-12)), rounded.profile_height(rt * (1 + 1e-12)), 1e-10);
  const double h         = 1e-7;
  const double slope_in  = (rounded.profile_height(rt) - rounded.profile_height(rt - h)) / h;
  const double slope_out = (rounded.profile_height(rt + h) - rounded.profile_height(rt)) / h;
  EXPECT_NEAR(slope_in, 1 / std::tan(th), 1e-5);
  EXPECT_NEAR(slope_out, 1 / std::tan(th), 1e-5);
  EXPECT_NEAR(
      sharp.profile_height(3.0) - rounded.profile_height(3.0), R * (1 / std::sin(th) - 1), 1e-12);
  EXPECT_NEAR(rounded.profile_height(0.1), R - std::sqrt(R * R - 0.01), 1e-15);

  cone.linearized = false;
  const ConeIndenterBoundary displaced(cone);
  // On the axis, 0.1 above the lowest point: 0.1 deep along -z.
  const ContactPoint axis_point =
      displaced.gap(dealii::Point<3>(0.2, -0.1, 1.1), dealii::Tensor<1, 3>(), 0);
  EXPECT_NEAR(axis_point.depth, 0.1, 1e-14);
  EXPECT_NEAR(axis_point.normal[2], -1, 1e-14);
  std::mt19937                           gen(11);
  std::uniform_real_distribution<double> U(-1, 1);
  double                                 worst = 0, worst_depth_jump = 0;
  int                                    in_cap = 0, on_flank = 0;
  for (int k = 0; k < 40000 && (in_cap < 100 || on_flank < 100); ++k)
    {
      const dealii::Point<3>     X(0.2 + U(gen), -0.1 + U(gen), 1.0 + 1.0 + U(gen));
      const dealii::Tensor<1, 3> u({0.05 * U(gen), 0.05 * U(gen), 0.05 * U(gen)});
      const ContactPoint         c = displaced.gap(X, u, 0);
      if (!(c.depth > 0.01 && c.depth < 0.1))
        continue;
      const dealii::Point<3> x = X + u;
      const double           q_len =
          std::sqrt(std::pow(x[0] - 0.2, 2) + std::pow(x[1] + 0.1, 2) + std::pow(x[2] - 1.5, 2));
      const bool cap = -(x[2] - 1.5) >= q_len * std::sin(th);
      // Away from the junction, where the two parts' curvatures differ.
      if (std::abs(-(x[2] - 1.5) - q_len * std::sin(th)) < 0.02)
        continue;
      (cap ? in_cap : on_flank) += 1;
      worst = std::max(
          worst, (analytic_jacobian(c) - central_difference_jacobian(displaced, X, u)).norm());
    }
  // Across the junction the depth is continuous: the flank is the sphere's tangent plane there.
  for (int k = 0; k <= 100; ++k)
    {
      const double     phi = -th + (k - 50) * 1e-4; // angle of x - c below the horizontal
      const double     len = R - 0.05;
      dealii::Point<3> x(0.2 + len * std::cos(phi), -0.1, 1.5 + len * std::sin(phi));
      const double     depth_here = displaced.gap(x, dealii::Tensor<1, 3>(), 0).depth;
      worst_depth_jump            = std::max(worst_depth_jump, std::abs(depth_here - 0.05));
    }
  measure("rounded cone tip: " + std::to_string(in_cap) + " cap and " + std::to_string(on_flank) +
          " flank points, |d(depth n)/du - FD| <= " + sci(worst) +
          "; depth across the cap-flank junction within " + sci(worst_depth_jump) + " of 0.05");
  EXPECT_GE(in_cap, 100);
  EXPECT_GE(on_flank, 100);
  EXPECT_LT(worst, 1e-6);
  EXPECT_LT(worst_depth_jump, 1e-4);
}

TEST(ContinuumContact, PlacedPipetteIsTheLocalOneTurned)
{
  auto       local = std::make_shared<PipetteBoundary>(rounded_test_pipette(false, 10, 2.0));
  const Vec3 m{1, 2, 3}, axis{0, -2, 0};
  const PlacedContact placed(local, {0}, m, axis);
  EXPECT_EQ(placed.name(), "pipette");
  const dealii::Point<3> mouth(m[0], m[1], m[2]);
  const auto             a = placed.to_local(mouth + dealii::Tensor<1, 3>({0, -1, 0}));
  EXPECT_NEAR(a.distance(dealii::Point<3>(0, 0, 1)), 0, 1e-14);
  std::mt19937                           gen(4);
  std::uniform_real_distribution<double> U(-1.6, 1.6);
  int                                    touching = 0;
  for (int k = 0; k < 200; ++k)
    {
      const dealii::Point<3>     X(m[0] + U(gen), m[1] + U(gen), m[2] + U(gen));
      const dealii::Tensor<1, 3> u({0.1 * U(gen), 0.1 * U(gen), 0.1 * U(gen)});
      const ContactPoint         body = placed.gap(X, u, 0);
      const ContactPoint         ref  = local->gap(placed.to_local(X), placed.to_local(u), 0);
      EXPECT_NEAR(body.depth, ref.depth, 1e-14);
      EXPECT_NEAR((placed.to_local(body.normal) - ref.normal).norm(), 0, 1e-14);
      touching += body.depth > 0;
    }
  EXPECT_GT(touching, 10);
  // The pole of a body below the mouth (outward normal along the axis, -y).
  dealii::Tensor<1, 3> t;
  EXPECT_TRUE(placed.add_surface_traction(
      mouth + dealii::Tensor<1, 3>({0, 0.5, 0}), dealii::Tensor<1, 3>({0, -1, 0}), 0, t));
  EXPECT_NEAR((t - dealii::Tensor<1, 3>({0, -2, 0})).norm(), 0, 1e-14);
  EXPECT_FALSE(placed.add_surface_traction(
      mouth + dealii::Tensor<1, 3>({0, 0.5, 0}), dealii::Tensor<1, 3>({0, 1, 0}), 0, t));
  EXPECT_THROW((void)PlacedContact(local, {0}, m, {0, 0, 0}), ContinuumInputError);
}
