#pragma once
// Thin-shell reference for indenting a closed membrane: what the membrane alone should carry, to
// check the whole-cell indentation against an analytic result instead of only against the paper.
//
// Reissner's linear response of a thin spherical shell of radius R to a point load (small
// deflection, below about one shell "thickness" h = sqrt(12 kappa / Y)):
//
//   F = k delta,   k = 8 sqrt(kappa Y) / R,
//
// with kappa the bending modulus and Y the two-dimensional Young's modulus. A cell resting on a
// substrate and pressed by a probe is loaded at both poles, so the probe's travel is the sum of
// two such deflections in series: k_cell = k / 2.
//
// The triangulated membrane's moduli (Fedosov's relations, docs/membrane.md):
//   Y = 4 K mu / (K + mu),   K = 2 mu0 + k_d (the local area modulus; the global area constraint
//   k_a acts on the total area only, which a local dimple hardly changes),
//   kappa = (sqrt 3 / 2) k_bending for Kantor's dihedral energy (the flat-sheet mapping).
// Units are whatever the caller's are (simulation units in the cases).

#include <cstddef>
#include <vector>

namespace cellmech::analysis
{
  /// Two-dimensional Young's modulus of a sheet with shear modulus mu and area modulus K. Throws
  /// std::invalid_argument unless both are positive.
  double
  two_dimensional_young_modulus(double shear_modulus, double area_modulus);

  /// Reissner's point-load stiffness 8 sqrt(kappa Y) / R of a thin spherical shell. Throws
  /// std::invalid_argument unless all three are positive.
  double
  reissner_point_load_stiffness(double bending_modulus, double young_modulus_2d, double radius);

  /// The stiffness a probe measures on a shell resting on a substrate: the two poles' deflections
  /// in series, k/2, with the membrane's moduli from mu0, k_d and Kantor's k_bending (above).
  double
  membrane_shell_stiffness_on_substrate(double mu0, double kd, double k_bending, double radius);

  struct LinearStiffnessFit
  {
    double      stiffness = 0, stiffness_stderr = 0, intercept = 0;
    std::size_t points_used = 0;
  };

  /// Least-squares line F = k depth + b over the samples with depth in [depth_min, depth_max]
  /// (the intercept is free: the stiffness does not depend on where the contact point was put).
  /// Throws std::invalid_argument on mismatched lengths, an inverted window or fewer than three
  /// samples in it.
  LinearStiffnessFit
  fit_linear_stiffness(const std::vector<double> &depth,
                       const std::vector<double> &force,
                       double                     depth_min,
                       double                     depth_max);
} // namespace cellmech::analysis
