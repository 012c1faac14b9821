// The surface-elastic membrane on the boundary of the solid (set_surface_membrane): an inflated
// ball against the generalised Young-Laplace balance, the Newton matrix against finite
// differences of the residual, and a zero weight or the scene parameters against the API.
#include "continuum/viscoelastic_solid.h"
#include "measure.h"

#include <deal.II/base/parameter_handler.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

using namespace cellmech::continuum;
using namespace cellmech::continuum::testing;

namespace
{
  // A ball of radius R (shear modulus G, Poisson ratio nu, bulk modulus K) with the membrane
  // (mu_s, K_s) on its curved surface, pulled outwards by the uniform traction p n.
  //
  // Uniform dilation u = e x is the exact solution. Bulk: eps = e I, sigma = 3 K e I, div sigma =
  // 0. Surface: eps_s = P eps P = e P, tr eps_s = 2 e, dev_s eps_s = 0, so sigma_s = 2 K_s e P, a
  // uniform isotropic tension s = 2 K_s e. Equilibrium of a surface element (bulk traction from
  // inside -sigma n, external traction t, the surface stress divergence) reads
  //   sigma n = t + div_s sigma_s,   div_s (s P) = -s (div_s n) n = -(2 s / R) n on a sphere,
  // so 3 K e = p - 4 K_s e / R (the Young-Laplace jump of the membrane tension, 2 s / R):
  //   e = p / (3 K + 4 K_s / R),   u_r(R) = e R.
  // The same from the energy 6 pi R^3 K e^2 + 8 pi R^2 K_s e^2 - 4 pi R^3 p e, stationary in e.
  //
  // A floating ball is singular, so the bottom is flattened (Flattening fraction) and the exact
  // u = e x is prescribed on the flat patch. A membrane ending at that patch would fold over the
  // partly flattened faces around it, and the tension times the fold angle is a line force that
  // does not shrink with h (it moved the whole ball by 0.3 e R). The membrane is therefore faded
  // out towards the patch with a smooth weight w(z) (0 below z0, 1 above z1): then
  //   div_s (s w P) = s grad_s w - (2 s w / R) n,
  // and the traction t = (3 K e + 2 s w / R) n - s grad_s w keeps u = e x exact. Above z1 it is
  // the uniform p n of the Young-Laplace balance, below z0 the bulk alone (which the elements
  // reproduce exactly: uniform stress, the traction on the faces' own normals). What remains is
  // the discretisation of the membrane on the polyhedral surface (MappingQ1: the curvature sits
  // at the edges between faces), the error measured.
  struct InflationRun
  {
    double        l2_relative = 0; ///< || u_h - u || / || u ||
    double        pole_error  = 0; ///< relative error of u_z at (0, 0, 0.9 R)
    unsigned long n_dofs      = 0;
  };

  constexpr double G = 1.0, nu = 0.3, R = 1.0, p = 0.01, mu_s = 0.75, K_s = 1.5;
  constexpr double z0 = -0.3, z1 = 0.3; ///< the membrane's fade, in units of R

  double
  bulk_modulus()
  {
    return 2.0 * G * (1.0 + nu) / (3.0 * (1.0 - 2.0 * nu));
  }

  // C1 smoothstep of the height and its derivative d w / d z (z = X_z / R).
  std::pair<double, double>
  fade(const Vec3 &X)
  {
    const double z = X[2] / R;
    if (z <= z0)
      return {0.0, 0.0};
    if (z >= z1)
      return {1.0, 0.0};
    const double x = (z - z0) / (z1 - z0);
    return {x * x * (3 - 2 * x), 6 * x * (1 - x) / ((z1 - z0) * R)};
  }

