// The rheology pipeline of cases/cytoskeleton_rheology on known inputs: (1) the sinusoid fit
// recovers amplitude and phase of a synthetic noisy signal; (2) a plain DPD fluid (a = 25,
// gamma = 4.5, rho = 3, kBT = 1) sheared the same way gives G' ~ 0 and G'' = 2 pi f eta with the
// engine's Lees-Edwards viscosity eta = 0.871 +- 0.016 (docs/validation.md); (3) the network:
// G' > 0 and G' > G'' at low frequency, and 10 stable cycles at the highest frequency of the
// default scene; (4) the same driven by two plates (Rheology/Driving = plates): the network
// elastic at a frequency low enough for the plate force to be quasi-static, and the DPD fluid
// between plates viscous with the oscillatory Couette solution.

#include "cases/analysis/sinusoid_fit.h"
#include "cases/cytoskeleton_rheology/oscillatory_shear.h"
#include "particles/builders/fluid_fill.h"
#include "particles/cytoskeleton/network_generator.h"
#include "particles/engine.h"
#include "particles/forces/pair_dpd.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <complex>
#include <cstdlib>
#include <random>

using namespace cellmech;
using namespace cellmech::particles;
using namespace cellmech::particles::cytoskeleton;

namespace
{
  struct SingleThread
  {
    int before = omp_get_max_threads();
    SingleThread()
    {
      // Small systems: on a loaded machine OpenMP barriers cost more than the work.
      omp_set_num_threads(1);
    }
    ~SingleThread()
    {
      omp_set_num_threads(before);
    }
  };
} // namespace

TEST(RheologyPipeline, FitRecoversSyntheticNoisySinusoid)
{
  std::mt19937                     rng(3);
  std::normal_distribution<double> noise(0.0, 0.5);
  const double                     A = 1.3, phi = 0.7, omega = 2 * M_PI * 0.25;
  std::vector<double>              t, y;
  for (int k = 0; k < 4000; ++k)
    {
      t.push_back(0.01 * k);
      y.push_back(A * std::sin(omega * t.back() + phi) + 0.2 + noise(rng));
    }
  const auto fit = analysis::fit_sinusoid(t, y, omega, true);
  std::cout << "synthetic: A = " << fit.amplitude << " +- " << fit.amplitude_stderr << " (true "
            << A << "), phi = " << fit.phase << " +- " << fit.phase_stderr << " (true " << phi
            << ")\n";
  EXPECT_NEAR(fit.amplitude, A, 4 * fit.amplitude_stderr);
  EXPECT_NEAR(fit.phase, phi, 4 * fit.phase_stderr);
  EXPECT_LT(fit.amplitude_stderr, 0.03);
  const auto m = analysis::complex_modulus(fit, 0.02);
  EXPECT_NEAR(m.storage, A / 0.02 * std::cos(phi), 4 * m.storage_stderr);
  EXPECT_NEAR(m.loss, A / 0.02 * std::sin(phi), 4 * m.loss_stderr);
}

TEST(RheologyPipeline, DpdFluidIsViscousWithTheEngineViscosity)
{
  SingleThread one_thread;
  SpeciesTable species;
  species.add("fluid", 1.0);
  ParticleSystem system(species);
  const double   L = 8;
  fill_block(system, 0, Eigen::Vector3d::Zero(), Eigen::Vector3d(L, L, L), 3.0, 1.0, 5);
  Engine::Parameters ep;
  ep.time_step = 0.01;
  ep.seed      = 5;
  Engine engine(system, Box({{L, L, L}}, {{true, true, true}}), ep);
  engine.add_force_term(
      std::make_unique<PairDpd>(1.0, 1, std::vector<DpdCoefficients>{{25.0, 4.5, 1.0}}));
  engine.setup();
  for (int s = 0; s < 300; ++s)
    engine.step();
  // Low frequencies: at f = 0.2 in this box the flow is measurably non-affine (the viscous
  // penetration depth sqrt(2 nu / omega) ~ 0.7 is below the box side) and G' picks up the fluid's
  // inertia (measured G' = 0.22, G'' 7 % low); at f <= 0.05 the check holds. No immobilized slab
  // here: fluid particles stream through a slab of frozen fluid particles (it is no rigid plate),
  // so the fluid checks the Lees-Edwards, virial, fit and modulus chain on its own. gamma0 = 0.5
  // (strain-rate amplitude <= 0.16, where the fluid is Newtonian; at gamma0 = 1 G'' came out 6-8 %
  // low and G' = 0.03 at f = 0.05): at 2 % the stress amplitude
  // (0.02 x 2 pi f eta ~ 0.005) would sit far below the thermal stress noise (~0.1 per sample).
  rheology::OscillationProtocol protocol;
  protocol.strain_amplitude  = 0.5;
  protocol.profile_origin    = 0.5 * L;
  protocol.cycles            = 16;
  protocol.discard_cycles    = 2;
  protocol.samples_per_cycle = 500;
  const double eta = 0.871, eta_err = 0.016;
  for (const double f : {0.05})
    {
      const auto   r        = rheology::run_frequency(engine, f, protocol);
      const double expected = 2 * M_PI * f * eta;
      std::cout << "fluid f = " << f << ": G' = " << r.modulus.storage << " +- "
                << r.modulus.storage_stderr << ", G'' = " << r.modulus.loss << " +- "
                << r.modulus.loss_stderr << " (2 pi f eta = " << expected << " +- "
                << 2 * M_PI * f * eta_err << "), T = " << r.temperature << '\n';
      EXPECT_NEAR(r.modulus.loss, expected, 0.10 * expected);
      // G' ~ 0: within 4 standard errors, or below 15 % of G'' (the residual inertia of a finite
      // box).
      EXPECT_NEAR(r.modulus.storage, 0.0, std::max(4 * r.modulus.storage_stderr, 0.15 * expected));
    }
}

