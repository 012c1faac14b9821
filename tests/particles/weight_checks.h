#pragma once
// The checks every weighted bonded term passes (particles/core/weight_field.h), written once for
// the membrane and the cytoskeleton tests: a uniform weight c scales forces, energy and virial by
// c; a non-uniform field keeps F = -grad U; weight 1 is bit-identical to no weights; weights follow
// their tuples through a reorder of the particles.
//
// A Rig is any type with: `system`, `box`, `std::unique_ptr<ForceTerm> make()` (built on the
// reference state), `void weigh(ForceTerm &, const WeightField &)` (the term's set_weight_field
// on the current state) and `void deform()`.

#include "membrane/membrane_fixture.h"

#include "particles/core/weight_field.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>
#include <vector>

namespace cellmech::particles::testing
{
  /// Fixed-point rounding of the force buffer: 2^-32 per addition, and a particle of these small
  /// meshes and networks takes at most a few dozen additions a term.
  constexpr double fixed_point_slack = 64.0 / 4294967296.0;

  /// Forces of an evaluation by particle id (3 per id).
  inline std::vector<double>
  forces_by_id(const ParticleSystem &s, const Evaluation &e)
  {
    std::vector<double> f(e.f.size());
    for (std::size_t i = 0; i < s.size(); ++i)
      for (int d = 0; d < 3; ++d)
        f[3 * s.id[i] + d] = e.f[3 * i + d];
    return f;
  }

  inline double
  max_abs(const std::vector<double> &v)
  {
    double m = 0;
    for (const double x : v)
      m = std::max(m, std::abs(x));
    return m;
  }

  /// |got - scale * want| within 1e-12 relative (fixed-point slack on forces).
  inline void
  expect_scaled(const Evaluation  &got,
                const Evaluation  &want,
                double             c_conservative,
                double             c_dissipative,
                double             c_random,
                const std::string &name)
  {
    const double fmax = max_abs(want.f);
    // The forces of one kind only (c_conservative for conservative terms; the viscous bonds are
    // checked with one of their two parts switched off).
    const double c = c_conservative != 0  ? c_conservative
                     : c_dissipative != 0 ? c_dissipative
                                          : c_random;
    for (std::size_t k = 0; k < want.f.size(); ++k)
      ASSERT_NEAR(got.f[k], c * want.f[k], 1e-12 * c * fmax + fixed_point_slack)
          << name << ", force component " << k;
    EXPECT_NEAR(got.energy, c_conservative * want.energy, 1e-12 * std::abs(want.energy)) << name;
    for (int k = 0; k < 6; ++k)
      {
        EXPECT_NEAR(got.tally.conservative[k],
                    c_conservative * want.tally.conservative[k],
                    1e-12 * std::abs(want.tally.conservative[k]) + 1e-300)
            << name << ", conservative virial " << k;
        EXPECT_NEAR(got.tally.dissipative[k],
                    c_dissipative * want.tally.dissipative[k],
                    1e-12 * std::abs(want.tally.dissipative[k]) + 1e-300)
            << name << ", dissipative virial " << k;
        EXPECT_NEAR(got.tally.random[k],
                    c_random * want.tally.random[k],
                    1e-12 * std::abs(want.tally.random[k]) + 1e-300)
            << name << ", random virial " << k;
      }
  }

  /// (a) A uniform weight c: forces, energy and virial c times those without weights (the
  /// dissipative part times c_dissipative, the random part times c_random).
  template <typename Rig>
  void
  check_uniform_weight(const std::string &name,
                       double             c,
                       double             c_dissipative = 0,
                       double             c_random      = 0,
                       bool               conservative  = true)
  {
    Rig  rig;
    auto term = rig.make();
    rig.deform();
    const Evaluation plain = evaluate(*term, rig.system, rig.box, 0.01, 3, 7);
    rig.weigh(*term, [c](const Eigen::Vector3d &) { return c; });
    const Evaluation weighted = evaluate(*term, rig.system, rig.box, 0.01, 3, 7);
    EXPECT_GT(max_abs(plain.f), 1e-6) << name << ": no forces to compare";
    expect_scaled(weighted, plain, conservative ? c : 0, c_dissipative, c_random, name);
  }

  /// A weight field linear in x across the particles' extent, from 0.1 to 0.9.
  inline WeightField
  linear_in_x(const ParticleSystem &s)
  {
    const auto [lo, hi] = std::minmax_element(s.x.begin(), s.x.end());
    const double x0 = *lo, span = *hi - *lo;
    return [x0, span](const Eigen::Vector3d &x) {
      return std::clamp(0.1 + 0.8 * (x[0] - x0) / span, 0.0, 1.0);
    };
  }