  InflationRun
  inflate(const unsigned int refinements, const bool with_membrane)
  {
    Parameters prm;
    prm.geometry.shape                   = "ball";
    prm.geometry.ball_radius             = R;
    prm.geometry.global_refinements      = refinements;
    prm.geometry.flattening_fraction     = 0.8;
    prm.material.long_term_shear_modulus = G;
    prm.material.poisson_ratio           = nu;
    prm.linear_solver.tolerance          = 1e-12;
    const double      K                  = bulk_modulus();
    const double      ks                 = with_membrane ? K_s : 0.0;
    const double      e                  = p / (3.0 * K + 4.0 * ks / R);
    const double      s                  = 2.0 * ks * e;
    const VectorField exact              = [e](const Vec3 &x, double) {
      return Vec3{e * x[0], e * x[1], e * x[2]};
    };
    ViscoelasticSolid solid(prm, MPI_COMM_WORLD);
    solid.add_dirichlet(1, {true, true, true}, exact);
    solid.add_traction(0, [=](const Vec3 &X, const Vec3 &n, double) {
      const auto [w, dw] = fade(X);
      // grad_s w = P (dw e_z)
      const double normal = 3.0 * K * e + 2.0 * s * w / R + s * dw * n[2];
      return Vec3{normal * n[0], normal * n[1], normal * n[2] - s * dw};
    });
    if (with_membrane)
      solid.set_surface_membrane(0, mu_s, K_s, [](const Vec3 &X) { return fade(X).first; });
    solid.setup();
    InflationRun run;
    const auto [err, norm] = solid.l2_error(exact);
    run.l2_relative        = err / norm;
    const double uz        = solid.evaluate({{0, 0, 0.9 * R}}).displacement[0][2];
    run.pole_error         = uz / (0.9 * R * e) - 1.0;
    run.n_dofs             = solid.n_dofs();
    return run;
  }
} // namespace

TEST(ContinuumMembrane, InflatedBallMatchesYoungLaplace)
{
  const double e0 = p / (3.0 * bulk_modulus());
  const double e  = p / (3.0 * bulk_modulus() + 4.0 * K_s / R);
  measure("membrane ball: K = " + sci(bulk_modulus()) + ", K_s = " + sci(K_s) +
          ", mu_s = " + sci(mu_s) + ", R = " + sci(R) + ": e = " + sci(e) + " (without membrane " +
          sci(e0) + ")");
  const InflationRun bare = inflate(2, false);
  measure("membrane ball, no membrane, " + std::to_string(bare.n_dofs) + " dofs: rel L2 error " +
          sci(bare.l2_relative));
  EXPECT_LT(bare.l2_relative, 1e-8);
  std::vector<InflationRun> runs;
  for (const unsigned int r : {2u, 3u, 4u})
    {
      runs.push_back(inflate(r, true));
      measure("membrane ball, refinements " + std::to_string(r) + ", " +
              std::to_string(runs.back().n_dofs) + " dofs: rel L2 error " +
              sci(runs.back().l2_relative) +
              ", u_z(0, 0, 0.9 R) / (0.9 R e) - 1 = " + sci(runs.back().pole_error));
    }
  for (std::size_t i = 1; i < runs.size(); ++i)
    measure("membrane ball: L2 error rate " +
            sci(std::log2(runs[i - 1].l2_relative / runs[i].l2_relative)));
  // The membrane halves the dilation here (4 K_s / R ~ 3 K): the membrane-free answer is 92 %
  // off; the error has to be small and fall with h.
  EXPECT_LT(runs.back().l2_relative, 0.02);
  EXPECT_LT(std::abs(runs.back().pole_error), 0.02);
  EXPECT_LT(runs.back().l2_relative, 0.6 * runs[runs.size() - 2].l2_relative);
}

