// The handshake coupling (coupling/, docs/coupling.md): the projection onto the finite-element
// space, the transfer operators' adjointness, the tether's balance of forces and its energy,
// and the thermal equilibrium of a coupled spring ball. Figures are printed on rank 0
// ("[measure] ...").
#include "coupling/coarse_projection.h"
#include "coupling/coupled_driver.h"
#include "coupling/handshake_tether.h"
#include "lattice_fixture.h"
#include "particles/forces/pair_dpd.h"

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <set>

using namespace cellmech;
using namespace cellmech::coupling;
using namespace cellmech::coupling::testing;

namespace
{
  Eigen::MatrixXd
  random_matrix(Eigen::Index rows, Eigen::Index cols, unsigned int seed)
  {
    std::mt19937                           gen(seed);
    std::uniform_real_distribution<double> d(-1, 1);
    Eigen::MatrixXd                        m(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i)
      for (Eigen::Index j = 0; j < cols; ++j)
        m(i, j) = d(gen);
    return m;
  }

  // The cells of the mesh that hold handshake particles: distinct node sets of the rows.
  std::size_t
  cells_touched(const std::vector<continuum::InterpolationRow> &rows)
  {
    std::set<std::vector<std::uint64_t>> cells;
    for (const auto &r : rows)
      {
        auto nodes = r.nodes;
        std::sort(nodes.begin(), nodes.end());
        cells.insert(nodes);
      }
    return cells.size();
  }

  const Eigen::Vector3d centre(4, 4, 4);
} // namespace

TEST(HandshakeTransfer, ProjectionReproducesFiniteElementFields)
{
  continuum::ViscoelasticSolid solid(block(8, 4, 1.0), MPI_COMM_WORLD);
  solid.setup();
  const HandshakeZone zone = zone_at(centre, 1.5, 2.0);
  SpringBall          ball(centre, zone.outer_radius(), 0.5);
  const auto          ids  = handshake_particles(ball.system, zone);
  const auto          rows = solid.interpolation_rows(positions(ball.system, ids));
  CoarseProjection    projection(rows);

  const Eigen::MatrixXd c  = random_matrix(static_cast<Eigen::Index>(projection.n_nodes()), 3, 7);
  const Eigen::MatrixXd u  = projection.interpolate(c);
  const Eigen::MatrixXd c2 = projection.project(u);
  const double coefficient_error = (c2 - c).cwiseAbs().maxCoeff() / c.cwiseAbs().maxCoeff();
  const double field_error =
      (projection.interpolate(c2) - u).cwiseAbs().maxCoeff() / u.cwiseAbs().maxCoeff();
  // The fine part of a finite-element field is nothing; that of a random field is orthogonal to
  // the coarse space.
  const Eigen::MatrixXd w = random_matrix(u.rows(), 3, 8);
  const double          fine_dot =
      (projection.restrict_to_nodes(projection.fine_part(w))).cwiseAbs().maxCoeff() /
      projection.restrict_to_nodes(w).cwiseAbs().maxCoeff();
  const auto per_node = projection.particles_per_node();
  if (rank0())
    std::cout << "[measure] handshake particles " << ids.size() << ", nodes "
              << projection.n_nodes() << ", cells " << cells_touched(rows)
              << ", particles per cell " << double(ids.size()) / cells_touched(rows)
              << ", fewest particles per node "
              << *std::min_element(per_node.begin(), per_node.end())
              << "; projection of a FE field: coefficients " << coefficient_error << ", field "
              << field_error << "; N^T of a fine part " << fine_dot << "\n";
  EXPECT_LT(coefficient_error, 1e-10);
  EXPECT_LT(field_error, 1e-12);
  EXPECT_LT(fine_dot, 1e-12);
  EXPECT_GE(double(ids.size()) / cells_touched(rows), 10.0);
}

