#include "cases/analysis/sneddon_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace cellmech::analysis
{
  namespace
  {
    /// (2/pi) tan(alpha) / (1 - nu^2): F = E * factor * delta^2.
    double
    cone_factor(const double half_angle_rad, const double poisson_ratio)
    {
      if (!(half_angle_rad > 0 && half_angle_rad < M_PI / 2))
        throw std::invalid_argument(
            "fit_sneddon_cone: the half-angle must lie in (0, pi/2) rad, got " +
            std::to_string(half_angle_rad));
      if (!(poisson_ratio > -1 && poisson_ratio < 1))
        throw std::invalid_argument(
            "fit_sneddon_cone: the Poisson ratio must lie in (-1, 1), got " +
            std::to_string(poisson_ratio));
      return 2.0 / M_PI * std::tan(half_angle_rad) / (1.0 - poisson_ratio * poisson_ratio);
    }
  } // namespace


  double
  sneddon_cone_force(const double depth,
                     const double young_modulus,
                     const double half_angle_rad,
                     const double poisson_ratio)
  {
    return young_modulus * cone_factor(half_angle_rad, poisson_ratio) * depth * depth;
  }


  SneddonFit
  fit_sneddon_cone(const std::vector<double> &depth,
                   const std::vector<double> &force,
                   const double               half_angle_rad,
                   const double               poisson_ratio,
                   const double               depth_min,
                   const double               depth_max)
  {
    if (depth.size() != force.size())
      throw std::invalid_argument("fit_sneddon_cone: depth and force differ in length");
    if (!(depth_min >= 0 && depth_max > depth_min))
      throw std::invalid_argument("fit_sneddon_cone: the depth window needs 0 <= min < max, got [" +
                                  std::to_string(depth_min) + ", " + std::to_string(depth_max) +
                                  "]");
    const double c = cone_factor(half_angle_rad, poisson_ratio);

    SneddonFit fit;
    fit.depth_min = depth_min;
    fit.depth_max = depth_max;

    // Least squares through the origin: F_k = E x_k with x_k = c delta_k^2.
    double      sxx = 0, sxy = 0;
    std::size_t n = 0;
    // The two-point samples, whatever the order of the input.
    std::size_t first = depth.size(), last = depth.size();
    for (std::size_t k = 0; k < depth.size(); ++k)
      {
        const double d = depth[k];
        if (!std::isfinite(d) || !std::isfinite(force[k]))
          throw std::invalid_argument("fit_sneddon_cone: sample " + std::to_string(k) +
                                      " is not finite");
        if (d < depth_min || d > depth_max)
          continue;
        const double x = c * d * d;
        sxx += x * x;
        sxy += x * force[k];
        ++n;
        if (first == depth.size() || d < depth[first])
          first = k;
        if (last == depth.size() || d > depth[last])
          last = k;
      }
    if (n < 2 || !(depth[last] > depth[first]))
      throw std::invalid_argument("fit_sneddon_cone: " + std::to_string(n) +
                                  " samples at distinct depths in the window [" +
                                  std::to_string(depth_min) + ", " + std::to_string(depth_max) +
                                  "], at least two are needed");

    fit.points_used   = n;
    fit.young_modulus = sxy / sxx;
    double ssr        = 0;
    for (std::size_t k = 0; k < depth.size(); ++k)
      if (depth[k] >= depth_min && depth[k] <= depth_max)
        {
          const double r = force[k] - fit.young_modulus * c * depth[k] * depth[k];
          ssr += r * r;
        }
    fit.residual_rms = std::sqrt(ssr / static_cast<double>(n));
    // One unknown: var(E) = sigma^2 / sum x^2 with sigma^2 = SSR / (n - 1).
    fit.young_modulus_stderr = std::sqrt(ssr / static_cast<double>(n - 1) / sxx);

    // Two-point: the slope of sqrt F between the window's ends. Each end is the mean over the
    // samples in its outer fifth of the window (depth and signed root sign(F) sqrt|F|), so one
    // noisy sample does not decide it; for noise-free data sqrt F is linear in depth and the
    // means stay on that line, so the estimate is still exact.
    const double fifth = 0.2 * (depth_max - depth_min);
    double       d_lo = 0, r_lo = 0, d_hi = 0, r_hi = 0;
    std::size_t  n_lo = 0, n_hi = 0;
    auto         signed_root = [](double f) { return f < 0 ? -std::sqrt(-f) : std::sqrt(f); };
    for (std::size_t k = 0; k < depth.size(); ++k)
      {
        const double d = depth[k];
        if (d < depth_min || d > depth_max)
          continue;
        if (d <= depth_min + fifth)
          d_lo += d, r_lo += signed_root(force[k]), ++n_lo;
        if (d >= depth_max - fifth)
          d_hi += d, r_hi += signed_root(force[k]), ++n_hi;
      }
    if (n_lo == 0)
      d_lo = depth[first], r_lo = signed_root(force[first]), n_lo = 1;
    if (n_hi == 0)
      d_hi = depth[last], r_hi = signed_root(force[last]), n_hi = 1;
    d_lo /= static_cast<double>(n_lo), r_lo /= static_cast<double>(n_lo);
    d_hi /= static_cast<double>(n_hi), r_hi /= static_cast<double>(n_hi);
    const double slope = d_hi > d_lo ? (r_hi - r_lo) / (d_hi - d_lo) : 0.0;
    // A force that does not grow across the window has no two-point modulus.
    fit.young_modulus_two_point =
        slope > 0 && r_lo >= 0 ? slope * slope / c : std::numeric_limits<double>::quiet_NaN();
    return fit;
  }


  double
  baseline_noise_threshold(const std::vector<double> &force,
                           const std::size_t          baseline_samples,
                           const double               n_sigma)
  {
    if (baseline_samples < 2 || baseline_samples > force.size())
      throw std::invalid_argument("baseline_noise_threshold: needs 2 to " +
                                  std::to_string(force.size()) + " baseline samples, got " +
                                  std::to_string(baseline_samples));
    double mean = 0;
    for (std::size_t k = 0; k < baseline_samples; ++k)
      mean += force[k];
    mean /= static_cast<double>(baseline_samples);
    double var = 0;
    for (std::size_t k = 0; k < baseline_samples; ++k)
      var += (force[k] - mean) * (force[k] - mean);
    var /= static_cast<double>(baseline_samples - 1);
    return mean + n_sigma * std::sqrt(var);
  }


  std::optional<ContactPoint>
  detect_contact(const std::vector<double> &travel,
                 const std::vector<double> &force,
                 const double               threshold,
                 const std::size_t          consecutive)
  {
    if (travel.size() != force.size())
      throw std::invalid_argument("detect_contact: travel and force differ in length");
    if (consecutive == 0)
      throw std::invalid_argument("detect_contact: needs at least one consecutive sample");
    std::size_t run = 0;
    for (std::size_t k = 0; k < force.size(); ++k)
      {
        run = force[k] > threshold ? run + 1 : 0;
        if (run == consecutive)
          {
            const std::size_t start = k + 1 - consecutive;
            return ContactPoint{start, travel[start]};
          }
      }
    return std::nullopt;
  }


  ContactPoint
  first_touch(const std::vector<double> &travel,
              const std::vector<double> &force,
              const ContactPoint        &crossing,
              const double               baseline_level)
  {
    if (travel.size() != force.size() || crossing.index >= travel.size())
      throw std::invalid_argument("first_touch: mismatched lengths or contact index");
    std::size_t k = crossing.index;
    while (k > 0 && force[k - 1] > baseline_level)
      --k;
    return ContactPoint{k, travel[k]};
  }


  double
  force_depth_exponent(const std::vector<double> &depth,
                       const std::vector<double> &force,
                       const double               depth_min,
                       const double               depth_max)
  {
    if (depth.size() != force.size())
      throw std::invalid_argument("force_depth_exponent: depth and force differ in length");
    double      sx = 0, sy = 0, sxx = 0, sxy = 0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < depth.size(); ++k)
      if (depth[k] >= depth_min && depth[k] <= depth_max && depth[k] > 0 && force[k] > 0)
        {
          const double x = std::log(depth[k]), y = std::log(force[k]);
          sx += x, sy += y, sxx += x * x, sxy += x * y, ++n;
        }
    const double nn    = static_cast<double>(n);
    const double denom = sxx - sx * sx / std::max(nn, 1.0);
    if (n < 2 || !(denom > 0))
      return std::numeric_limits<double>::quiet_NaN();
    return (sxy - sx * sy / nn) / denom;
  }


  IndentationCurve
  indentation_curve(const std::vector<double> &travel,
                    const std::vector<double> &force,
                    const ContactPoint        &contact)
  {
    if (travel.size() != force.size() || contact.index >= travel.size())
      throw std::invalid_argument("indentation_curve: mismatched lengths or contact index");
    IndentationCurve curve;
    for (std::size_t k = contact.index; k < travel.size(); ++k)
      {
        curve.depth.push_back(travel[k] - contact.travel);
        curve.force.push_back(force[k]);
      }
    return curve;
  }
} // namespace cellmech::analysis