// Flat membrane on the top of a unit cube under a homogeneous strain diag(e1, e2, c): every field
// is linear, so the elements are exact, and the membrane's stress shows in the reactions of the
// side faces, whose normal displacements are prescribed: the membrane's edge on x = 1 carries the
// line force sigma_s,xx = mu_s (e1 - e2) + K_s (e1 + e2) per length on top of the bulk's
// sigma_xx = lambda tr eps + 2 G e1 (and likewise on y = 1). Checks both moduli exactly.
TEST(ContinuumMembrane, FlatMembraneReactionsAreExact)
{
  const double e1 = 0.01, e2 = -0.004, c = 0.003, G_ = 1.0, nu_ = 0.3, ms = 0.75, ks = 1.5;
  const double lambda = 2.0 * G_ * nu_ / (1.0 - 2.0 * nu_), tr = e1 + e2 + c;
  Parameters   prm;
  prm.geometry.shape                   = "block";
  prm.geometry.subdivisions            = {2, 2, 2};
  prm.material.long_term_shear_modulus = G_;
  prm.material.poisson_ratio           = nu_;
  prm.linear_solver.solver             = "direct";
  ViscoelasticSolid solid(prm, MPI_COMM_WORLD);
  auto value = [](const double v) { return [v](const Vec3 &, double) { return Vec3{v, v, v}; }; };
  solid.add_dirichlet(0, {true, false, false}, value(0));
  solid.add_dirichlet(1, {true, false, false}, value(e1));
  solid.add_dirichlet(2, {false, true, false}, value(0));
  solid.add_dirichlet(3, {false, true, false}, value(e2));
  solid.add_dirichlet(4, {false, false, true}, value(0));
  const double szz = lambda * tr + 2 * G_ * c;
  solid.add_traction(5, [szz](const Vec3 &, const Vec3 &, double) { return Vec3{0, 0, szz}; });
  solid.set_surface_membrane(5, ms, ks);
  solid.setup();
  const double rx = solid.boundary_reaction(1)[0], ry = solid.boundary_reaction(3)[1];
  const double sx = ms * (e1 - e2) + ks * (e1 + e2), sy = ms * (e2 - e1) + ks * (e1 + e2);
  const double bx = lambda * tr + 2 * G_ * e1, by = lambda * tr + 2 * G_ * e2;
  measure("flat membrane: reaction x+ " + sci(rx) + " (bulk " + sci(bx) + " + membrane " + sci(sx) +
          "), y+ " + sci(ry) + " (bulk " + sci(by) + " + membrane " + sci(sy) +
          "); membrane part rel. error " + sci(std::abs(rx - bx - sx) / std::abs(sx)) + ", " +
          sci(std::abs(ry - by - sy) / std::abs(sy)));
  EXPECT_NEAR(rx, bx + sx, 1e-9 * std::abs(sx));
  EXPECT_NEAR(ry, by + sy, 1e-9 * std::abs(sy));
}

namespace
{
  Vec3
  deformation(const Vec3 &x)
  {
    return {0.3 * std::sin(x[1] + 0.5 * x[2]) * x[0],
            0.2 * x[0] * x[2] - 0.1 * x[1] * x[1],
            0.25 * std::cos(x[0]) * x[1] + 0.1 * x[2]};
  }
} // namespace

// The membrane's matrix (with the branch strains eliminated) against central differences of the
// residual, on a deformed state, with a weight that varies over the loaded face.
TEST(ContinuumMembrane, NewtonMatrixMatchesFiniteDifferences)
{
  for (const unsigned int degree : {1u, 2u})
    for (const bool finite : {false, true})
      {
        Parameters prm;
        prm.geometry.shape                   = "block";
        prm.geometry.subdivisions            = {degree == 1 ? 2u : 1u, 2u, 2u};
        prm.discretization.degree            = degree;
        prm.discretization.finite_strain     = finite;
        prm.material.long_term_shear_modulus = 1.0;
        prm.material.poisson_ratio           = 0.3;
        prm.material.branches                = {{0.5, 0.2}};
        prm.linear_solver.solver             = "direct";
        ViscoelasticSolid solid(prm, MPI_COMM_WORLD);
        solid.add_dirichlet(0, {true, true, true}, [](const Vec3 &, double) {
          return Vec3{0, 0, 0};
        });
        // Stiff against the bulk so that an error in its matrix would show.
        solid.set_surface_membrane(5, 2.0, 5.0, [](const Vec3 &x) { return 0.5 + x[0] * x[1]; });
        solid.setup();
        solid.interpolate_displacement([](const Vec3 &x, double) { return deformation(x); });
        for (const double alpha : {10.0, std::numeric_limits<double>::infinity()})
          {
            const double e = solid.jacobian_consistency_error(alpha, 1e-6, 3);
            measure(std::string("membrane, ") + (finite ? "finite" : "small") + " strain, Q" +
                    std::to_string(degree) + ", alpha " + sci(alpha) +
                    ": |J^-1 (FD Jacobian v) - v| / |v| = " + sci(e));
            EXPECT_LT(e, 1e-6);
          }
      }
}

namespace
{
  // A bar clamped at x = 0 and pulled at x = 1; the membrane (if any) on the top face z = 1.
  Parameters
  bar()
  {
    Parameters prm;
    prm.geometry.shape          = "block";
    prm.geometry.block_max      = {2, 1, 1};
    prm.geometry.subdivisions   = {4, 2, 2};
    prm.material.branches       = {{1.0, 0.5}};
    prm.linear_solver.tolerance = 1e-12;
    return prm;
  }

