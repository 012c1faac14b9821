// PairDpd with particle weights (set_particle_weights): pair weight w_ij = (w_i + w_j) / 2, a and
// gamma times w_ij, sigma times sqrt(w_ij). On every SIMD target this build and CPU have (the
// scalar one included; CELLMECH_SIMD_TARGET=scalar runs the whole binary there too): a uniform
// weight equals the coefficient table scaled by it, bit for bit; weight 1 is bit-identical to no
// weights; pairs of weight 0 exert exactly no force; the conservative force against a
// double-precision sum; every target bit-identical to the scalar one. Under force blending the
// conservative part on each particle is weighed by its own weight instead.

#include "../fluid_fixture.h"

#include "particles/core/simd_target.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

using namespace cellmech::particles;
using cellmech::particles::testing::by_id;

namespace
{
  /// Fixed-point forces (x, y, z rows by id) and the tally (energy, then conservative,
  /// dissipative, random virial) of the set-up's force computation.
  struct Result
  {
    std::vector<std::int64_t> f;
    std::vector<double>       tally;
    std::vector<double>       x; ///< positions by id, 3 per particle

    bool
    operator==(const Result &o) const
    {
      return f == o.f && tally == o.tally;
    }
  };

  using WeightOf = std::function<double(const Eigen::Vector3d &)>;

  /// A fluid of one or two species (the uniform and the pair-table kernel), its pair table times
  /// `table_scale` (a and gamma), and particle weights from `weight_of` at the initial positions
  /// (none if empty; a vector of all ones if `explicit_ones`).
  Result
  compute(const std::string &target,
          bool               two_species,
          double             table_scale,
          const WeightOf    &weight_of,
          double             kBT      = 1.0,
          double             gamma    = 4.5,
          Blending           blending = Blending::energy)
  {
    const ScopedSimdTarget on(target);
    SpeciesTable           species;
    species.add("a", 1.0);
    species.add("b", 1.0);
    ParticleSystem system(species);
    fill_block(system, 0, Eigen::Vector3d::Zero(), Eigen::Vector3d(6, 3, 6), 3.0, 1.0, 31);
    fill_block(system,
               two_species ? 1 : 0,
               Eigen::Vector3d(0, 3, 0),
               Eigen::Vector3d(6, 6, 6),
               3.0,
               1.0,
               32);
    Box                box({{6, 6, 6}}, {{true, true, true}});
    Engine::Parameters p;
    p.time_step = 0.01;
    p.seed      = 6;
    Engine     engine(system, box, p);
    const auto scaled = [&](double a, double g, double rc) {
      return DpdCoefficients{a * table_scale, g * table_scale, rc};
    };
    const DpdCoefficients aa = scaled(25.0, gamma, 1.0), ab = scaled(40.0, gamma, 0.9),
                          bb = scaled(30.0, 2 * gamma, 1.1);
    auto term = std::make_unique<PairDpd>(kBT, 2, std::vector<DpdCoefficients>{aa, ab, ab, bb});
    if (weight_of)
      {
        std::vector<double> w(system.size());
        for (std::size_t i = 0; i < system.size(); ++i)
          w[system.id[i]] = weight_of({system.x[i], system.y[i], system.z[i]});
        term->set_particle_weights(w, blending);
      }
    engine.add_force_term(std::move(term));
    engine.setup(); // reorders the particles by cell: the weights must follow their ids
    Result r;
    for (const auto *row : {&system.force.fx, &system.force.fy, &system.force.fz})
      {
        const auto by = by_id(system, *row);
        r.f.insert(r.f.end(), by.begin(), by.end());
      }
    Observables obs;
    engine.observe_now(obs);
    r.tally = {obs.total.potential.energy};
    for (const auto *part : {&obs.total.potential.conservative,
                             &obs.total.potential.dissipative,
                             &obs.total.potential.random})
      r.tally.insert(r.tally.end(), part->begin(), part->end());
    const auto x = by_id(system, system.x), y = by_id(system, system.y),
               z = by_id(system, system.z);
    for (std::size_t k = 0; k < x.size(); ++k)
      r.x.insert(r.x.end(), {x[k], y[k], z[k]});
    return r;
  }

  WeightOf
  uniform(double c)
  {
    return [c](const Eigen::Vector3d &) { return c; };
  }

