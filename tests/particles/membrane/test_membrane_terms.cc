// Force-style tests of every membrane term (as for the pair terms): F = -grad U by central
// differences, zero net force and torque, energy/virial/forces of a fixed small mesh against stored
// references; the viscous bonds' noise against fluctuation-dissipation; and a run with every term,
// a DPD thermostat, checkpoint and restart compared bit for bit.

#include "../fluid_fixture.h"
#include "../reference_file.h"
#include "membrane_fixture.h"

#include "particles/core/random.h"
#include "particles/engine.h"
#include "particles/forces/pair_dpd.h"
#include "particles/membrane/membrane_area.h"
#include "particles/membrane/membrane_bending_juelicher.h"
#include "particles/membrane/membrane_bending_kantor.h"
#include "particles/membrane/membrane_mesh.h"
#include "particles/membrane/membrane_rupture.h"
#include "particles/membrane/membrane_viscous_bonds.h"
#include "particles/membrane/membrane_volume.h"
#include "particles/membrane/membrane_wlc_pow.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <filesystem>
#include <functional>

using namespace cellmech::particles;
using namespace cellmech::particles::testing;

namespace
{
  /// A jiggled 42-vertex sphere of radius 1.5 (its own references are taken before a second
  /// jiggle, so stress-free terms have non-zero forces).
  struct SmallMembrane
  {
    ParticleSystem system{membrane_species()};
    Box            box{{{20, 20, 20}}, {{false, false, false}}};
    MembraneMesh   mesh;

    SmallMembrane()
    {
      mesh = icosphere(1.5, 1, Eigen::Vector3d(10, 10, 10));
      mesh.add_to_system(system, 0);
      jiggle(system, 0.05, 1);
    }
    void
    deform()
    {
      jiggle(system, 0.08, 2);
    }
  };

  using TermFactory = std::function<std::unique_ptr<ForceTerm>(const SmallMembrane &)>;

  struct Case
  {
    std::string name;
    TermFactory make;
  };

  std::vector<Case>
  conservative_cases()
  {
    std::vector<Case> cases;
    cases.push_back({"wlc_stress_free", [](const SmallMembrane &m) {
                       MembraneWlcPow::Parameters p;
                       p.mu0 = 100;
                       return std::make_unique<MembraneWlcPow>(m.mesh, m.system, m.box, p);
                     }});
    cases.push_back({"wlc_uniform_m1", [](const SmallMembrane &m) {
                       MembraneWlcPow::Parameters p;
                       p.mu0         = 50;
                       p.m           = 1;
                       p.x0          = 0.4;
                       p.stress_free = false;
                       return std::make_unique<MembraneWlcPow>(m.mesh, m.system, m.box, p);
                     }});
    cases.push_back({"kantor_theta0", [](const SmallMembrane &m) {
                       MembraneBendingKantor::Parameters p;
                       p.kb     = 65;
                       p.theta0 = 0.2;
                       return std::make_unique<MembraneBendingKantor>(m.mesh, m.system, m.box, p);
                     }});
    cases.push_back({"kantor_stress_free", [](const SmallMembrane &m) {
                       MembraneBendingKantor::Parameters p;
                       p.kb          = 65;
                       p.stress_free = true;
                       return std::make_unique<MembraneBendingKantor>(m.mesh, m.system, m.box, p);
                     }});
    cases.push_back({"juelicher", [](const SmallMembrane &m) {
                       MembraneBendingJuelicher::Parameters p;
                       p.kappa = 20;
                       return std::make_unique<MembraneBendingJuelicher>(m.mesh, m.system, p);
                     }});
    cases.push_back({"juelicher_H0", [](const SmallMembrane &m) {
                       MembraneBendingJuelicher::Parameters p;
                       p.kappa = 20;
                       p.H0    = 0.3;
                       return std::make_unique<MembraneBendingJuelicher>(m.mesh, m.system, p);
                     }});
    cases.push_back({"area", [](const SmallMembrane &m) {
                       MembraneArea::Parameters p;
                       return std::make_unique<MembraneArea>(m.mesh, m.system, m.box, p);
                     }});
    cases.push_back({"area_target", [](const SmallMembrane &m) {
                       MembraneArea::Parameters p;
                       p.target_area = 30;
                       return std::make_unique<MembraneArea>(m.mesh, m.system, m.box, p);
                     }});
    cases.push_back({"volume", [](const SmallMembrane &m) {
                       MembraneVolume::Parameters p;
                       p.target_volume = 15;
                       return std::make_unique<MembraneVolume>(m.mesh, m.system, m.box, p);
                     }});
    return cases;
  }
} // namespace