// The tether's per-step operator, all columns of a row at once, does the general projection's
// arithmetic in the same order: the same bits here (a compiler that fuses multiply-adds in one
// path and not the other may differ in the last place, hence the tolerance), with and without a
// ridge, for 3 and 6 columns.
TEST(HandshakeTransfer, BlockedCoarsePartIsTheProjection)
{
  continuum::ViscoelasticSolid solid(block(8, 4, 1.0), MPI_COMM_WORLD);
  solid.setup();
  const HandshakeZone zone = zone_at(centre, 1.5, 2.0);
  SpringBall          ball(centre, zone.outer_radius(), 0.5);
  const auto          rows =
      solid.interpolation_rows(positions(ball.system, handshake_particles(ball.system, zone)));
  for (const double ridge : {0.0, 1e-2})
    {
      const CoarseProjection projection(rows, ridge);
      const auto             n        = static_cast<Eigen::Index>(projection.n_points());
      const Eigen::MatrixXd  x        = random_matrix(n, 6, 11);
      const Eigen::MatrixXd  expected = projection.interpolate(projection.project(x));
      RowBlock<6>            six;
      projection.coarse_part<6>(RowBlock<6>(x), six);
      RowBlock<3> three;
      projection.coarse_part<3>(RowBlock<3>(x.leftCols<3>()), three);
      const double scale     = expected.cwiseAbs().maxCoeff();
      const double six_error = (Eigen::MatrixXd(six) - expected).cwiseAbs().maxCoeff() / scale;
      const double three_error =
          (Eigen::MatrixXd(three) - expected.leftCols<3>()).cwiseAbs().maxCoeff() / scale;
      if (rank0())
        std::cout << "[measure] ridge " << ridge << ": blocked coarse part against the projection, "
                  << "6 columns " << six_error << ", 3 columns " << three_error << "\n";
      EXPECT_LE(six_error, 1e-14);
      EXPECT_LE(three_error, 1e-14);
    }
}

TEST(HandshakeTransfer, PointForcesAndEvaluationAreAdjoint)
{
  continuum::ViscoelasticSolid solid(block(8, 4, 1.0), MPI_COMM_WORLD);
  solid.setup();
  solid.interpolate_displacement([](const continuum::Vec3 &x, double) {
    return continuum::Vec3{std::sin(x[0]) * x[1], 0.1 * x[2] * x[2], std::cos(x[0] + x[1])};
  });
  const HandshakeZone          zone = zone_at(centre, 1.5, 2.0);
  SpringBall                   ball(centre, zone.outer_radius(), 0.5);
  const auto                   ids    = handshake_particles(ball.system, zone);
  const auto                   points = positions(ball.system, ids);
  const Eigen::MatrixXd        f = random_matrix(static_cast<Eigen::Index>(points.size()), 3, 9);
  std::vector<continuum::Vec3> forces(points.size());
  continuum::Vec3              total{0, 0, 0};
  for (std::size_t p = 0; p < points.size(); ++p)
    for (int c = 0; c < 3; ++c)
      {
        forces[p][c] = f(static_cast<Eigen::Index>(p), c);
        total[c] += forces[p][c];
      }
  solid.apply_point_forces(points, forces);
  const auto u   = solid.evaluate(points).displacement;
  double     rhs = 0, scale = 0;
  for (std::size_t p = 0; p < points.size(); ++p)
    for (int c = 0; c < 3; ++c)
      {
        rhs += forces[p][c] * u[p][c];
        scale += std::abs(forces[p][c] * u[p][c]);
      }
  const double lhs         = solid.point_load_dot_displacement();
  const auto   load        = solid.total_point_load();
  double       total_error = 0;
  double       total_scale = 0;
  for (int c = 0; c < 3; ++c)
    {
      total_error = std::max(total_error, std::abs(load[c] - total[c]));
      total_scale += std::abs(total[c]);
    }
  // The rows reproduce evaluate: N u from the rows and the nodal values N^T... is what evaluate
  // returns for the same points (checked through a projection of evaluate's values).
  const auto             rows = solid.interpolation_rows(points);
  const CoarseProjection projection(rows);
  Eigen::MatrixXd        uu(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t p = 0; p < points.size(); ++p)
    for (int c = 0; c < 3; ++c)
      uu(static_cast<Eigen::Index>(p), c) = u[p][c];
  const double rows_error =
      projection.fine_part(uu).cwiseAbs().maxCoeff() / uu.cwiseAbs().maxCoeff();
  if (rank0())
    std::cout << "[measure] <N^T f, u> - f . N u: " << std::abs(lhs - rhs) / scale
              << " (relative), total load - sum f: " << total_error / total_scale
              << ", evaluate's values outside the span of the rows: " << rows_error << "\n";
  EXPECT_LT(std::abs(lhs - rhs), 1e-12 * scale);
  EXPECT_LT(total_error, 1e-12 * total_scale);
  EXPECT_LT(rows_error, 1e-12);
}

