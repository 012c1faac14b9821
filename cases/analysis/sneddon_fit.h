#pragma once
// Young's modulus from a force-indentation curve with Sneddon's model of a rigid cone pressed into
// an elastic half-space (paper Sec. 3.3, Figure 3B):
//
//   F = (2/pi) (E / (1 - nu^2)) tan(alpha) delta^2,   alpha = half-angle of the cone.
//
// Two estimates on a depth window [depth_min, depth_max] (the paper's is 0.4-0.8 um):
//  - least squares for E over every sample in the window, a line through the origin in delta^2
//    (the model has no free offset);
//  - the two-point estimate of the paper's Figure 3B: from the first sample at or above depth_min,
//    (d1, F1), and the last sample at or below depth_max, (d2, F2),
//      E = (pi/2) ((1 - nu^2) / tan alpha) ((sqrt F2 - sqrt F1) / (d2 - d1))^2,
//    which is exact for F = k (delta - delta0)^2 whatever the offset delta0, so it does not depend
//    on where the contact point was put. docs/analysis.md says why this reading was chosen.
// Depth, force and E come in consistent units (um, nN -> E in nN/um^2 = kPa).

#include <cstddef>
#include <optional>
#include <vector>

namespace cellmech::analysis
{
  struct SneddonFit
  {
    double      young_modulus = 0, young_modulus_stderr = 0, young_modulus_two_point = 0;
    std::size_t points_used  = 0;
    double      residual_rms = 0;
    double      depth_min = 0, depth_max = 0;
  };

  /// Throws std::invalid_argument on mismatched lengths, a bad angle or Poisson ratio, an empty or
  /// inverted window or fewer than two samples in the window. The two-point estimate is NaN when
  /// the force does not grow across the window (or is negative at its start). The samples need
  /// not be sorted.
  SneddonFit
  fit_sneddon_cone(const std::vector<double> &depth,
                   const std::vector<double> &force,
                   double                     half_angle_rad,
                   double                     poisson_ratio,
                   double                     depth_min,
                   double                     depth_max);

  /// The model's force at a depth (for drawing the fit and for tests).
  double
  sneddon_cone_force(double depth,
                     double young_modulus,
                     double half_angle_rad,
                     double poisson_ratio);

  /// A noise threshold for contact detection from the samples before contact (the probe still in
  /// the fluid): mean + n_sigma standard deviations of force[0, baseline_samples). Throws
  /// std::invalid_argument for fewer than two baseline samples.
  double
  baseline_noise_threshold(const std::vector<double> &force,
                           std::size_t                baseline_samples,
                           double                     n_sigma = 5.0);

  struct ContactPoint
  {
    std::size_t index  = 0; ///< first sample of the run that stays above the threshold
    double      travel = 0; ///< the probe's travel at that sample: indentation = travel - this
  };

  /// Contact point of a force-distance curve: the first sample at which the force exceeds
  /// `threshold` and stays above it for `consecutive` samples in a row (one noisy spike in the
  /// fluid is not a contact). `travel` is the distance the probe has moved (increasing); the
  /// samples are taken in order. Empty when the force never exceeds the threshold.
  std::optional<ContactPoint>
  detect_contact(const std::vector<double> &travel,
                 const std::vector<double> &force,
                 double                     threshold,
                 std::size_t                consecutive = 1);

  /// The first touch before a threshold crossing: the sample after the last one, before
  /// `crossing`, whose force is at most `baseline_level` (the force in the fluid: its mean plus
  /// one standard deviation; 0 for a probe that feels nothing out of reach). A threshold
  /// crossing lies past the first touch by as much depth as the threshold takes: sqrt(threshold
  /// / k) on a cone's F = k delta^2 (0.2 in length on the default cell), which put the window
  /// 0.4-0.8 at depths 0.6-1.0 and raised the least-squares E. Model-free: it does not assume
  /// the curve's shape. `crossing` itself when the sample before it is already above the level.
  ContactPoint
  first_touch(const std::vector<double> &travel,
              const std::vector<double> &force,
              const ContactPoint        &crossing,
              double                     baseline_level);

  /// The exponent n of F = k delta^n fitted (least squares of ln F on ln delta) to the samples
  /// with depth in [depth_min, depth_max] and positive force: 2 for Sneddon's cone on a
  /// half-space, 1 for a thin shell (Reissner). NaN with fewer than two such samples.
  double
  force_depth_exponent(const std::vector<double> &depth,
                       const std::vector<double> &force,
                       double                     depth_min,
                       double                     depth_max);

  /// The part of a force-distance curve from the contact point on, with depth = travel -
  /// contact.travel: what fit_sneddon_cone() takes.
  struct IndentationCurve
  {
    std::vector<double> depth, force;
  };
  IndentationCurve
  indentation_curve(const std::vector<double> &travel,
                    const std::vector<double> &force,
                    const ContactPoint        &contact);
} // namespace cellmech::analysis