TEST(MembraneTerms, ForceIsMinusGradientOfEnergy)
{
  for (const auto &c : conservative_cases())
    {
      SmallMembrane m;
      auto          term = c.make(m);
      m.deform();
      const auto   e0    = evaluate(*term, m.system, m.box);
      const auto   check = check_gradient(*term, m.system, m.box, e0);
      const double error = check.error;
      const double norm  = check.norm2;
      std::cout << c.name << ": energy " << e0.energy << ", |F| " << std::sqrt(norm)
                << ", relative |F - F_fd| / |F_fd| = " << error << "\n";
      EXPECT_GT(norm, 1e-6) << c.name;
      EXPECT_LE(error, 1e-6) << c.name;
    }
}

TEST(MembraneTerms, NetForceAndTorqueVanish)
{
  for (const auto &c : conservative_cases())
    {
      SmallMembrane m;
      auto          term = c.make(m);
      m.deform();
      const auto      e = evaluate(*term, m.system, m.box);
      Eigen::Vector3d F = Eigen::Vector3d::Zero(), T = Eigen::Vector3d::Zero();
      double          scale = 0;
      for (std::size_t i = 0; i < m.system.size(); ++i)
        {
          const Eigen::Vector3d f(e.f[3 * i], e.f[3 * i + 1], e.f[3 * i + 2]);
          const Eigen::Vector3d r(m.system.x[i] - 10, m.system.y[i] - 10, m.system.z[i] - 10);
          F += f;
          T += r.cross(f);
          scale = std::max(scale, f.norm());
        }
      std::cout << c.name << ": |sum F| / max|F| = " << F.norm() / scale
                << ", |sum r x F| / max|F| = " << T.norm() / scale << "\n";
      // Fixed-point rounding (2^-32 per component and particle) is the only source.
      EXPECT_LE(F.norm(), 1e-8 * m.system.size()) << c.name;
      EXPECT_LE(T.norm(), 1e-7 * m.system.size()) << c.name;
    }
}

TEST(MembraneTerms, ReferenceEnergyVirialForces)
{
  namespace fs = std::filesystem;
  ReferenceFile ref(fs::path(CELLMECH_TEST_REFERENCE_DIR) / "membrane_terms.txt");
  for (const auto &c : conservative_cases())
    {
      SmallMembrane m;
      auto          term = c.make(m);
      m.deform();
      const auto e = evaluate(*term, m.system, m.box);
      ref.check(c.name + "_energy", e.energy, 1e-9);
      for (int k = 0; k < 6; ++k)
        ref.check(c.name + "_virial_" + std::to_string(k), e.tally.conservative[k], 1e-9);
      for (std::uint32_t id = 0; id < 6; ++id)
        for (int d = 0; d < 3; ++d)
          ref.check(c.name + "_f" + std::to_string(d) + "_" + std::to_string(id),
                    e.f[3 * m.system.index(id) + d],
                    1e-8);
      // The virial of a translation-invariant term is sum r (x) F, from any origin.
      double w[3] = {0, 0, 0};
      for (std::size_t i = 0; i < m.system.size(); ++i)
        {
          w[0] += m.system.x[i] * e.f[3 * i];
          w[1] += m.system.y[i] * e.f[3 * i + 1];
          w[2] += m.system.z[i] * e.f[3 * i + 2];
        }
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(e.tally.conservative[k], w[k], 1e-6 * (1 + std::abs(w[k]))) << c.name;
    }
  ref.finish();
}

