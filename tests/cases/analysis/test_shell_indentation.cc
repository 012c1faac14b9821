#include "cases/analysis/shell_indentation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

using namespace cellmech::analysis;

TEST(ShellIndentation, ModuliByHand)
{
  // mu 100, K = 2 mu + k_d = 500: Y = 4 * 500 * 100 / 600.
  EXPECT_NEAR(two_dimensional_young_modulus(100, 500), 1000.0 / 3.0, 1e-12);
  // The defaults of the whole-cell scenes: mu0 100, k_d 300, k_bending 65, R 8:
  // kappa = 56.2917, Y = 333.333, k = 8 sqrt(kappa Y) / R = 136.98, halved on a substrate.
  EXPECT_NEAR(membrane_shell_stiffness_on_substrate(100, 300, 65, 8), 68.49066313860385, 1e-10);
  // k scales as 1/R and as sqrt(kappa Y).
  EXPECT_NEAR(
      reissner_point_load_stiffness(4, 9, 2) / reissner_point_load_stiffness(4, 9, 4), 2.0, 1e-14);
  EXPECT_NEAR(reissner_point_load_stiffness(4, 9, 1), 8 * 6.0, 1e-12);
}

TEST(ShellIndentation, ReissnerEqualsTheThickShellForm)
{
  // Reissner's result for an isotropic shell of thickness h and Young's modulus E:
  //   k = 4 E h^2 / (R sqrt(3 (1 - nu^2))),
  // which with kappa = E h^3 / (12 (1 - nu^2)) and Y = E h is 8 sqrt(kappa Y) / R for any nu.
  for (const double nu : {0.0, 0.3, 0.5})
    {
      const double E = 3.7, h = 0.21, R = 5.5;
      const double kappa = E * h * h * h / (12 * (1 - nu * nu));
      const double thick = 4 * E * h * h / (R * std::sqrt(3 * (1 - nu * nu)));
      EXPECT_NEAR(reissner_point_load_stiffness(kappa, E * h, R) / thick, 1.0, 1e-13) << nu;
    }
}

TEST(ShellIndentation, LinearStiffnessFitRecoversALineAndItsError)
{
  std::vector<double> depth, force;
  for (int k = 0; k <= 200; ++k)
    {
      depth.push_back(-0.2 + 0.01 * k);
      force.push_back(137.0 * depth.back() - 11.0);
    }
  const auto exact = fit_linear_stiffness(depth, force, 0.395, 0.805);
  EXPECT_NEAR(exact.stiffness, 137.0, 1e-10);
  EXPECT_NEAR(exact.intercept, -11.0, 1e-10);
  EXPECT_EQ(exact.points_used, 41u);
  EXPECT_LT(exact.stiffness_stderr, 1e-9);

  // With noise the fitted slope lies within a few of its standard errors of the truth.
  std::mt19937                     rng(7);
  std::normal_distribution<double> noise(0.0, 20.0);
  int                              within = 0;
  for (int trial = 0; trial < 200; ++trial)
    {
      std::vector<double> noisy = force;
      for (auto &f : noisy)
        f += noise(rng);
      const auto fit = fit_linear_stiffness(depth, noisy, 0.0, 1.0);
      within += std::abs(fit.stiffness - 137.0) < 2 * fit.stiffness_stderr;
    }
  EXPECT_GT(within, 180); // ~95 % of the trials inside two standard errors
}

TEST(ShellIndentation, BadInputThrows)
{
  EXPECT_THROW(two_dimensional_young_modulus(0, 1), std::invalid_argument);
  EXPECT_THROW(reissner_point_load_stiffness(1, 1, 0), std::invalid_argument);
  EXPECT_THROW(fit_linear_stiffness({0, 1, 2}, {0, 1}, 0, 2), std::invalid_argument);
  EXPECT_THROW(fit_linear_stiffness({0, 1, 2}, {0, 1, 2}, 2, 0), std::invalid_argument);
  EXPECT_THROW(fit_linear_stiffness({0, 1, 2}, {0, 1, 2}, 0.5, 2), std::invalid_argument);
}
