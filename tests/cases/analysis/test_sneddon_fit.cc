#include "cases/analysis/sneddon_fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <stdexcept>

using namespace cellmech::analysis;

namespace
{
  const double alpha = 18.0 * M_PI / 180.0, nu = 0.5;

  /// A probe moving at constant speed: travel 0..2 um, contact at 0.3 um, E in kPa (nN/um^2).
  struct Curve
  {
    std::vector<double> travel, depth, force;
  };
  Curve
  cone_curve(const double E, const double contact, const double noise_sigma, const unsigned seed)
  {
    std::mt19937                     rng(seed);
    std::normal_distribution<double> noise(0.0, noise_sigma);
    Curve                            c;
    for (int k = 0; k <= 400; ++k)
      {
        const double t = 0.005 * k;
        const double d = std::max(0.0, t - contact);
        c.travel.push_back(t);
        c.depth.push_back(d);
        c.force.push_back(sneddon_cone_force(d, E, alpha, nu) + (noise_sigma > 0 ? noise(rng) : 0));
      }
    return c;
  }
} // namespace

TEST(SneddonFit, ExactConeDataGiveTheModulus)
{
  const double E   = 17.96;
  const Curve  c   = cone_curve(E, 0.3, 0.0, 1);
  const auto   fit = fit_sneddon_cone(c.depth, c.force, alpha, nu, 0.4, 0.8);
  EXPECT_NEAR(fit.young_modulus, E, 1e-3 * E);
  EXPECT_NEAR(fit.young_modulus_two_point, E, 1e-3 * E);
  std::cout << "[ measured ] exact cone data: relative error of E, least squares "
            << fit.young_modulus / E - 1 << ", two-point " << fit.young_modulus_two_point / E - 1
            << " (" << fit.points_used << " points)\n";
  EXPECT_LT(fit.residual_rms, 1e-12);
  EXPECT_LT(fit.young_modulus_stderr, 1e-10);
  // Samples at 0.400, 0.405, ..., 0.800 (depths a hair off the grid may fall either side).
  EXPECT_NEAR(static_cast<double>(fit.points_used), 81.0, 1.0);
  EXPECT_EQ(fit.depth_min, 0.4);
  EXPECT_EQ(fit.depth_max, 0.8);
}

TEST(SneddonFit, UnsortedInputGivesTheSameFit)
{
  Curve c = cone_curve(5.0, 0.0, 0.0, 1);
  std::reverse(c.depth.begin(), c.depth.end());
  std::reverse(c.force.begin(), c.force.end());
  const auto fit = fit_sneddon_cone(c.depth, c.force, alpha, nu, 0.4, 0.8);
  EXPECT_NEAR(fit.young_modulus, 5.0, 1e-9);
  EXPECT_NEAR(fit.young_modulus_two_point, 5.0, 1e-9);
}

TEST(SneddonFit, TwoPointEstimateIgnoresAMisplacedContactPoint)
{
  // The contact point put 0.05 um too early: every depth is 0.05 um too large. The two-point
  // estimate (slope of sqrt F) is unaffected; the fit through the origin is biased low.
  const Curve         c = cone_curve(10.0, 0.3, 0.0, 1);
  std::vector<double> shifted;
  for (const double t : c.travel)
    shifted.push_back(t - 0.25);
  const auto fit = fit_sneddon_cone(shifted, c.force, alpha, nu, 0.4, 0.8);
  EXPECT_NEAR(fit.young_modulus_two_point, 10.0, 1e-9);
  EXPECT_LT(fit.young_modulus, 9.0);
}