  std::vector<Vec3>
  pull(ViscoelasticSolid &solid, const bool setup = true)
  {
    solid.add_dirichlet(0, {true, true, true}, [](const Vec3 &, double) { return Vec3{0, 0, 0}; });
    solid.add_traction(1, [](const Vec3 &, const Vec3 &, double) { return Vec3{0.05, 0, 0.02}; });
    if (setup)
      solid.setup();
    solid.advance_to(0.5);
    return solid.evaluate({{2, 0.5, 1}, {1, 1, 1}, {1.5, 0.2, 0.5}}).displacement;
  }
} // namespace

// Weight 0 everywhere: bit for bit the run without membrane. The scene parameters give the run of
// the API, and a membrane set after setup() the same (to the solver tolerance).
TEST(ContinuumMembrane, ZeroWeightParametersAndLateSwitch)
{
  ViscoelasticSolid plain(bar(), MPI_COMM_WORLD);
  const auto        u_plain = pull(plain);

  ViscoelasticSolid zero(bar(), MPI_COMM_WORLD);
  zero.set_surface_membrane(5, 1.0, 3.0, [](const Vec3 &) { return 0.0; });
  const auto u_zero = pull(zero);
  for (std::size_t i = 0; i < u_plain.size(); ++i)
    for (unsigned int d = 0; d < 3; ++d)
      EXPECT_EQ(u_zero[i][d], u_plain[i][d]);
  EXPECT_EQ(zero.statistics().linear_iterations, plain.statistics().linear_iterations);

  ViscoelasticSolid api(bar(), MPI_COMM_WORLD);
  api.set_surface_membrane(5, 1.0, 3.0);
  const auto u_api = pull(api);
  // The membrane on the top face stiffens the bar: less deflection of the loaded end.
  EXPECT_LT(std::abs(u_api[0][2]), 0.95 * std::abs(u_plain[0][2]));
  measure("membrane on the bar's top face: u_z at the loaded end " + sci(u_api[0][2]) +
          ", without " + sci(u_plain[0][2]));

  dealii::ParameterHandler handler;
  Parameters::declare_parameters(handler);
  handler.parse_input_from_string("subsection Continuum\n subsection Surface membrane\n"
                                  "  set Enabled = true\n  set Shear modulus = 1\n"
                                  "  set Area modulus = 3\n  set Boundary id = 5\n end\nend\n");
  Parameters parsed = bar();
  parsed.parse_parameters(handler);
  // parse_parameters read the whole section: restore the bar's geometry and material.
  Parameters from_file       = bar();
  from_file.surface_membrane = parsed.surface_membrane;
  EXPECT_TRUE(from_file.surface_membrane.enabled);
  ViscoelasticSolid scene(from_file, MPI_COMM_WORLD);
  const auto        u_scene = pull(scene);
  for (std::size_t i = 0; i < u_api.size(); ++i)
    for (unsigned int d = 0; d < 3; ++d)
      EXPECT_EQ(u_scene[i][d], u_api[i][d]);

  ViscoelasticSolid late(bar(), MPI_COMM_WORLD);
  late.add_dirichlet(0, {true, true, true}, [](const Vec3 &, double) { return Vec3{0, 0, 0}; });
  late.add_traction(1, [](const Vec3 &, const Vec3 &, double) { return Vec3{0.05, 0, 0.02}; });
  late.setup();
  late.set_surface_membrane(5, 1.0, 3.0);
  late.advance_to(0.5);
  const auto u_late = late.evaluate({{2, 0.5, 1}, {1, 1, 1}, {1.5, 0.2, 0.5}}).displacement;
  double     diff = 0, size = 0;
  for (std::size_t i = 0; i < u_api.size(); ++i)
    for (unsigned int d = 0; d < 3; ++d)
      {
        diff = std::max(diff, std::abs(u_late[i][d] - u_api[i][d]));
        size = std::max(size, std::abs(u_api[i][d]));
      }
  measure("membrane set after setup(): max |u - u_before_setup| / max |u| = " + sci(diff / size));
  EXPECT_LT(diff, 1e-5 * size);

  Parameters bad                    = bar();
  bad.surface_membrane.enabled      = true;
  bad.surface_membrane.area_modulus = -1;
  EXPECT_THROW(ViscoelasticSolid(bad, MPI_COMM_WORLD), ContinuumInputError);
}