TEST(MembraneViscousBonds, NoiseObeysFluctuationDissipation)
{
  SmallMembrane                    m;
  MembraneViscousBonds::Parameters p;
  p.eta_m = 30;
  p.ratio = 1.0;
  MembraneViscousBonds term(m.mesh, m.system, p);
  EXPECT_NEAR(std::sqrt(3.0) * (term.gamma_T() + term.gamma_C() / 4), 30, 1e-12);

  // At rest only the random force acts; over many steps its covariance along and across a bond is
  // 2 kBT (gamma_T + gamma_C) / dt and 2 kBT gamma_T / dt.
  const double    dt  = 0.01;
  const auto      ids = term.bonds().ids(0);
  const auto      i = m.system.index(ids[0]), j = m.system.index(ids[1]);
  Eigen::Vector3d e(
      m.system.x[i] - m.system.x[j], m.system.y[i] - m.system.y[j], m.system.z[i] - m.system.z[j]);
  e.normalize();
  const Eigen::Vector3d t = e.cross(Eigen::Vector3d::UnitZ()).normalized();
  // The term adds every bond of particle i; use a two-particle mesh view instead: take the force of
  // bond 0 alone from its definition by removing the others.
  for (std::size_t k = term.bonds().size(); k-- > 1;)
    term.remove_bond(term.bonds().ids(k)[0], term.bonds().ids(k)[1]);
  ASSERT_EQ(term.bonds().size(), 1u);
  double             along = 0, across = 0, mixed = 0;
  const unsigned int n = 100000;
  for (unsigned int step = 0; step < n; ++step)
    {
      const auto            ev = evaluate(term, m.system, m.box, dt, step, 7);
      const Eigen::Vector3d f(ev.f[3 * i], ev.f[3 * i + 1], ev.f[3 * i + 2]);
      along += f.dot(e) * f.dot(e) / n;
      across += f.dot(t) * f.dot(t) / n;
      mixed += f.dot(e) * f.dot(t) / n;
    }
  const double want_along  = 2 * (term.gamma_T() + term.gamma_C()) / dt;
  const double want_across = 2 * term.gamma_T() / dt;
  std::cout << "random force variance along " << along << " (want " << want_along << "), across "
            << across << " (want " << want_across << "), mixed " << mixed << "\n";
  EXPECT_NEAR(along / want_along, 1, 0.03);
  EXPECT_NEAR(across / want_across, 1, 0.03);
  EXPECT_NEAR(mixed / want_along, 0, 0.03);

  // Dissipation: a relative velocity along the bond is damped by gamma_T + gamma_C, across it by
  // gamma_T (the random part averages out over the keys; subtract it by evaluating at rest).
  const auto rest = evaluate(term, m.system, m.box, dt, 3, 7);
  m.system.vx[i] += 1.0;
  const auto            moving = evaluate(term, m.system, m.box, dt, 3, 7);
  const Eigen::Vector3d fd(moving.f[3 * i] - rest.f[3 * i],
                           moving.f[3 * i + 1] - rest.f[3 * i + 1],
                           moving.f[3 * i + 2] - rest.f[3 * i + 2]);
  const Eigen::Vector3d v(1, 0, 0);
  const Eigen::Vector3d want = -term.gamma_T() * v - term.gamma_C() * v.dot(e) * e;
  EXPECT_LE((fd - want).norm(), 1e-5 * want.norm());
}