TEST(SneddonFit, NoisyDataWithinTheStatedError)
{
  // Noise 0.05 nN on forces of 0.3-1.2 nN in the window. The estimate lies within 3 stated
  // standard errors, and over many realisations the spread of the estimates matches the stated
  // error (the error is neither optimistic nor pessimistic by more than 20 %).
  const double E = 17.96, sigma = 0.05;
  double       sum = 0, sum2 = 0, stated = 0, two_sum = 0, two_sum2 = 0;
  const int    realisations = 300;
  for (int r = 0; r < realisations; ++r)
    {
      const Curve c   = cone_curve(E, 0.3, sigma, 100 + r);
      const auto  fit = fit_sneddon_cone(c.depth, c.force, alpha, nu, 0.4, 0.8);
      if (r == 0)
        {
          EXPECT_NEAR(fit.young_modulus, E, 3 * fit.young_modulus_stderr);
          EXPECT_NEAR(fit.residual_rms, sigma, 0.3 * sigma);
          EXPECT_GT(fit.young_modulus_stderr, 0.0);
        }
      sum += fit.young_modulus;
      sum2 += fit.young_modulus * fit.young_modulus;
      stated += fit.young_modulus_stderr / realisations;
      two_sum += fit.young_modulus_two_point;
      two_sum2 += fit.young_modulus_two_point * fit.young_modulus_two_point;
    }
  const double mean   = sum / realisations;
  const double spread = std::sqrt(sum2 / realisations - mean * mean);
  EXPECT_NEAR(mean, E, 4 * spread / std::sqrt(realisations));
  EXPECT_NEAR(spread / stated, 1.0, 0.2);
  const double two_mean = two_sum / realisations;
  std::cout << "[ measured ] noise 0.05 nN, " << realisations << " realisations: least squares E "
            << mean << " kPa, spread " << spread << ", stated error " << stated << " (ratio "
            << spread / stated << "); two-point E " << two_mean << ", spread "
            << std::sqrt(two_sum2 / realisations - two_mean * two_mean) << "\n";
}

TEST(SneddonFit, BadInputIsAnError)
{
  const Curve c = cone_curve(10.0, 0.0, 0.0, 1);
  EXPECT_THROW(fit_sneddon_cone(c.depth, {1.0}, alpha, nu, 0.4, 0.8), std::invalid_argument);
  EXPECT_THROW(fit_sneddon_cone(c.depth, c.force, alpha, nu, 0.8, 0.4), std::invalid_argument);
  EXPECT_THROW(fit_sneddon_cone(c.depth, c.force, 0.0, nu, 0.4, 0.8), std::invalid_argument);
  EXPECT_THROW(fit_sneddon_cone(c.depth, c.force, alpha, 1.0, 0.4, 0.8), std::invalid_argument);
  // The window beyond the data.
  EXPECT_THROW(fit_sneddon_cone(c.depth, c.force, alpha, nu, 5.0, 6.0), std::invalid_argument);
}

TEST(ContactPoint, FirstSustainedExcessOverTheNoise)
{
  Curve c = cone_curve(10.0, 0.3, 0.0, 1);
  // Baseline noise in the fluid and one spike before contact.
  std::mt19937                     rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (double &f : c.force)
    f += noise(rng);
  c.force[20]            = 0.2;
  const double threshold = baseline_noise_threshold(c.force, 15, 5.0);
  EXPECT_GT(threshold, 0.0);
  EXPECT_LT(threshold, 0.1);

  const auto spiky = detect_contact(c.travel, c.force, threshold, 1);
  ASSERT_TRUE(spiky.has_value());
  EXPECT_EQ(spiky->index, 20u);

  const auto contact = detect_contact(c.travel, c.force, threshold, 5);
  ASSERT_TRUE(contact.has_value());
  // F > 0.06 nN needs delta > ~0.09 um for E = 10 kPa: contact found within 0.15 um after 0.3 um.
  EXPECT_GT(contact->travel, 0.3);
  EXPECT_LT(contact->travel, 0.45);
  EXPECT_EQ(c.travel[contact->index], contact->travel);

  EXPECT_FALSE(detect_contact(c.travel, c.force, 1e6, 1).has_value());
  EXPECT_THROW(baseline_noise_threshold(c.force, 1), std::invalid_argument);
}