  /// (e) Force blending (Blending::force): each member of a tuple feels the tuple's force times
  /// w at its own reference position, so each particle's total force is the unweighted one times
  /// its weight, with a field that varies across the particles. `Rig::weigh_members(term, w)`
  /// sets the field with force blending.
  template <typename Rig>
  void
  check_force_blending(const std::string &name)
  {
    Rig                 rig;
    auto                plain   = rig.make();
    auto                blended = rig.make();
    const WeightField   field   = linear_in_x(rig.system);
    std::vector<double> w(rig.system.size());
    for (std::size_t i = 0; i < rig.system.size(); ++i)
      w[rig.system.id[i]] =
          field(Eigen::Vector3d(rig.system.x[i], rig.system.y[i], rig.system.z[i]));
    rig.weigh_members(*blended, field);
    rig.deform();
    const auto f0    = forces_by_id(rig.system, evaluate(*plain, rig.system, rig.box));
    const auto f1    = forces_by_id(rig.system, evaluate(*blended, rig.system, rig.box));
    double     worst = 0;
    for (std::size_t k = 0; k < f0.size(); ++k)
      worst = std::max(worst, std::abs(f1[k] - w[k / 3] * f0[k]) - 1e-12 * std::abs(f0[k]));
    std::cout << name << " (force blending, linear in x): largest |f_i - w_i f_i^unweighted| "
              << worst << " beyond the 1e-12 relative allowance\n";
    EXPECT_GT(max_abs(f0), 1e-6) << name;
    EXPECT_LE(worst, fixed_point_slack) << name;
  }

  /// (b) F = -grad U by central differences with a non-uniform field set on the reference state.
  template <typename Rig>
  void
  check_weighted_gradient(const std::string &name, double tolerance = 1e-6)
  {
    Rig  rig;
    auto term = rig.make();
    rig.weigh(*term, linear_in_x(rig.system));
    rig.deform();
    const Evaluation e0    = evaluate(*term, rig.system, rig.box);
    const auto       check = check_gradient(*term, rig.system, rig.box, e0);
    const double     error = check.error;
    const double     norm  = check.norm2;
    std::cout << name << " (weighted, linear in x): |F| " << std::sqrt(norm)
              << ", relative |F - F_fd| / |F_fd| = " << error << "\n";
    EXPECT_GT(norm, 1e-6) << name;
    EXPECT_LE(error, tolerance) << name;
  }

  /// (c) Weight 1 everywhere: the very bits of no weights.
  template <typename Rig>
  void
  check_weight_one_is_identity(const std::string &name)
  {
    Rig  rig;
    auto term = rig.make();
    rig.deform();
    const Evaluation plain = evaluate(*term, rig.system, rig.box, 0.01, 3, 7);
    rig.weigh(*term, [](const Eigen::Vector3d &) { return 1.0; });
    const Evaluation one = evaluate(*term, rig.system, rig.box, 0.01, 3, 7);
    EXPECT_TRUE(one.f == plain.f) << name;
    EXPECT_EQ(one.energy, plain.energy) << name;
    EXPECT_TRUE(one.tally.conservative == plain.tally.conservative) << name;
    EXPECT_TRUE(one.tally.dissipative == plain.tally.dissipative) << name;
    EXPECT_TRUE(one.tally.random == plain.tally.random) << name;
  }

  /// (d) Compute, reorder the particles, compute again: the same forces by id, to the bit.
  template <typename Rig>
  void
  check_weights_survive_reorder(const std::string &name)
  {
    Rig  rig;
    auto term = rig.make();
    rig.weigh(*term, linear_in_x(rig.system));
    rig.deform();
    const Evaluation           before = evaluate(*term, rig.system, rig.box, 0.01, 3, 7);
    const auto                 f0     = forces_by_id(rig.system, before);
    std::vector<std::uint32_t> new_to_old(rig.system.size());
    std::iota(new_to_old.begin(), new_to_old.end(), 0u);
    std::shuffle(new_to_old.begin(), new_to_old.end(), std::mt19937(11));
    rig.system.permute(new_to_old);
    term->on_reorder(rig.system);
    const Evaluation after = evaluate(*term, rig.system, rig.box, 0.01, 3, 7);
    EXPECT_TRUE(forces_by_id(rig.system, after) == f0) << name;
    EXPECT_EQ(after.energy, before.energy) << name;
    EXPECT_GT(max_abs(f0), 1e-6) << name;
  }
} // namespace cellmech::particles::testing