TEST(MembraneViscousBonds, NoiseIsNotTheDpdPairNoise)
{
  const std::uint32_t seed  = 5;
  int                 equal = 0;
  for (std::uint64_t step = 0; step < 200; ++step)
    {
      const auto w = MembraneViscousBonds::variates(
          stream_key(seed, step, RandomStream::membrane_bonds), 3, 9);
      const double dpd = unit_variance_uniform(pair_random_bits(step_key(seed, step), 3, 9));
      for (const double x : w)
        equal += x == dpd;
    }
  EXPECT_EQ(equal, 0);
  // Symmetric in the pair, so F_ij = -F_ji.
  EXPECT_EQ(MembraneViscousBonds::variates(77, 3, 9), MembraneViscousBonds::variates(77, 9, 3));
}

namespace
{
  struct ThermalMembrane
  {
    ParticleSystem          system{membrane_species()};
    MembraneMesh            mesh;
    std::unique_ptr<Engine> engine;
    MembraneRupture        *rupture = nullptr;

    explicit ThermalMembrane(std::uint32_t seed)
    {
      mesh = sphere_mesh(1.2, 60, Eigen::Vector3d(4, 4, 4));
      mesh.add_to_system(system, 0);
      Box                box({{8, 8, 8}}, {{true, true, true}});
      Engine::Parameters p;
      p.time_step = 0.005;
      p.seed      = seed;
      engine      = std::make_unique<Engine>(system, box, p);
      engine->add_force_term(
          std::make_unique<PairDpd>(1.0, 1, std::vector<DpdCoefficients>{{100, 45, 0.5}}));
      MembraneWlcPow::Parameters w;
      w.mu0                                = 100;
      auto                             wlc = std::make_unique<MembraneWlcPow>(mesh, system, box, w);
      MembraneViscousBonds::Parameters v;
      v.eta_m   = 10;
      auto visc = std::make_unique<MembraneViscousBonds>(mesh, system, v);
      auto hook =
          std::make_unique<MembraneRupture>(*wlc, visc.get(), MembraneRupture::Parameters{});
      rupture = hook.get();
      engine->add_force_term(std::move(wlc));
      engine->add_force_term(std::move(visc));
      MembraneBendingKantor::Parameters k;
      k.kb = 65;
      engine->add_force_term(std::make_unique<MembraneBendingKantor>(mesh, system, box, k));
      engine->add_force_term(std::make_unique<MembraneBendingJuelicher>(
          mesh, system, MembraneBendingJuelicher::Parameters{}));
      engine->add_force_term(
          std::make_unique<MembraneArea>(mesh, system, box, MembraneArea::Parameters{}));
      engine->add_force_term(
          std::make_unique<MembraneVolume>(mesh, system, box, MembraneVolume::Parameters{}));
      engine->add_plugin(std::move(hook));
      engine->setup();
    }
  };
} // namespace

TEST(MembraneTerms, RunWithAllTermsThenCheckpointAndRestart)
{
  namespace fs = std::filesystem;
  ThermalMembrane run(11);
  for (int step = 0; step < 50; ++step)
    run.engine->step();
  const fs::path checkpoint = fs::temp_directory_path() / "cellmech_membrane_restart.h5";
  run.engine->write_checkpoint(checkpoint);
  for (int step = 0; step < 50; ++step)
    run.engine->step();
  Observables obs;
  run.engine->observe_now(obs);
  for (const auto *name : {"membrane wlc pow",
                           "membrane bending kantor",
                           "membrane bending juelicher",
                           "membrane area",
                           "membrane volume"})
    {
      ASSERT_TRUE(obs.term_energy.count(name)) << name;
      EXPECT_TRUE(std::isfinite(obs.term_energy[name])) << name;
    }

  ThermalMembrane restarted(11);
  restarted.engine->read_checkpoint(checkpoint);
  for (int step = 0; step < 50; ++step)
    restarted.engine->step();
  EXPECT_TRUE(by_id(restarted.system, restarted.system.x) == by_id(run.system, run.system.x));
  EXPECT_TRUE(by_id(restarted.system, restarted.system.vy) == by_id(run.system, run.system.vy));
  fs::remove(checkpoint);
}