namespace
{
  struct BallSetup
  {
    double       spring_k  = 0;
    double       dt        = 1e-3;
    double       dpd_gamma = 0;
    double       spacing   = 0.5; ///< lattice constant a
    unsigned int cells     = 4;   ///< FE cells per block edge (the block is 8 long)
    double       patch     = 1.5; ///< R_P
    double       width     = 2.0; ///< w
    double       padding   = 0;   ///< lattice beyond the outer edge of H (weight 0 there)
  };

  // A spring ball with a tether in an engine (open box around the block), for the force checks.
  struct TetheredBall
  {
    continuum::ViscoelasticSolid       solid;
    HandshakeZone                      zone;
    SpringBall                         ball;
    std::unique_ptr<particles::Engine> engine;
    HandshakeTether                   *tether  = nullptr;
    WindowLoadAverage                 *average = nullptr;

    TetheredBall(const TetherParameters &tp, const BallSetup &b)
        : solid(block(8, b.cells, b.spring_k > 0 ? b.spring_k / b.spacing : 1.0), MPI_COMM_WORLD)
        , zone(zone_at(centre, b.patch, b.width))
        , ball(centre, zone.outer_radius() + b.padding, b.spacing)
    {
      solid.setup();
      particles::Engine::Parameters p;
      p.time_step = b.dt;
      p.seed      = 11;
      engine      = std::make_unique<particles::Engine>(
          ball.system, particles::Box({{8, 8, 8}}, {{false, false, false}}), p);
      auto springs = std::make_unique<particles::cytoskeleton::BondHarmonic>("springs", b.spring_k);
      for (std::size_t k = 0; k < ball.bonds.size(); ++k)
        springs->add_bond(ball.bonds[k][0], ball.bonds[k][1], ball.rest[k]);
      engine->add_force_term(std::move(springs));
      if (b.dpd_gamma > 0)
        engine->add_force_term(std::make_unique<particles::PairDpd>(
            tp.kBT, 1, std::vector<particles::DpdCoefficients>{{0.0, b.dpd_gamma, 0.8}}));
      const auto ids  = handshake_particles(ball.system, zone);
      const auto rows = solid.interpolation_rows(positions(ball.system, ids));
      auto       t    = std::make_unique<HandshakeTether>(
          ball.system, engine->box(), zone, ids, std::vector<continuum::Vec3>{}, rows, tp);
      tether = t.get();
      engine->add_force_term(std::move(t));
      average = engine->attach(std::make_unique<WindowLoadAverage>(*tether));
    }
    TetheredBall(const TetherParameters &tp, double spring_k, double dt, double dpd_gamma = 0)
        : TetheredBall(tp, BallSetup{spring_k, dt, dpd_gamma})
    {
    }
  };
} // namespace

