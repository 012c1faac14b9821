// The membrane terms with a weight field (particles/core/weight_field.h): the checks of
// tests/particles/weight_checks.h for WLC-POW, Kantor bending, area (local and global parts) and
// the viscous bonds (dissipative part times w, random part times sqrt(w)); the weights' way through
// rupture and checkpoints, and a weighted engine run through a checkpoint and restart.

#include "../fluid_fixture.h"
#include "../weight_checks.h"
#include "membrane_fixture.h"

#include "particles/engine.h"
#include "particles/forces/pair_dpd.h"
#include "particles/io/hdf5_file.h"
#include "particles/membrane/membrane_area.h"
#include "particles/membrane/membrane_bending_kantor.h"
#include "particles/membrane/membrane_mesh.h"
#include "particles/membrane/membrane_viscous_bonds.h"
#include "particles/membrane/membrane_wlc_pow.h"

#include <gtest/gtest.h>

#include <filesystem>

using namespace cellmech::particles;
using namespace cellmech::particles::testing;

namespace
{
  /// The jiggled 42-vertex sphere of test_membrane_terms.cc.
  struct MembraneRig
  {
    ParticleSystem system{membrane_species()};
    Box            box{{{20, 20, 20}}, {{false, false, false}}};
    MembraneMesh   mesh;

    MembraneRig()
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

  template <typename Term>
  struct Weigh
  {
    void
    operator()(ForceTerm &t, const ParticleSystem &s, const Box &b, const WeightField &w) const
    {
      dynamic_cast<Term &>(t).set_weight_field(w, s, b);
    }
  };

  /// A rig of one term: `Make` builds it on the reference state.
  template <typename Term, typename Make>
  struct TermRig : MembraneRig
  {
    std::unique_ptr<ForceTerm>
    make()
    {
      return Make{}(*this);
    }
    void
    weigh(ForceTerm &t, const WeightField &w)
    {
      Weigh<Term>{}(t, system, box, w);
    }
    void
    weigh_members(ForceTerm &t, const WeightField &w)
    {
      dynamic_cast<Term &>(t).set_weight_field(w, system, box, Blending::force);
    }
  };

  struct MakeWlc
  {
    std::unique_ptr<ForceTerm>
    operator()(const MembraneRig &m) const
    {
      MembraneWlcPow::Parameters p;
      p.mu0 = 100;
      return std::make_unique<MembraneWlcPow>(m.mesh, m.system, m.box, p);
    }
  };
  struct MakeWlcUniformM1
  {
    std::unique_ptr<ForceTerm>
    operator()(const MembraneRig &m) const
    {
      MembraneWlcPow::Parameters p;
      p.mu0         = 50;
      p.m           = 1;
      p.x0          = 0.4;
      p.stress_free = false;
      return std::make_unique<MembraneWlcPow>(m.mesh, m.system, m.box, p);
    }
  };
  struct MakeKantor
  {
    std::unique_ptr<ForceTerm>
    operator()(const MembraneRig &m) const
    {
      MembraneBendingKantor::Parameters p;
      p.kb     = 65;
      p.theta0 = 0.2;
      return std::make_unique<MembraneBendingKantor>(m.mesh, m.system, m.box, p);
    }
  };
  struct MakeKantorStressFree
  {
    std::unique_ptr<ForceTerm>
    operator()(const MembraneRig &m) const
    {
      MembraneBendingKantor::Parameters p;
      p.kb          = 65;
      p.stress_free = true;
      return std::make_unique<MembraneBendingKantor>(m.mesh, m.system, m.box, p);
    }
  };
  struct MakeArea
  {
    std::unique_ptr<ForceTerm>
    operator()(const MembraneRig &m) const
    {
      return std::make_unique<MembraneArea>(m.mesh, m.system, m.box, MembraneArea::Parameters{});
    }
  };
  /// The local part alone (k_a = 0): force blending weighs it member by member, while the
  /// global part's factor takes the weighted total area (not a member's property).
  struct MakeAreaLocal
  {
    std::unique_ptr<ForceTerm>
    operator()(const MembraneRig &m) const
    {
      MembraneArea::Parameters p;
      p.ka = 0;
      p.kd = 300;
      return std::make_unique<MembraneArea>(m.mesh, m.system, m.box, p);
    }
  };
  struct MakeAreaTarget
  {
    std::unique_ptr<ForceTerm>
    operator()(const MembraneRig &m) const
    {
      MembraneArea::Parameters p;
      p.target_area = 30;
      return std::make_unique<MembraneArea>(m.mesh, m.system, m.box, p);
    }
  };
  /// kBT = 0: the dissipative force alone; kBT > 0 and particles at rest: the random one alone.
  template <int kBT>
  struct MakeViscous
  {
    std::unique_ptr<ForceTerm>
    operator()(const MembraneRig &m) const
    {
      MembraneViscousBonds::Parameters p;
      p.kBT   = kBT;
      p.eta_m = 5;
      return std::make_unique<MembraneViscousBonds>(m.mesh, m.system, p);
    }
  };