namespace
{
  /// A relaxed network in a periodic box with the Table 1 terms and Table 2 pairs.
  struct BoxNetwork
  {
    ParticleSystem          system;
    std::unique_ptr<Engine> engine;
    double                  L;

    BoxNetwork(unsigned int  n_beads,
               unsigned int  n_acps,
               unsigned int  relax_steps,
               std::uint32_t network_seed = 2,
               std::uint32_t engine_seed  = 9)
        : system(make_species())
    {
      NetworkParameters p;
      p.n_beads                = n_beads;
      p.n_acps                 = n_acps;
      p.seed                   = network_seed;
      L                        = std::cbrt(n_beads / 1.2578);
      const Network      net   = generate_network(system, 0, 1, p, NetworkDomain::box({{L, L, L}}));
      NetworkTerms       terms = make_network_terms(net, p, 1.0);
      Engine::Parameters ep;
      ep.time_step = 5e-4;
      ep.seed      = engine_seed;
      engine       = std::make_unique<Engine>(system, Box({{L, L, L}}, {{true, true, true}}), ep);
      engine->add_force_term(std::make_unique<PairDpd>(
          1.0, 2, std::vector<DpdCoefficients>(4, DpdCoefficients{100, 65, 0.25})));
      BondHarmonic *acp = terms.acp_bonds.get();
      engine->add_force_term(std::move(terms.filament_bonds));
      engine->add_force_term(std::move(terms.filament_angles));
      engine->add_force_term(std::move(terms.acp_bonds));
      engine->add_force_term(std::move(terms.acp_angles));
      engine->add_force_term(std::move(terms.torsion));
      engine->setup();
      for (unsigned int s = 0; s < relax_steps; ++s)
        {
          acp->shrink_rest_lengths(p.acp_rest_length, 1e-4);
          engine->step();
        }
      rheology::immobilize_bottom(system, 0.05, L);
    }

    static SpeciesTable
    make_species()
    {
      SpeciesTable s;
      s.add("actin", 1.0);
      s.add("acp", 1.0);
      return s;
    }
  };
} // namespace

TEST(RheologyPipeline, NetworkIsElasticAtLowFrequencyAndStableAtTheHighest)
{
  SingleThread                  one_thread;
  BoxNetwork                    net(900, 340, 4000);
  rheology::OscillationProtocol protocol; // gamma0 = 2 %, 10 cycles
  const auto                    high = rheology::run_frequency(*net.engine, 11.31, protocol);
  std::cout << "network f = 11.31: G' = " << high.modulus.storage << ", G'' = " << high.modulus.loss
            << ", T = " << high.temperature << " after " << high.steps << " steps\n";
  // Stable: the 10 cycles ran (an instability throws), the fit is finite. The temperature about
  // the affine profile is no stability measure here: at this frequency the network does not
  // follow the affine flow (it printed T = 29 about it), so it is reported, not tested.
  EXPECT_TRUE(std::isfinite(high.modulus.magnitude));
  // 10 cycles (the first one the start-up ramp) and the stop ramp's extra cycle.
  EXPECT_EQ(high.steps, 11u * static_cast<unsigned long long>(std::llround(1 / (11.31 * 5e-4))));
  const auto low = rheology::run_frequency(*net.engine, 2.0, protocol);
  std::cout << "network f = 2: G' = " << low.modulus.storage << " +- " << low.modulus.storage_stderr
            << ", G'' = " << low.modulus.loss << " +- " << low.modulus.loss_stderr
            << ", T = " << low.temperature << '\n';
  EXPECT_GT(low.modulus.storage, 3 * low.modulus.storage_stderr);
  EXPECT_GT(low.modulus.storage, low.modulus.loss);
}