TEST(HandshakeTether, LoadBalancesTheTetherForcesAndIsMinusTheEnergyGradient)
{
  TetherParameters tp;
  tp.stiffness     = 40;
  tp.damping       = 0;
  tp.fine_friction = 0;
  tp.kBT           = 0;
  TetheredBall tb(tp, 0.0, 1e-3);
  // Random displacements of the particles, random targets.
  const auto                            &ids = tb.tether->ids();
  std::mt19937                           gen(3);
  std::uniform_real_distribution<double> d(-0.05, 0.05);
  auto                                  &s = tb.ball.system;
  for (std::size_t i = 0; i < s.size(); ++i)
    s.x[i] += d(gen), s.y[i] += d(gen), s.z[i] += d(gen);
  std::vector<continuum::Vec3> target(ids.size()), zero(ids.size(), {0, 0, 0});
  for (auto &t : target)
    t = {d(gen), d(gen), d(gen)};
  tb.tether->set_targets(target, zero, 0, false);
  tb.engine->setup();

  const Field3            &g     = tb.tether->last_load();
  const Field3            &f     = tb.tether->last_tether_forces();
  const Eigen::RowVector3d sum_g = g.colwise().sum(), sum_f = f.colwise().sum();
  const double             balance =
      (sum_g + sum_f).cwiseAbs().maxCoeff() / g.cwiseAbs().colwise().sum().maxCoeff();
  std::vector<continuum::Vec3> loads(ids.size());
  for (std::size_t a = 0; a < ids.size(); ++a)
    loads[a] = {g(Eigen::Index(a), 0), g(Eigen::Index(a), 1), g(Eigen::Index(a), 2)};
  tb.solid.apply_point_forces(tb.tether->reference_points(), loads);
  const auto   fe_total   = tb.solid.total_point_load();
  const double fe_balance = std::max({std::abs(fe_total[0] + sum_f[0]),
                                      std::abs(fe_total[1] + sum_f[1]),
                                      std::abs(fe_total[2] + sum_f[2])}) /
                            g.cwiseAbs().colwise().sum().maxCoeff();

  // F = -dU/dx by central differences on a few particles and directions.
  const double E0     = tb.tether->last_energy();
  double       fd_max = 0, f_max = 0;
  const double h = 1e-6;
  for (std::size_t a = 0; a < ids.size(); a += ids.size() / 7)
    for (int c = 0; c < 3; ++c)
      {
        const std::size_t i  = s.index(ids[a]);
        double           &x  = c == 0 ? s.x[i] : c == 1 ? s.y[i] : s.z[i];
        const double      x0 = x;
        x                    = x0 + h;
        tb.engine->setup();
        const double Ep = tb.tether->last_energy();
        x               = x0 - h;
        tb.engine->setup();
        const double Em = tb.tether->last_energy();
        x               = x0;
        tb.engine->setup();
        const double fd = -(Ep - Em) / (2 * h);
        fd_max =
            std::max(fd_max, std::abs(fd - tb.tether->last_tether_forces()(Eigen::Index(a), c)));
        f_max = std::max(f_max, std::abs(tb.tether->last_tether_forces()(Eigen::Index(a), c)));
      }
  if (rank0())
    std::cout << "[measure] tether energy " << E0 << "; sum of loads + sum of tether forces "
              << balance << " (relative), FE total load + sum of tether forces " << fe_balance
              << "; |F + dU/dx| / max|F| " << fd_max / f_max << "\n";
  EXPECT_LT(balance, 1e-12);
  EXPECT_LT(fe_balance, 1e-12);
  EXPECT_LT(fd_max, 1e-6 * f_max);
}

TEST(HandshakeTether, FineMotionFeelsNoTether)
{
  TetherParameters tp;
  tp.stiffness     = 40;
  tp.damping       = 0;
  tp.fine_friction = 0;
  tp.kBT           = 0;
  TetheredBall tb(tp, 0.0, 1e-3);
  const auto  &ids = tb.tether->ids();
  auto        &s   = tb.ball.system;
  // A displacement without coarse part: the fine part of a random one.
  const Eigen::MatrixXd w =
      tb.tether->projection().fine_part(0.05 * random_matrix(Eigen::Index(ids.size()), 3, 5));
  for (std::size_t a = 0; a < ids.size(); ++a)
    {
      const std::size_t i = s.index(ids[a]);
      s.x[i] += w(Eigen::Index(a), 0);
      s.y[i] += w(Eigen::Index(a), 1);
      s.z[i] += w(Eigen::Index(a), 2);
    }
  tb.engine->setup();
  const double f = tb.tether->last_tether_forces().cwiseAbs().maxCoeff();
  if (rank0())
    std::cout << "[measure] tether force of a fine displacement (max |w| "
              << w.cwiseAbs().maxCoeff() << "): " << f << ", energy " << tb.tether->last_energy()
              << "\n";
  EXPECT_LT(f, 1e-11 * tp.stiffness);
}

