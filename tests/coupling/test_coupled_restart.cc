// A coupled run's reproducibility (issue 17): a checkpoint at half the run and a restart into
// fresh objects continue the uninterrupted run bit for bit, and one and two OpenMP threads give
// bit-identical particles and finite-element fields. The system is the lattice fixture's spring
// ball, thermostatted (the random streams are exercised) and started with a radial pulse (so the
// continuum moves well beyond round-off), in a viscoelastic block (IDA and internal variables).
#include "continuum/viscoelastic_solid.h"
#include "coupling/coupled_driver.h"
#include "coupling/handshake_tether.h"
#include "lattice_fixture.h"
#include "particles/forces/pair_dpd.h"

#include <deal.II/base/hdf5.h>
#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

using namespace cellmech;
using namespace cellmech::coupling;
using namespace cellmech::coupling::testing;

namespace
{
  const Eigen::Vector3d centre(4, 4, 4);

  // Everything a coupled run builds, in the order a scene builds it; two instances built alike
  // are the same run.
  struct CoupledBall
  {
    static constexpr double spring_k = 100, spacing = 0.5, dt = 2e-3;

    continuum::ViscoelasticSolid       solid;
    HandshakeZone                      zone;
    SpringBall                         ball;
    std::unique_ptr<particles::Engine> engine;
    HandshakeTether                   *tether  = nullptr;
    WindowLoadAverage                 *average = nullptr;
    std::unique_ptr<CoupledDriver>     driver;

    static continuum::Parameters
    material()
    {
      // The springs' G' is k / a = 200: a quarter of it long-term, the rest relaxing in one
      // particle step. IDA's first step spans almost the window (0.0195 of 0.02), G_alg falls
      // below half of G_inst and the AMG hierarchy is rebuilt; the error test then cuts the step
      // and it is rebuilt for G_alg = 143, which the next window keeps (within a factor 2 of
      // G_inst). The windows so end on a hierarchy that a fresh solid would not build: without
      // restoring it a restart differs in every particle value after 12 windows.
      continuum::Parameters p         = block(8, 4, 0.25 * spring_k / spacing);
      p.material.branches             = {{0.75 * spring_k / spacing, dt}};
      p.time_integration.initial_step = 0.0195;
      return p;
    }

    CoupledBall()
        : solid(material(), MPI_COMM_WORLD)
        , zone(zone_at(centre, 1.5, 2.0))
        , ball(centre, zone.outer_radius(), spacing)
    {
      for (unsigned int face = 0; face < 6; ++face)
        solid.add_dirichlet(face, {true, true, true}, no_displacement);
      solid.set_material_weight(material_weight(zone, 1e-3));
      solid.setup();
      particles::Engine::Parameters p;
      p.time_step = dt;
      p.seed      = 19;
      engine      = std::make_unique<particles::Engine>(
          ball.system, particles::Box({{8, 8, 8}}, {{false, false, false}}), p);
      auto springs = std::make_unique<particles::cytoskeleton::BondHarmonic>("springs", spring_k);
      for (std::size_t k = 0; k < ball.bonds.size(); ++k)
        springs->add_bond(ball.bonds[k][0], ball.bonds[k][1], ball.rest[k]);
      engine->add_force_term(std::move(springs));
      TetherParameters tp;
      tp.stiffness     = 100;
      tp.damping       = 10;
      tp.fine_friction = 5;
      tp.kBT           = 0.1;
      engine->add_force_term(std::make_unique<particles::PairDpd>(
          tp.kBT, 1, std::vector<particles::DpdCoefficients>{{0.0, 4.5, 0.8}}));
      auto &s = ball.system;
      for (std::size_t i = 0; i < s.size(); ++i)
        {
          const Eigen::Vector3d r = Eigen::Vector3d(s.x[i], s.y[i], s.z[i]) - centre;
          const Eigen::Vector3d v = 0.2 * std::exp(-r.squaredNorm() / 2) * r;
          s.vx[i] = v[0], s.vy[i] = v[1], s.vz[i] = v[2];
        }
      const auto ids = handshake_particles(s, zone);
      auto       t   = std::make_unique<HandshakeTether>(s,
                                                 engine->box(),
                                                 zone,
                                                 ids,
                                                 std::vector<continuum::Vec3>{},
                                                 solid.interpolation_rows(positions(s, ids)),
                                                 tp);
      tether         = t.get();
      engine->add_force_term(std::move(t));
      average = engine->attach(std::make_unique<WindowLoadAverage>(*tether));
      engine->setup();
      driver = std::make_unique<CoupledDriver>(*engine, solid, *tether, *average, 10, true);
      driver->refresh_targets();
    }

    void
    advance(unsigned int windows)
    {
      for (unsigned int w = 0; w < windows; ++w)
        ASSERT_FALSE(driver->advance_window().has_value());
    }
  };

  // The run's state, value by value: particles in id order, the solid's full state vectors.
  struct Snapshot
  {
    std::vector<double> x, v, u, u_dot, q, q_dot;
    double              solid_time = 0, particle_time = 0;
    unsigned long       step = 0, windows = 0;
  };

