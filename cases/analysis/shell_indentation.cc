#include "cases/analysis/shell_indentation.h"

#include <cmath>
#include <numeric>
#include <stdexcept>

namespace cellmech::analysis
{
  double
  two_dimensional_young_modulus(const double shear_modulus, const double area_modulus)
  {
    if (!(shear_modulus > 0) || !(area_modulus > 0))
      throw std::invalid_argument("two_dimensional_young_modulus: the shear and area moduli must "
                                  "be positive");
    return 4 * area_modulus * shear_modulus / (area_modulus + shear_modulus);
  }

  double
  reissner_point_load_stiffness(const double bending_modulus,
                                const double young_modulus_2d,
                                const double radius)
  {
    if (!(bending_modulus > 0) || !(young_modulus_2d > 0) || !(radius > 0))
      throw std::invalid_argument("reissner_point_load_stiffness: bending modulus, Young's "
                                  "modulus and radius must be positive");
    return 8 * std::sqrt(bending_modulus * young_modulus_2d) / radius;
  }

  double
  membrane_shell_stiffness_on_substrate(const double mu0,
                                        const double kd,
                                        const double k_bending,
                                        const double radius)
  {
    const double young = two_dimensional_young_modulus(mu0, 2 * mu0 + kd);
    const double kappa = 0.5 * std::sqrt(3.0) * k_bending;
    return 0.5 * reissner_point_load_stiffness(kappa, young, radius);
  }

  LinearStiffnessFit
  fit_linear_stiffness(const std::vector<double> &depth,
                       const std::vector<double> &force,
                       const double               depth_min,
                       const double               depth_max)
  {
    if (depth.size() != force.size())
      throw std::invalid_argument("fit_linear_stiffness: depth and force differ in length");
    if (!(depth_max > depth_min))
      throw std::invalid_argument("fit_linear_stiffness: empty or inverted depth window");
    std::vector<double> x, y;
    for (std::size_t k = 0; k < depth.size(); ++k)
      if (depth[k] >= depth_min && depth[k] <= depth_max)
        {
          x.push_back(depth[k]);
          y.push_back(force[k]);
        }
    const std::size_t n = x.size();
    if (n < 3)
      throw std::invalid_argument("fit_linear_stiffness: fewer than three samples in the window");
    const double mean_x = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(n);
    const double mean_y = std::accumulate(y.begin(), y.end(), 0.0) / static_cast<double>(n);
    double       sxx = 0, sxy = 0;
    for (std::size_t k = 0; k < n; ++k)
      {
        sxx += (x[k] - mean_x) * (x[k] - mean_x);
        sxy += (x[k] - mean_x) * (y[k] - mean_y);
      }
    if (!(sxx > 0))
      throw std::invalid_argument("fit_linear_stiffness: all samples in the window at one depth");
    LinearStiffnessFit fit;
    fit.stiffness   = sxy / sxx;
    fit.intercept   = mean_y - fit.stiffness * mean_x;
    fit.points_used = n;
    double ssr      = 0;
    for (std::size_t k = 0; k < n; ++k)
      {
        const double r = y[k] - (fit.intercept + fit.stiffness * x[k]);
        ssr += r * r;
      }
    fit.stiffness_stderr = std::sqrt(ssr / static_cast<double>(n - 2) / sxx);
    return fit;
  }
} // namespace cellmech::analysis
