#include "cases/analysis/shell_indentation.h"

#include <cmath>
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
    double      sx = 0, sy = 0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < depth.size(); ++k)
      if (depth[k] >= depth_min && depth[k] <= depth_max)
        {
          sx += depth[k];
          sy += force[k];
          ++n;
        }
    if (n < 3)
      throw std::invalid_argument("fit_linear_stiffness: fewer than three samples in the window");
    const double mx = sx / static_cast<double>(n), my = sy / static_cast<double>(n);
    double       sxx = 0, sxy = 0;
    for (std::size_t k = 0; k < depth.size(); ++k)
      if (depth[k] >= depth_min && depth[k] <= depth_max)
        {
          sxx += (depth[k] - mx) * (depth[k] - mx);
          sxy += (depth[k] - mx) * (force[k] - my);
        }
    if (!(sxx > 0))
      throw std::invalid_argument("fit_linear_stiffness: all samples in the window at one depth");
    LinearStiffnessFit fit;
    fit.stiffness   = sxy / sxx;
    fit.intercept   = my - fit.stiffness * mx;
    fit.points_used = n;
    double ssr      = 0;
    for (std::size_t k = 0; k < depth.size(); ++k)
      if (depth[k] >= depth_min && depth[k] <= depth_max)
        {
          const double r = force[k] - (fit.intercept + fit.stiffness * depth[k]);
          ssr += r * r;
        }
    fit.stiffness_stderr = std::sqrt(ssr / static_cast<double>(n - 2) / sxx);
    return fit;
  }
} // namespace cellmech::analysis