  /// Weight 0 in the slab 1 < x < 4, 1 elsewhere.
  double
  slab(const Eigen::Vector3d &x)
  {
    return x[0] > 1 && x[0] < 4 ? 0.0 : 1.0;
  }
} // namespace

TEST(PairDpdWeights, UniformWeightEqualsTheScaledTableOnEveryTarget)
{
  // c = 1/4: a c, gamma c and sigma sqrt(c) = sigma / 2 are exact in float, as are the table's
  // own sqrt(2 gamma c kBT) = sqrt(2 gamma kBT) / 2 and a rc c / 2: the weighted kernel must give
  // the very bits of the unweighted kernel on the scaled table, forces and tallies.
  for (const bool two_species : {false, true})
    for (const auto &target : available_simd_targets())
      {
        const Result weighted = compute(target, two_species, 1.0, uniform(0.25));
        const Result scaled   = compute(target, two_species, 0.25, {});
        EXPECT_TRUE(weighted == scaled) << target << ", two species " << two_species;
      }
}

TEST(PairDpdWeights, UniformWeightScalesConservativeAndDissipativeParts)
{
  // Without noise (kBT = 0) the whole force is c times the unweighted one (to the fixed-point
  // rounding of each pair, 2^-32 a component), the energy and the virial c times theirs (float
  // pair maths: 1e-6).
  for (const bool two_species : {false, true})
    {
      const double c     = 0.3;
      const Result plain = compute(simd_target(), two_species, 1.0, {}, 0.0);
      const Result w     = compute(simd_target(), two_species, 1.0, uniform(c), 0.0);
      double       fmax  = 0;
      for (const auto f : plain.f)
        fmax = std::max(fmax, std::abs(static_cast<double>(f)));
      for (std::size_t k = 0; k < plain.f.size(); ++k)
        ASSERT_NEAR(static_cast<double>(w.f[k]), c * static_cast<double>(plain.f[k]), 1e-6 * fmax)
            << k;
      for (std::size_t k = 0; k < plain.tally.size(); ++k)
        EXPECT_NEAR(w.tally[k], c * plain.tally[k], 1e-6 * std::abs(plain.tally[k]) + 1e-12)
            << "tally entry " << k;
    }
}

TEST(PairDpdWeights, WeightOneIsBitIdenticalToNoWeights)
{
  for (const bool two_species : {false, true})
    for (const auto &target : available_simd_targets())
      EXPECT_TRUE(compute(target, two_species, 1.0, uniform(1.0)) ==
                  compute(target, two_species, 1.0, {}))
          << target << ", two species " << two_species;
}

TEST(PairDpdWeights, PairsOfWeightZeroExertExactlyNoForceOnEveryTarget)
{
  for (const bool two_species : {false, true})
    {
      const Result reference = compute("scalar", two_species, 1.0, slab);
      for (const auto &target : available_simd_targets())
        {
          // Every weight 0: no force, energy or virial at all.
          const Result none = compute(target, two_species, 1.0, uniform(0.0));
          for (const auto f : none.f)
            ASSERT_EQ(f, 0) << target;
          for (const auto t : none.tally)
            ASSERT_EQ(t, 0.0) << target;
          // Weight 0 in a slab: a particle whose neighbours (within the largest cutoff, 1.1) all
          // lie in the slab has only pairs of weight 0, hence exactly zero force.
          const Result r = compute(target, two_species, 1.0, slab);
          EXPECT_TRUE(r == reference) << target << " differs from scalar";
          const std::size_t n     = r.x.size() / 3;
          std::size_t       inner = 0;
          for (std::size_t i = 0; i < n; ++i)
            if (r.x[3 * i] > 1 + 1.1 && r.x[3 * i] < 4 - 1.1)
              {
                ++inner;
                for (int d = 0; d < 3; ++d)
                  EXPECT_EQ(r.f[d * n + i], 0) << target << ", particle " << i;
              }
          EXPECT_GT(inner, 10u);
        }
    }
}