namespace
{
  /// Mean and standard error of a series from the means of `blocks` consecutive blocks (the
  /// samples are correlated; the block means much less).
  std::pair<double, double>
  block_mean(const std::vector<double> &x, unsigned int blocks)
  {
    const std::size_t   per = x.size() / blocks;
    std::vector<double> m(blocks, 0);
    for (unsigned int b = 0; b < blocks; ++b)
      {
        for (std::size_t k = 0; k < per; ++k)
          m[b] += x[b * per + k];
        m[b] /= per;
      }
    double mean = 0, var = 0;
    for (const double v : m)
      mean += v / blocks;
    for (const double v : m)
      var += (v - mean) * (v - mean) / (blocks - 1);
    return {mean, std::sqrt(var / blocks)};
  }
} // namespace

TEST(HandshakeEquilibrium, TemperatureHeldAndNoMeanLoad)
{
  TetherParameters tp;
  tp.stiffness     = 100;
  tp.damping       = 5;
  tp.fine_friction = 5;
  tp.kBT           = 1;
  TetheredBall tb(tp, 100.0, 2e-3, 4.5);
  for (unsigned int face = 0; face < 6; ++face)
    tb.solid.add_dirichlet(face, {true, true, true}, no_displacement);
  tb.solid.set_material_weight(material_weight(tb.zone, 1e-3));
  tb.solid.setup();
  tb.engine->setup();
  CoupledDriver driver(*tb.engine, tb.solid, *tb.tether, *tb.average, 20, true);
  driver.refresh_targets();

  auto               &s = tb.ball.system;
  std::vector<double> temperature, load_x, load_z, fe_z;
  const unsigned int  warm_up = 100, windows = 700;
  for (unsigned int w = 0; w < windows; ++w)
    {
      driver.advance_window();
      if (w < warm_up)
        continue;
      double kinetic = 0;
      for (std::size_t i = 0; i < s.size(); ++i)
        kinetic += s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i] + s.vz[i] * s.vz[i];
      temperature.push_back(kinetic / (3.0 * s.size()));
      const Eigen::RowVector3d total = tb.average->mean().colwise().sum();
      load_x.push_back(total[0]);
      load_z.push_back(total[2]);
      const auto u       = tb.solid.evaluate(tb.tether->reference_points()).displacement;
      double     mean_uz = 0;
      for (const auto &v : u)
        mean_uz += v[2] / u.size();
      fe_z.push_back(mean_uz);
    }
  const auto [T, T_se]   = block_mean(temperature, 20);
  const auto [gx, gx_se] = block_mean(load_x, 20);
  const auto [gz, gz_se] = block_mean(load_z, 20);
  const auto [uz, uz_se] = block_mean(fe_z, 20);
  if (rank0())
    std::cout << "[measure] " << s.size() << " particles, " << tb.tether->ids().size()
              << " in the shell, " << windows - warm_up << " windows of 20 steps: T = " << T
              << " +- " << T_se << " (kBT = 1); total tether load x " << gx << " +- " << gx_se
              << ", z " << gz << " +- " << gz_se << "; mean FE displacement z " << uz << " +- "
              << uz_se << "\n";
  EXPECT_NEAR(T, 1.0, 0.02);
  EXPECT_LT(std::abs(gx), 3 * gx_se + 1e-12);
  EXPECT_LT(std::abs(gz), 3 * gz_se + 1e-12);
  EXPECT_LT(std::abs(uz), 3 * uz_se + 1e-15);
}