TEST(RheologyPipeline, Table1NetworkIsStableInRelaxationAndAtTheHighestFrequency)
{
  // The full Table 1 network (2698 beads, 1000 ACPs) at network seed 3, engine seed 1: before the
  // torsion's axis taper this relaxation blew up at step 1096 (a torsion force of 5.4e5 on one
  // bead whose cross-linked partner had come within 0.03). Then 10 cycles at f = 8, the highest
  // frequency of the case's scenes, with the start-up and stop ramps.
  SingleThread                  one_thread;
  BoxNetwork                    net(2698, 1000, 4000, 3, 1);
  rheology::OscillationProtocol protocol; // gamma0 = 2 %, 10 cycles, 1 ramp cycle
  const auto                    r = rheology::run_frequency(*net.engine, 8.0, protocol);
  std::cout << "Table 1 network f = 8: G' = " << r.modulus.storage << " +- "
            << r.modulus.storage_stderr << ", G'' = " << r.modulus.loss << " +- "
            << r.modulus.loss_stderr << ", T = " << r.temperature << " after " << r.steps
            << " steps\n";
  EXPECT_TRUE(std::isfinite(r.modulus.magnitude));
  EXPECT_EQ(r.steps, 11u * 250u);
}

TEST(RheologyPipeline, NetworkBetweenPlatesIsElasticAtLowFrequency)
{
  // Rheology/Driving = plates: the relaxed network of the elastic test above cut into a slab, the
  // bottom 5 % a fixed plate, the top 5 % a plate driven along x by H gamma(t); the stress is the
  // top plate's x-force over its area. Unlike the volume-averaged virial of Lees-Edwards, the
  // plate force carries the sample's inertia: for a linear medium of density rho between plates H
  // apart the plate measures G* q cot(q), q = omega H sqrt(rho / G*) (a standing shear wave),
  // which is G* only while q << 1. Here (rho = 1240 / 716 = 1.73, H = 8.46, G' ~ 124: shear-wave
  // speed 8.5) f = 2 gives q = 12.6 and measured G' = -581, G'' = 1047 (a wave, not the
  // material); f = 0.2 (q = 1.26, q cot q = 0.41) gave G' = 75 +- 16; f = 0.1 (q = 0.63,
  // q cot q = 0.86) is low enough. 4 cycles (the first the ramp, 2 fitted) keep it under a minute.
  SingleThread one_thread;
  BoxNetwork   net(900, 340, 4000);
  // The fixture immobilized the bottom slab for Lees-Edwards; the plates take those particles
  // over (the same bottom 5 %), so free them first.
  for (std::size_t i = 0; i < net.system.size(); ++i)
    net.system.set_mobility(static_cast<std::uint32_t>(i), Mobility::dynamic);
  const auto plates = rheology::make_shear_plates(*net.engine, 0.05);
  std::cout << "plates: " << plates.bottom_ids.size() << " + " << plates.top_ids.size()
            << " particles, H = " << plates.gap << " (box " << net.L << "), cut "
            << plates.cut_bonds << " bonds, " << plates.cut_angles << " angles, "
            << plates.cut_dihedrals << " dihedrals, " << plates.cut_with_free_members
            << " of them with a free member\n";
  EXPECT_FALSE(net.engine->box().periodic()[1]);
  EXPECT_TRUE(net.engine->box().periodic()[0] && net.engine->box().periodic()[2]);
  EXPECT_GT(plates.bottom_ids.size(), 10u);
  EXPECT_GT(plates.top_ids.size(), 10u);
  // The plates' mean heights lie about 2.5 % of L inside each face.
  EXPECT_NEAR(plates.gap, 0.95 * net.L, 0.03 * net.L);
  rheology::OscillationProtocol protocol; // gamma0 = 2 %, 1 ramp cycle, 2 discarded
  protocol.cycles  = 4;
  protocol.plates  = &plates;
  const double f   = 0.1;
  const auto   low = rheology::run_frequency(*net.engine, f, protocol);
  std::cout << "plates, network f = " << f << ": G' = " << low.modulus.storage << " +- "
            << low.modulus.storage_stderr << ", G'' = " << low.modulus.loss << " +- "
            << low.modulus.loss_stderr << ", T = " << low.temperature << " after " << low.steps
            << " steps\n";
  // The imposed strain is what the fit assumes: gamma0 sin(2 pi f t) between the plates (the
  // piecewise-linear path deviates by at most gamma0 (2 pi / 200)^2 / 8 = 2.5e-6).
  ASSERT_FALSE(low.time.empty());
  for (std::size_t k = 0; k < low.time.size(); k += 97)
    EXPECT_NEAR(low.strain[k], 0.02 * std::sin(2 * M_PI * f * low.time[k]), 1e-5);
  EXPECT_GT(low.modulus.storage, 3 * low.modulus.storage_stderr);
  EXPECT_GT(low.modulus.storage, low.modulus.loss);
}