namespace
{
  /// gamma = 0, kBT = 0: F_i = sum_j w a (1 - r/rc) r^ with w = w_ij (energy blending) or w_i
  /// (force blending), non-uniform weights, summed in double over all pairs by the minimum image
  /// (one species: a = 25, rc = 1); the relative error of the kernel's forces.
  double
  conservative_force_error(const Blending blending)
  {
    const auto weight = [](const Eigen::Vector3d &x) {
      return 0.5 + 0.5 * std::sin(x[0] + 2 * x[2]);
    };
    const Result        r = compute(simd_target(), false, 1.0, weight, 0.0, 0.0, blending);
    const std::size_t   n = r.x.size() / 3;
    std::vector<double> w(n);
    for (std::size_t i = 0; i < n; ++i)
      w[i] = weight({r.x[3 * i], r.x[3 * i + 1], r.x[3 * i + 2]});
    const Box box({{6, 6, 6}}, {{true, true, true}});
    double    diff = 0, norm = 0;
    for (std::size_t i = 0; i < n; ++i)
      {
        double f[3] = {0, 0, 0};
        for (std::size_t j = 0; j < n; ++j)
          {
            if (j == i)
              continue;
            double dx = r.x[3 * i] - r.x[3 * j], dy = r.x[3 * i + 1] - r.x[3 * j + 1],
                   dz = r.x[3 * i + 2] - r.x[3 * j + 2], dv = 0;
            box.minimum_image(dx, dy, dz, dv, 0);
            const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
            if (!(d < 1.0) || d == 0)
              continue;
            const double w_pair = blending == Blending::force ? w[i] : 0.5 * (w[i] + w[j]);
            const double mag    = w_pair * 25.0 * (1 - d) / d;
            f[0] += mag * dx, f[1] += mag * dy, f[2] += mag * dz;
          }
        for (int d = 0; d < 3; ++d)
          {
            const double got = static_cast<double>(r.f[d * n + i]) * force_fixed_point_inv_scale;
            diff += (got - f[d]) * (got - f[d]);
            norm += f[d] * f[d];
          }
      }
    return std::sqrt(diff / norm);
  }
} // namespace

// With the noise and the friction on: every target gives the scalar target's bits, and a uniform
// weight gives the energy blending's bits (w_i = w_ij), so the dissipative and random parts are
// the pair's as before.
TEST(PairDpdWeights, ForceBlendingIsBitIdenticalOnEveryTargetAndPairwiseInTheThermostat)
{
  const auto weight = [](const Eigen::Vector3d &x) {
    return 0.5 + 0.5 * std::sin(x[0] + 2 * x[2]);
  };
  for (const bool two_species : {false, true})
    {
      const Result reference =
          compute("scalar", two_species, 1.0, weight, 1.0, 4.5, Blending::force);
      const Result energy = compute("scalar", two_species, 1.0, weight, 1.0, 4.5);
      EXPECT_FALSE(reference == energy) << "two species " << two_species;
      for (const auto &target : available_simd_targets())
        {
          EXPECT_TRUE(compute(target, two_species, 1.0, weight, 1.0, 4.5, Blending::force) ==
                      reference)
              << target << ", two species " << two_species;
          EXPECT_TRUE(compute(target, two_species, 1.0, uniform(0.25), 1.0, 4.5, Blending::force) ==
                      compute(target, two_species, 1.0, uniform(0.25), 1.0, 4.5))
              << target << ", two species " << two_species;
        }
    }
}

// gamma = 0, kBT = 0, non-uniform weights: the conservative force by pair (energy blending) and
// by member (force blending, PairDpd::set_particle_weights(w, Blending::force)) against the
// double-precision sum.
TEST(PairDpdWeights, WeightedConservativeForceMatchesDoublePrecisionSum)
{
  for (const Blending blending : {Blending::energy, Blending::force})
    {
      const double error = conservative_force_error(blending);
      std::cout << (blending == Blending::force ? "force" : "energy")
                << " blending, weighted conservative force: relative error against double " << error
                << " (SIMD target " << simd_target() << ")\n";
      EXPECT_LE(error, 1e-5);
    }
}

TEST(PairDpdWeights, WeightsOutsideZeroOneAreRefused)
{
  PairDpd term(1.0, 1, std::vector<DpdCoefficients>{{25.0, 4.5, 1.0}});
  EXPECT_THROW(term.set_particle_weights({0.5, 1.5}), std::invalid_argument);
  EXPECT_THROW(term.set_particle_weights({-0.1}), std::invalid_argument);
  EXPECT_THROW(term.set_particle_weights({std::nan("")}), std::invalid_argument);
  term.set_particle_weights({0.0, 1.0});
  EXPECT_EQ(term.particle_weights().size(), 2u);
}