namespace
{
  // Kinetic energy of the particles within `radius` of the centre, and the spring energy of the
  // bonds with both ends there.
  double
  energy_within(const TetheredBall &tb, double spring_k, double radius)
  {
    const auto &s      = tb.ball.system;
    auto        inside = [&](std::uint32_t id) {
      const std::size_t i = s.index(id);
      return (Eigen::Vector3d(s.x[i], s.y[i], s.z[i]) - centre).norm() < radius;
    };
    double e = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (inside(s.id[i]))
        e += 0.5 * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i] + s.vz[i] * s.vz[i]);
    for (std::size_t k = 0; k < tb.ball.bonds.size(); ++k)
      {
        const auto a = tb.ball.bonds[k][0], b = tb.ball.bonds[k][1];
        if (!inside(a) || !inside(b))
          continue;
        const std::size_t ia = s.index(a), ib = s.index(b);
        const double      r = (Eigen::Vector3d(s.x[ia], s.y[ia], s.z[ia]) -
                          Eigen::Vector3d(s.x[ib], s.y[ib], s.z[ib]))
                             .norm();
        e += 0.5 * spring_k * (r - tb.ball.rest[k]) * (r - tb.ball.rest[k]);
      }
    return e;
  }

  // An outgoing radial velocity pulse in the patch at T = 0; the energy left in the patch once
  // the pulse has had the time to cross the ball three times.
  double
  reflected_fraction(double width, bool coupled)
  {
    TetherParameters tp;
    tp.stiffness     = coupled ? 100 : 0;
    tp.damping       = coupled ? 10 : 0;
    tp.fine_friction = coupled ? 10 : 0;
    tp.kBT           = 0;
    BallSetup b;
    b.spring_k = 100;
    b.dt       = 2e-3;
    b.spacing  = 0.4;
    b.cells    = 8;
    b.patch    = 2.0;
    b.width    = width;
    TetheredBall tb(tp, b);
    auto        &s = tb.ball.system;
    for (std::size_t i = 0; i < s.size(); ++i)
      {
        const Eigen::Vector3d r = Eigen::Vector3d(s.x[i], s.y[i], s.z[i]) - centre;
        const Eigen::Vector3d v = 0.05 * std::exp(-r.squaredNorm() / (2 * 0.5 * 0.5)) * r;
        s.vx[i] = v[0], s.vy[i] = v[1], s.vz[i] = v[2];
      }
    for (unsigned int face = 0; face < 6; ++face)
      tb.solid.add_dirichlet(face, {true, true, true}, no_displacement);
    tb.solid.set_material_weight(material_weight(tb.zone, 1e-3));
    tb.solid.setup();
    tb.engine->setup();
    const double  e0 = energy_within(tb, b.spring_k, b.patch);
    CoupledDriver driver(*tb.engine, tb.solid, *tb.tether, *tb.average, 10, true);
    driver.refresh_targets();
    // The longitudinal wave speed is sqrt(3 k a^2) ~ 6.9: 3 crossings of the ball take ~ 2.
    while (s.time < 2.0)
      driver.advance_window();
    return energy_within(tb, b.spring_k, b.patch) / e0;
  }
} // namespace

TEST(HandshakeAbsorption, OutgoingPulseLeavesLittleBehind)
{
  const double free_ball = reflected_fraction(2.0, false);
  const double narrow    = reflected_fraction(1.0, true);
  const double wide      = reflected_fraction(2.0, true);
  if (rank0())
    std::cout << "[measure] energy left in the patch after an outgoing pulse (3 crossing times): "
              << "uncoupled free ball " << free_ball << ", coupled w = 1.0: " << narrow
              << ", w = 2.0: " << wide << "\n";
  EXPECT_LT(wide, 0.05);
  EXPECT_LT(wide, free_ball);
}

namespace
{
  // The patch test of the blended lattice: an affine field u = E X imposed on the block's faces,
  // the same material on both sides (nu = 1/4, G = k / a). Energy blending: springs weighted by
  // alpha at their midpoints, elements by 1 - alpha. Force blending: the force on each end of a
  // spring weighted by alpha there, the elements' assembled nodal forces by 1 - alpha at the
  // node; its lattice reaches a face diagonal beyond H (weight 0 there), so that every particle
  // of nonzero weight has all its neighbours, as the padding atoms of a force-based
  // quasicontinuum do (the padding is held at E X, the field the block holds). Returns the
  // largest spring-force imbalance of a particle at the affine state / k a |E| and the largest
  // deviation of the relaxed particles from E X / a |E|.
  struct PatchTestResult
  {
    double ghost = 0, ghost_double = 0, deviation = 0, deviation_in_patch = 0, fe_deviation = 0;
  };