  Snapshot
  snapshot(CoupledBall &run, const std::filesystem::path &scratch)
  {
    Snapshot    r;
    const auto &s = run.ball.system;
    r.x.resize(3 * s.size());
    r.v.resize(3 * s.size());
    for (std::size_t i = 0; i < s.size(); ++i)
      {
        const std::size_t k = 3 * s.id[i];
        r.x[k] = s.x[i], r.x[k + 1] = s.y[i], r.x[k + 2] = s.z[i];
        r.v[k] = s.vx[i], r.v[k + 1] = s.vy[i], r.v[k + 2] = s.vz[i];
      }
    // The solid's own checkpoint holds its whole state (u, q and their rates): comparing it
    // compares every degree of freedom, not the field at a few points.
    run.solid.write_checkpoint(scratch.string());
    dealii::HDF5::File file(scratch.string(), dealii::HDF5::File::FileAccessMode::open);
    r.u             = file.open_dataset("u").read<std::vector<double>>();
    r.u_dot         = file.open_dataset("u_dot").read<std::vector<double>>();
    r.q             = file.open_dataset("q").read<std::vector<double>>();
    r.q_dot         = file.open_dataset("q_dot").read<std::vector<double>>();
    r.solid_time    = run.solid.time();
    r.particle_time = s.time;
    r.step          = s.step;
    r.windows       = run.driver->windows();
    return r;
  }

  // Entries that differ at all, and the largest value for scale.
  std::size_t
  differing(const std::vector<double> &a, const std::vector<double> &b, double &scale)
  {
    EXPECT_EQ(a.size(), b.size());
    std::size_t n = 0;
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
      {
        n += a[i] != b[i];
        scale = std::max(scale, std::abs(a[i]));
      }
    return n;
  }

  void
  expect_identical(const Snapshot &a, const Snapshot &b, const std::string &what)
  {
    EXPECT_EQ(a.step, b.step);
    EXPECT_EQ(a.windows, b.windows);
    EXPECT_EQ(a.particle_time, b.particle_time);
    EXPECT_EQ(a.solid_time, b.solid_time);
    const std::pair<const char *, const std::vector<double> Snapshot::*> fields[] = {
        {"x", &Snapshot::x},
        {"v", &Snapshot::v},
        {"u", &Snapshot::u},
        {"u_dot", &Snapshot::u_dot},
        {"q", &Snapshot::q},
        {"q_dot", &Snapshot::q_dot}};
    for (const auto &[name, field] : fields)
      {
        double            scale = 0;
        const std::size_t n     = differing(a.*field, b.*field, scale);
        if (rank0())
          std::cout << "[measure] " << what << ": " << name << " differs in " << n << " of "
                    << (a.*field).size() << " entries (max |" << name << "| " << scale << ")\n";
        EXPECT_EQ(n, 0u) << name;
        EXPECT_GT(scale, 0.0) << name << " never moved: the comparison would be empty";
      }
  }

  std::filesystem::path
  scratch(const std::string &name)
  {
    return std::filesystem::temp_directory_path() / ("cellmech_coupled_" + name);
  }
} // namespace

TEST(CoupledRestart, CheckpointAtHalfTheRunContinuesBitForBit)
{
  const unsigned int half   = 12;
  const auto         prefix = scratch("restart");
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
    {
      // The solid's checkpoint is serial (its internal variables are numbered by partition):
      // the coupled one refuses, before it writes anything.
      CoupledBall run;
      EXPECT_THROW(run.driver->write_checkpoint(prefix), std::runtime_error);
      return;
    }
  Snapshot uninterrupted, written_and_continued, restarted;
  {
    CoupledBall run;
    run.advance(2 * half);
    uninterrupted = snapshot(run, scratch("state_a.h5"));
  }
  {
    CoupledBall run;
    run.advance(half);
    run.driver->write_checkpoint(prefix);
    // Writing leaves the run as it was.
    run.advance(half);
    written_and_continued = snapshot(run, scratch("state_b.h5"));
  }
  {
    CoupledBall run;
    run.driver->read_checkpoint(prefix);
    EXPECT_EQ(run.driver->windows(), half);
    run.advance(half);
    restarted = snapshot(run, scratch("state_c.h5"));
  }
  expect_identical(uninterrupted, written_and_continued, "checkpoint written at window 12");
  expect_identical(uninterrupted, restarted, "restarted at window 12, against uninterrupted");
  for (const char *part : {"particles", "continuum", "coupling"})
    std::filesystem::remove(prefix.string() + "_" + part + ".h5");
  for (const char *state : {"state_a.h5", "state_b.h5", "state_c.h5"})
    std::filesystem::remove(scratch(state));
}

TEST(CoupledRestart, MismatchedSetIsRefused)
{
  const auto prefix = scratch("mismatch"), other = scratch("mismatch_other");
  {
    CoupledBall run;
    run.advance(2);
    run.driver->write_checkpoint(prefix);
    run.advance(1);
    run.driver->write_checkpoint(other);
  }
  // The particles of one checkpoint with the continuum and the manifest of another.
  std::filesystem::copy_file(other.string() + "_particles.h5",
                             prefix.string() + "_particles.h5",
                             std::filesystem::copy_options::overwrite_existing);
  CoupledBall run;
  EXPECT_THROW(run.driver->read_checkpoint(prefix), std::runtime_error);
  for (const auto &p : {prefix, other})
    for (const char *part : {"particles", "continuum", "coupling"})
      std::filesystem::remove(p.string() + "_" + part + ".h5");
}

// The particle kernels run on OpenMP threads (fixed-point force sums, counter-based noise); the
// continuum takes what they hand over. Serial: the snapshot reads the solid's serial checkpoint.
TEST(CoupledThreads, OneAndTwoThreadsGiveIdenticalResults)
{
  const int             before = omp_get_max_threads();
  std::vector<Snapshot> runs;
  for (const int n : {1, 2})
    {
      omp_set_num_threads(n);
      CoupledBall run;
      run.advance(12);
      runs.push_back(snapshot(run, scratch("threads_state.h5")));
    }
  omp_set_num_threads(before);
  expect_identical(runs[0], runs[1], "1 against 2 threads");
  std::filesystem::remove(scratch("threads_state.h5"));
}