TEST(RheologyPipeline, DpdFluidBetweenPlatesIsViscous)
{
  // The plates on a DPD fluid (a = 25, gamma = 4.5, rho = 3, kBT = 1, rc = 1; eta = 0.85, Backer
  // et al. 2005): G'' = 2 pi f eta and G' = 0 in the quasi-static limit. Geometry: 5 x 4 x 5,
  // plates 1.0 thick (a quarter of the height each: a plate thinner than the cutoff lets the fluid
  // slip; with 0.5-thick plates G'' came out 12-13 % low), H = 2.99. The plates are porous to the
  // fluid (frozen fluid particles): a confining force of 100 on the dynamic particles inside the
  // plates keeps the fluid in the gap. The plate force carries the fluid's inertia: the exact
  // oscillatory Couette solution is G* = i omega eta kH coth(kH), k = sqrt(i omega / nu),
  // G' = -omega eta r / 3 and G'' = omega eta (1 + r^2 / 45) to leading order in
  // r = omega H^2 / nu; f = 0.0015 gives r = 0.30, so G' = -0.1 of G''. A Newtonian fluid is
  // linear at any strain, so gamma0 sets the strain-rate amplitude to 0.25 (the Lees-Edwards
  // validation measured eta at 0.2 and 0.3) and the stress far above the plate-force noise.
  SingleThread one_thread;
  SpeciesTable species;
  species.add("fluid", 1.0);
  ParticleSystem system(species);
  const double   Lx = 5, Ly = 4, rho = 3;
  fill_block(system, 0, Eigen::Vector3d::Zero(), Eigen::Vector3d(Lx, Ly, Lx), rho, 1.0, 5);
  Engine::Parameters ep;
  ep.time_step = 0.02;
  ep.seed      = 5;
  Engine engine(system, Box({{Lx, Ly, Lx}}, {{true, true, true}}), ep);
  engine.add_force_term(
      std::make_unique<PairDpd>(1.0, 1, std::vector<DpdCoefficients>{{25.0, 4.5, 1.0}}));
  engine.setup();
  for (int s = 0; s < 200; ++s)
    engine.step();
  const auto plates = rheology::make_shear_plates(engine, 1.0 / Ly, 100.0);
  for (int s = 0; s < 200; ++s)
    engine.step();
  const double                  f = 0.0015, omega = 2 * M_PI * f;
  rheology::OscillationProtocol protocol;
  protocol.strain_amplitude      = 0.25 / omega;
  protocol.cycles                = 6;
  protocol.discard_cycles        = 2;
  protocol.plates                = &plates;
  const auto                 r   = rheology::run_frequency(engine, f, protocol);
  const double               eta = 0.85, nu = eta / rho, H = plates.gap;
  const std::complex<double> k = std::sqrt(std::complex<double>(0, omega / nu));
  const std::complex<double> couette =
      std::complex<double>(0, omega * eta) * k * H / std::tanh(k * H);
  const double expected = omega * eta;
  std::cout << "fluid between plates: " << plates.bottom_ids.size() << " + "
            << plates.top_ids.size() << " particles, H = " << H << ", f = " << f
            << ", omega H^2 / nu = " << omega * H * H / nu << ": G' = " << r.modulus.storage
            << " +- " << r.modulus.storage_stderr << ", G'' = " << r.modulus.loss << " +- "
            << r.modulus.loss_stderr << " (2 pi f eta = " << expected
            << "; Couette G' = " << couette.real() << ", G'' = " << couette.imag()
            << "), G''/(2 pi f eta) = " << r.modulus.loss / expected << ", T = " << r.temperature
            << '\n';
  // 15 %: the fit's standard error is 3.6 % here; where the plate's no-slip plane lies relative
  // to its mean height is not set by the construction (1.0-thick plates measured -5 %, 0.5-thick
  // ones -12 %: the fluid slips at a thin frozen plate); eta = 0.85 vs this engine's
  // Lees-Edwards 0.845-0.871 (docs/validation.md): 2.5 %.
  EXPECT_NEAR(r.modulus.loss, expected, 0.15 * expected);
  // G' about 0: the Couette inertia G' = -0.1 G'' within 4 standard errors, and small.
  EXPECT_NEAR(r.modulus.storage, couette.real(), 4 * r.modulus.storage_stderr);
  EXPECT_LT(std::abs(r.modulus.storage), 0.2 * r.modulus.loss);
}