  // The springs' weighted forces at the current positions summed in double precision (the
  // engine's buffer sums in fixed point with a unit of 2^-32, about 5e-10 of k a |E| here, too
  // coarse to show 1e-10): the largest |f_i|.
  double
  largest_spring_force(const particles::cytoskeleton::BondHarmonic &springs,
                       const particles::ParticleSystem             &s)
  {
    const bool                   by_end = springs.blending() == particles::Blending::force;
    const auto                  &w      = springs.weights();
    std::vector<Eigen::Vector3d> f(s.size(), Eigen::Vector3d::Zero());
    for (std::size_t b = 0; b < springs.bonds().size(); ++b)
      {
        const std::size_t     i = s.index(springs.bonds().ids(b)[0]);
        const std::size_t     j = s.index(springs.bonds().ids(b)[1]);
        const Eigen::Vector3d d(s.x[i] - s.x[j], s.y[i] - s.y[j], s.z[i] - s.z[j]);
        const Eigen::Vector3d fb =
            -2 * springs.stiffness() * (d.norm() - springs.rest_length(b)) * d.normalized();
        f[i] += (by_end ? w[2 * b] : w[b]) * fb;
        f[j] -= (by_end ? w[2 * b + 1] : w[b]) * fb;
      }
    double largest = 0;
    for (const auto &fi : f)
      largest = std::max(largest, fi.norm());
    return largest;
  }

  PatchTestResult
  patch_test(const Eigen::Matrix3d &E, double floor, particles::Blending blending)
  {
    const bool       by_force = blending == particles::Blending::force;
    TetherParameters tp;
    tp.stiffness     = 200;
    tp.damping       = 20;
    tp.fine_friction = 20;
    tp.kBT           = 0;
    BallSetup b;
    b.spring_k = 100;
    b.dt       = 2e-3;
    b.spacing  = 0.5;
    b.cells    = 4;
    b.padding  = by_force ? b.spacing * std::sqrt(2.0) + 1e-6 : 0;
    TetheredBall tb(tp, b);
    auto        *springs = dynamic_cast<particles::cytoskeleton::BondHarmonic *>(
        tb.engine->force_terms().front().get());
    tb.zone.floor            = floor;
    const HandshakeZone zone = tb.zone;
    auto               &s    = tb.ball.system;
    springs->set_weight_field(
        [zone](const Eigen::Vector3d &X) { return zone.alpha(X); }, s, tb.engine->box(), blending);
    auto affine = [E](const continuum::Vec3 &x, double) {
      const Eigen::Vector3d u = E * Eigen::Vector3d(x[0], x[1], x[2]);
      return continuum::Vec3{u[0], u[1], u[2]};
    };
    for (unsigned int face = 0; face < 6; ++face)
      tb.solid.add_dirichlet(face, {true, true, true}, affine);
    tb.solid.set_material_weight(material_weight(zone, 1e-3),
                                 by_force ? continuum::MaterialWeighting::nodal_force
                                          : continuum::MaterialWeighting::stiffness);
    tb.solid.setup();
    tb.solid.interpolate_displacement(affine);
    CoupledDriver driver(*tb.engine, tb.solid, *tb.tether, *tb.average, 10, false);
    if (by_force)
      driver.set_padding(padding_particles(s, zone, b.padding));
    std::vector<Eigen::Vector3d> X(s.size());
    for (std::size_t i = 0; i < s.size(); ++i)
      {
        X[s.id[i]]              = Eigen::Vector3d(s.x[i], s.y[i], s.z[i]);
        const Eigen::Vector3d u = E * X[s.id[i]];
        s.x[i] += u[0], s.y[i] += u[1], s.z[i] += u[2];
      }
    // The springs' forces at the affine state (the tether's are zero there).
    tb.tether->set_targets(tb.solid.evaluate(tb.tether->anchor_points()).displacement,
                           std::vector<continuum::Vec3>(tb.tether->ids().size(), {0, 0, 0}),
                           0,
                           false);
    tb.engine->setup();
    const double scale = b.spring_k * b.spacing * E.cwiseAbs().maxCoeff();
    double       ghost = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
      ghost =
          std::max(ghost, Eigen::Vector3d(s.force.x(i), s.force.y(i), s.force.z(i)).norm() / scale);
    PatchTestResult r;
    r.ghost        = ghost;
    r.ghost_double = largest_spring_force(*springs, s) / scale;
    driver.refresh_targets();
    // Energy blending relaxes from the affine state to its own equilibrium over ~600 windows;
    // under force blending the affine state is the equilibrium, and 200 windows show it stays.
    for (int w = 0; w < (by_force ? 200 : 600); ++w)
      driver.advance_window();
    // The block's field at every particle's reference point (P, H and beyond) against E X.
    std::vector<continuum::Vec3> points;
    for (const auto &x : X)
      points.push_back({x[0], x[1], x[2]});
    const auto u_fe = tb.solid.evaluate(points).displacement;
    for (std::size_t p = 0; p < points.size(); ++p)
      {
        const Eigen::Vector3d u(u_fe[p][0], u_fe[p][1], u_fe[p][2]);
        const Eigen::Vector3d exact = E * Eigen::Vector3d(points[p][0], points[p][1], points[p][2]);
        r.fe_deviation =
            std::max(r.fe_deviation, (u - exact).norm() / (b.spacing * E.cwiseAbs().maxCoeff()));
      }
    for (std::size_t i = 0; i < s.size(); ++i)
      {
        const Eigen::Vector3d x = X[s.id[i]] + E * X[s.id[i]];
        const double          d = (Eigen::Vector3d(s.x[i], s.y[i], s.z[i]) - x).norm() /
                         (b.spacing * E.cwiseAbs().maxCoeff());
        r.deviation = std::max(r.deviation, d);
        if (zone.region(X[s.id[i]]) == ZoneRegion::patch)
          r.deviation_in_patch = std::max(r.deviation_in_patch, d);
      }
    return r;
  }
} // namespace