TEST(ContactPoint, DetectionThenFitRecoversTheModulus)
{
  // Noise-free curve: the contact sample is the first with F > threshold (tiny), so depths are
  // exact to one sample spacing; the two-point estimate does not depend on that offset at all.
  const Curve c       = cone_curve(12.0, 0.3, 0.0, 1);
  const auto  contact = detect_contact(c.travel, c.force, 1e-12, 3);
  ASSERT_TRUE(contact.has_value());
  EXPECT_NEAR(contact->travel, 0.305, 1e-9);
  const IndentationCurve curve = indentation_curve(c.travel, c.force, *contact);
  EXPECT_EQ(curve.depth.size(), c.travel.size() - contact->index);
  EXPECT_EQ(curve.depth.front(), 0.0);
  const auto fit = fit_sneddon_cone(curve.depth, curve.force, alpha, nu, 0.4, 0.8);
  EXPECT_NEAR(fit.young_modulus_two_point, 12.0, 1e-9);
  EXPECT_NEAR(fit.young_modulus, 12.0, 0.03 * 12.0); // depth 0.005 too small: ~ +2 %
}

TEST(SneddonFit, TwoPointIsNotANumberWhenTheForceDoesNotGrow)
{
  // A flat, noisy force (a probe that slips past the cell) has a least-squares E but no
  // two-point one; negative single samples at the window's ends no longer stop the fit.
  std::vector<double> depth, force;
  for (int k = 0; k <= 100; ++k)
    {
      depth.push_back(0.01 * k);
      force.push_back(k % 2 ? 0.05 : -0.03);
    }
  const auto fit = fit_sneddon_cone(depth, force, alpha, nu, 0.4, 0.8);
  EXPECT_TRUE(std::isnan(fit.young_modulus_two_point));
  EXPECT_TRUE(std::isfinite(fit.young_modulus));
}

TEST(SneddonFit, FirstTouchIsWhereTheForceLeavesTheBaseline)
{
  // Exact cone data touching at 0.3: the threshold crossing (force 0.2 nN) is
  // sqrt(0.2 / k) = 0.27 late; the first touch is the first sample past 0.3, and the fit from it
  // gives E exactly, where the fit from the crossing reads it twice as high.
  const double E        = 10.0;
  const Curve  c        = cone_curve(E, 0.3, 0.0, 1);
  const auto   crossing = detect_contact(c.travel, c.force, 0.2, 3);
  ASSERT_TRUE(crossing);
  EXPECT_GT(crossing->travel, 0.5);
  const auto touch = first_touch(c.travel, c.force, *crossing, 0.0);
  EXPECT_NEAR(touch.travel, 0.3, 0.0051);
  EXPECT_GT(c.force[touch.index], 0.0);
  EXPECT_EQ(c.force[touch.index - 1], 0.0);
  const auto from_crossing = indentation_curve(c.travel, c.force, *crossing);
  const auto from_touch    = indentation_curve(c.travel, c.force, touch);
  const auto biased =
      fit_sneddon_cone(from_crossing.depth, from_crossing.force, alpha, nu, 0.4, 0.8);
  const auto fit = fit_sneddon_cone(from_touch.depth, from_touch.force, alpha, nu, 0.4, 0.8);
  EXPECT_NEAR(fit.young_modulus, E, 0.03 * E);
  EXPECT_GT(biased.young_modulus, 1.5 * E);
  std::cout << "[ measured ] threshold crossing " << crossing->travel << ", first touch "
            << touch.travel << " (true 0.3); E from the crossing " << biased.young_modulus
            << ", from the first touch " << fit.young_modulus << " (true " << E << ")\n";
  // Already above the level before the crossing all the way: the first sample.
  EXPECT_EQ(first_touch(c.travel, c.force, *crossing, -1.0).index, 0u);
  // At the level just before the crossing: the crossing itself.
  EXPECT_EQ(first_touch(c.travel, c.force, *crossing, 1e9).index, crossing->index);
}

TEST(SneddonFit, ForceDepthExponentOfAConeAndOfAShell)
{
  const Curve         c = cone_curve(10.0, 0.3, 0.0, 1);
  std::vector<double> linear;
  for (const double d : c.depth)
    linear.push_back(3 * d);
  EXPECT_NEAR(force_depth_exponent(c.depth, c.force, 0.4, 0.8), 2.0, 1e-9);
  EXPECT_NEAR(force_depth_exponent(c.depth, linear, 0.4, 0.8), 1.0, 1e-9);
  EXPECT_TRUE(std::isnan(force_depth_exponent(c.depth, c.force, 3.0, 4.0)));
}