  using WlcRig              = TermRig<MembraneWlcPow, MakeWlc>;
  using WlcUniformM1Rig     = TermRig<MembraneWlcPow, MakeWlcUniformM1>;
  using KantorRig           = TermRig<MembraneBendingKantor, MakeKantor>;
  using KantorStressFreeRig = TermRig<MembraneBendingKantor, MakeKantorStressFree>;
  using AreaRig             = TermRig<MembraneArea, MakeArea>;
  using AreaTargetRig       = TermRig<MembraneArea, MakeAreaTarget>;
  using AreaLocalRig        = TermRig<MembraneArea, MakeAreaLocal>;

  /// The viscous bonds with moving particles (kBT 0: dissipative force only) or at rest.
  template <int kBT, bool moving>
  struct ViscousRig : TermRig<MembraneViscousBonds, MakeViscous<kBT>>
  {
    void
    deform()
    {
      MembraneRig::deform();
      if (moving)
        for (std::size_t i = 0; i < this->system.size(); ++i)
          {
            this->system.vx[i] = hash_uniform(7 * i);
            this->system.vy[i] = hash_uniform(7 * i + 1);
            this->system.vz[i] = hash_uniform(7 * i + 2);
          }
    }
  };
} // namespace

TEST(WeightedMembraneTerms, UniformWeightScalesForcesEnergyVirial)
{
  for (const double c : {0.3, 0.0, 1.0})
    {
      check_uniform_weight<WlcRig>("wlc_stress_free", c);
      check_uniform_weight<WlcUniformM1Rig>("wlc_uniform_m1", c);
      check_uniform_weight<KantorRig>("kantor_theta0", c);
      check_uniform_weight<KantorStressFreeRig>("kantor_stress_free", c);
      check_uniform_weight<AreaRig>("area", c);
      check_uniform_weight<AreaTargetRig>("area_target", c);
      // gamma times c: the dissipative force and virial times c; sigma times sqrt(c).
      check_uniform_weight<ViscousRig<0, true>>("viscous_dissipative", c, c, 0, false);
      check_uniform_weight<ViscousRig<1, false>>("viscous_random", c, 0, std::sqrt(c), false);
    }
}

TEST(WeightedMembraneTerms, ForceBlendingWeighsEachMember)
{
  check_force_blending<WlcRig>("wlc_stress_free");
  check_force_blending<WlcUniformM1Rig>("wlc_uniform_m1");
  check_force_blending<KantorRig>("kantor_theta0");
  check_force_blending<KantorStressFreeRig>("kantor_stress_free");
  check_force_blending<AreaLocalRig>("area_local");
}

TEST(WeightedMembraneTerms, NonUniformWeightForceIsMinusGradientOfEnergy)
{
  check_weighted_gradient<WlcRig>("wlc_stress_free");
  check_weighted_gradient<WlcUniformM1Rig>("wlc_uniform_m1");
  check_weighted_gradient<KantorRig>("kantor_theta0");
  check_weighted_gradient<KantorStressFreeRig>("kantor_stress_free");
  check_weighted_gradient<AreaRig>("area");
  check_weighted_gradient<AreaTargetRig>("area_target");
}

TEST(WeightedMembraneTerms, WeightOneIsBitIdenticalToNoWeights)
{
  check_weight_one_is_identity<WlcRig>("wlc_stress_free");
  check_weight_one_is_identity<KantorStressFreeRig>("kantor_stress_free");
  check_weight_one_is_identity<AreaRig>("area");
  check_weight_one_is_identity<AreaTargetRig>("area_target");
  check_weight_one_is_identity<ViscousRig<1, true>>("viscous");
}

TEST(WeightedMembraneTerms, WeightsSurviveReorder)
{
  check_weights_survive_reorder<WlcRig>("wlc_stress_free");
  check_weights_survive_reorder<KantorStressFreeRig>("kantor_stress_free");
  check_weights_survive_reorder<AreaRig>("area");
  check_weights_survive_reorder<ViscousRig<1, true>>("viscous");
}

TEST(WeightedMembraneTerms, TupleWeightIsTheFieldAtTheTupleCentre)
{
  // A bond's weight is the field at its midpoint, a dihedral's at the midpoint of its shared edge
  // (b, c), in the positions of set_weight_field(); the field here is x itself (scaled into
  // [0, 1]), so the weight reads back the centre's x.
  MembraneRig           m;
  const auto            field = [](const Eigen::Vector3d &x) { return x[0] / 20; };
  MembraneWlcPow        wlc(m.mesh, m.system, m.box, MembraneWlcPow::Parameters{});
  MembraneBendingKantor kantor(m.mesh, m.system, m.box, MembraneBendingKantor::Parameters{});
  wlc.set_weight_field(field, m.system, m.box);
  kantor.set_weight_field(field, m.system, m.box);
  const auto x = [&](std::uint32_t id) { return m.system.x[m.system.index(id)]; };
  ASSERT_EQ(wlc.weights().size(), wlc.bonds().size());
  for (std::size_t k = 0; k < wlc.bonds().size(); ++k)
    EXPECT_NEAR(
        wlc.weights()[k], 0.5 * (x(wlc.bonds().ids(k)[0]) + x(wlc.bonds().ids(k)[1])) / 20, 1e-15);
  const auto quads = m.mesh.dihedral_ids();
  ASSERT_EQ(kantor.weights().size(), quads.size());
  for (std::size_t k = 0; k < quads.size(); ++k)
    EXPECT_NEAR(kantor.weights()[k], 0.5 * (x(quads[k][1]) + x(quads[k][2])) / 20, 1e-15);
  EXPECT_THROW(wlc.set_weight_field([](const Eigen::Vector3d &) { return 1.5; }, m.system, m.box),
               std::invalid_argument);
}

TEST(WeightedMembraneTerms, WeightsFollowRuptureAndCheckpoints)
{
  namespace fs = std::filesystem;
  MembraneRig          m;
  const WeightField    field = linear_in_x(m.system);
  MembraneWlcPow       wlc(m.mesh, m.system, m.box, MembraneWlcPow::Parameters{});
  MembraneViscousBonds viscous(m.mesh, m.system, MembraneViscousBonds::Parameters{});
  MembraneArea         area(m.mesh, m.system, m.box, MembraneArea::Parameters{});
  wlc.set_weight_field(field, m.system, m.box);
  viscous.set_weight_field(field, m.system, m.box);
  area.set_weight_field(field, m.system, m.box);
  // Rupture of the first bond: the other bonds keep their weights.
  const auto before = wlc.weights();
  const auto ids    = wlc.bonds().ids(0);
  wlc.remove_bonds([](std::size_t k) { return k == 0; });
  ASSERT_TRUE(viscous.remove_bond(ids[0], ids[1]));
  EXPECT_TRUE(std::vector<double>(before.begin() + 1, before.end()) == wlc.weights());
  EXPECT_TRUE(viscous.weights() == wlc.weights());

  const fs::path path = fs::temp_directory_path() / "cellmech_weighted_membrane.h5";
  {
    io::Hdf5File file(path, io::Hdf5File::Mode::create);
    wlc.write_state(file, "wlc/");
    viscous.write_state(file, "viscous/");
    area.write_state(file, "area/");
  }
  MembraneRig          fresh;
  MembraneWlcPow       wlc2(fresh.mesh, fresh.system, fresh.box, MembraneWlcPow::Parameters{});
  MembraneViscousBonds viscous2(fresh.mesh, fresh.system, MembraneViscousBonds::Parameters{});
  MembraneArea         area2(fresh.mesh, fresh.system, fresh.box, MembraneArea::Parameters{});
  {
    const io::Hdf5File file(path, io::Hdf5File::Mode::read);
    wlc2.read_state(file, "wlc/");
    viscous2.read_state(file, "viscous/");
    area2.read_state(file, "area/");
  }
  fs::remove(path);
  EXPECT_TRUE(wlc2.weights() == wlc.weights());
  EXPECT_TRUE(viscous2.weights() == viscous.weights());
  EXPECT_TRUE(area2.weights() == area.weights());
  m.deform();
  fresh.deform();
  EXPECT_TRUE(evaluate(area2, fresh.system, fresh.box).f == evaluate(area, m.system, m.box).f);
  EXPECT_TRUE(evaluate(wlc2, fresh.system, fresh.box).f == evaluate(wlc, m.system, m.box).f);
}

namespace
{
  /// A thermal membrane in a DPD bath of its own vertices, every weighted term weighted by a field
  /// linear in x (when `weigh`), in an engine.
  struct WeightedThermalMembrane
  {
    ParticleSystem          system{membrane_species()};
    MembraneMesh            mesh;
    std::unique_ptr<Engine> engine;