// Energy blending (alpha on the springs, 1 - alpha on the elements) leaves ghost forces where
// alpha varies (Badia et al. 2008): measured, and their effect bounded. Force blending passes the
// patch test: no ghost force, and the relaxed coupled lattice is the affine field.
TEST(HandshakePatch, AffineStretchAndShear)
{
  Eigen::Matrix3d stretch = Eigen::Matrix3d::Zero();
  stretch(0, 0)           = 0.01;
  Eigen::Matrix3d shear   = Eigen::Matrix3d::Zero();
  shear(0, 1)             = 0.01;
  for (const auto blending : {particles::Blending::energy, particles::Blending::force})
    for (const double floor : {0.0, 0.3})
      for (const auto &[name, E] : {std::pair{"stretch", stretch}, std::pair{"shear", shear}})
        {
          const bool by_force = blending == particles::Blending::force;
          const auto r        = patch_test(E, floor, blending);
          if (rank0())
            std::cout << "[measure] patch test (" << (by_force ? "force" : "energy")
                      << " blending, " << name << ", weight floor " << floor
                      << "): ghost force / (k a |E|) " << r.ghost << " (engine), " << r.ghost_double
                      << " (double sum)"
                      << "; relaxed deviation from the affine field / (a |E|): particles "
                      << r.deviation << ", in the patch " << r.deviation_in_patch
                      << ", finite elements " << r.fe_deviation << "\n";
          if (by_force)
            {
              EXPECT_LT(r.ghost_double, 1e-10);
              EXPECT_LT(r.deviation, 1e-10);
              EXPECT_LT(r.fe_deviation, 1e-10);
            }
          else
            {
              // A guard on the measured values: energy blending does not pass (see above).
              EXPECT_LT(r.deviation_in_patch, 1.0);
              EXPECT_GT(r.ghost, 0.1);
            }
        }
}