    explicit WeightedThermalMembrane(bool weigh)
    {
      mesh = sphere_mesh(1.2, 60, Eigen::Vector3d(4, 4, 4));
      mesh.add_to_system(system, 0);
      Box                box({{8, 8, 8}}, {{true, true, true}});
      Engine::Parameters p;
      p.time_step             = 0.005;
      p.seed                  = 13;
      engine                  = std::make_unique<Engine>(system, box, p);
      const WeightField field = linear_in_x(system);
      auto dpd = std::make_unique<PairDpd>(1.0, 1, std::vector<DpdCoefficients>{{100, 45, 0.5}});
      auto wlc = std::make_unique<MembraneWlcPow>(mesh, system, box, MembraneWlcPow::Parameters{});
      MembraneViscousBonds::Parameters v;
      v.eta_m     = 10;
      auto visc   = std::make_unique<MembraneViscousBonds>(mesh, system, v);
      auto kantor = std::make_unique<MembraneBendingKantor>(
          mesh, system, box, MembraneBendingKantor::Parameters{});
      auto area = std::make_unique<MembraneArea>(mesh, system, box, MembraneArea::Parameters{});
      if (weigh)
        {
          std::vector<double> w(system.size());
          for (std::size_t i = 0; i < system.size(); ++i)
            w[system.id[i]] = field({system.x[i], system.y[i], system.z[i]});
          dpd->set_particle_weights(w);
          wlc->set_weight_field(field, system, box);
          visc->set_weight_field(field, system, box);
          kantor->set_weight_field(field, system, box);
          area->set_weight_field(field, system, box);
        }
      engine->add_force_term(std::move(dpd));
      engine->add_force_term(std::move(wlc));
      engine->add_force_term(std::move(visc));
      engine->add_force_term(std::move(kantor));
      engine->add_force_term(std::move(area));
      engine->setup();
    }
  };
} // namespace

TEST(WeightedMembraneTerms, RunCheckpointAndRestartRestoreTheWeights)
{
  // The restarted engine is built without weights: only the checkpoint gives them back, and the
  // trajectory must then continue bit for bit. An unweighted run is different (so the weights
  // matter to this trajectory).
  namespace fs = std::filesystem;
  WeightedThermalMembrane run(true), plain(false);
  for (int step = 0; step < 30; ++step)
    {
      run.engine->step();
      plain.engine->step();
    }
  const fs::path checkpoint = fs::temp_directory_path() / "cellmech_weighted_restart.h5";
  run.engine->write_checkpoint(checkpoint);
  for (int step = 0; step < 30; ++step)
    run.engine->step();
  WeightedThermalMembrane restarted(false);
  restarted.engine->read_checkpoint(checkpoint);
  fs::remove(checkpoint);
  for (int step = 0; step < 30; ++step)
    restarted.engine->step();
  EXPECT_TRUE(by_id(restarted.system, restarted.system.x) == by_id(run.system, run.system.x));
  EXPECT_TRUE(by_id(restarted.system, restarted.system.vy) == by_id(run.system, run.system.vy));
  EXPECT_FALSE(by_id(plain.system, plain.system.x) == by_id(run.system, run.system.x));
}
