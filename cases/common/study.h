#pragma once
// `cellmech study FILE.study`: fidelity variants of one experiment run against a reference, with
// their error, their cost and the Pareto front of both (pareto.csv, pareto.png). A study file is
// a sweep file (sweep.h, docs/analysis.md) with keywords of its own (docs/accuracy.md):
//
//   scene = ../dpd_fluid.prm
//   vary  Integrator/Time step = 0.005 | 0.01 | 0.02 | 0.04   # the variants
//   seeds Integrator/Seed      = 1 | 2 | 3                    # each variant once per seed
//   reference = time_step_0.005                               # a variant (its folder name) ...
//   reference set Model = particles                           # ... or a run of its own ...
//   reference value temperature = 1                           # ... or a stated value
//   error temperature = absolute                              # |mean - reference|
//   error pressure    = relative                              # |mean - reference| / |reference|
//   error young_modulus_kPa = standard errors                 # |mean - reference| / SE_ref
//   error force.csv: force_nN vs depth_um = relative L2       # a curve against the reference's
//   stderr pressure = pressure_stderr                         # a run's own SE (one seed)
//   cost  = cpu                                               # or wall, or solution
//
// The runs go through the sweep's scheduler (sweep.h: folders, skip-finished, resume, retry, MPI).

#include "cases/common/sweep.h"

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cellmech
{
  /// The relative standard error a study sizes its samples for (N for 5 %).
  inline constexpr double study_target_relative_error = 0.05;

  enum class StudyErrorKind
  {
    absolute,        ///< |mean - reference|
    relative,        ///< |mean - reference| / |reference|
    standard_errors, ///< |mean - reference| / (the reference's standard error)
    relative_l2      ///< a curve: ||y - y_ref|| / ||y_ref|| (L2 over x, the reference interpolated)
  };

  struct StudyFile
  {
    struct Observable
    {
      std::string           result;    ///< a summary.json result; or, for a curve, "FILE: Y vs X"
      std::string           csv, y, x; ///< a curve's file and columns (csv empty: a scalar)
      StudyErrorKind        kind = StudyErrorKind::absolute;
      std::string           stderr_result; ///< the run's own standard error of `result` (or empty)
      std::optional<double> value;         ///< `reference value`: the stated reference
      std::optional<double> value_se;      ///< its standard error (`V +- SE`)
      unsigned int          line = 0;
    };

    SweepFile                                        sweep; ///< scene, variants (axes, set), plots
    std::optional<SweepFile::Axis>                   seeds;
    std::vector<Observable>                          observables;
    std::string                                      reference_variant;   ///< `reference = NAME`
    std::vector<std::pair<std::string, std::string>> reference_overrides; ///< `reference set`
    std::string                                      cost = "cpu";        ///< cpu, wall or solution

    /// Throws InputError "<file>:<line>: <reason>" for anything malformed.
    static StudyFile
    read(const std::filesystem::path &file);
  };

  /// The variants of a study and the runs they need: every variant once per seed (in the order of
  /// the variants, seeds fastest), with the reference's own runs first when it has them.
  struct StudyPlan
  {
    struct Variant
    {
      std::string              name;   ///< the folder name without the seed part; "reference"
      std::vector<std::string> values; ///< one per varied parameter (empty for "reference")
      std::vector<std::size_t> runs;   ///< indices into SweepPlan::runs, one per seed
    };
    std::vector<Variant> variants;
    std::size_t          reference = 0; ///< the reference variant's index in `variants`
  };

  /// The runs of the study (axes: the varied parameters, then the seeds'), and its variants.
  /// Throws InputError for a `reference` that is no variant (listing them) and for folder clashes.
  std::pair<std::vector<SweepRun>, StudyPlan>
  expand_study(const StudyFile &study);

  /// A mean with its standard error over n samples; se is NaN when it cannot be known (one
  /// sample of a random quantity without an own standard error).
  struct Estimate
  {
    double      mean = 0, se = 0;
    std::size_t n = 0;
  };

  /// The mean of a variant's seeds with the standard error of the mean (sample standard deviation
  /// over sqrt(n)); one seed: its own standard error `own_se` when given, 0 when the study has no
  /// seeds (a deterministic run), NaN else. Empty `samples`: n = 0, mean and se NaN.
  Estimate
  estimate_of(const std::vector<double> &samples, std::optional<double> own_se, bool seeded);

  /// The samples (seeds, or a run's length in units of the run) that give a relative standard
  /// error of `target`: ceil(n (se / |mean| / target)^2), at least 1; NaN when se is not known or
  /// the mean is 0.
  double
  samples_for_relative_error(const Estimate &estimate, double target);

  /// The error of `value` against `reference` (not for relative_l2). NaN where it is not defined
  /// (a relative error against 0, a standard error of the reference that is 0 or not known).
  double
  study_error(StudyErrorKind kind, double value, const Estimate &reference);

  /// The relative L2 error of the curve (x, y) against the reference curve (x_ref, y_ref): both
  /// sorted by x, the reference interpolated linearly at the curve's points inside the reference's
  /// x range, the integrals by the trapezoidal rule over those points; NaN with fewer than two
  /// such points or a reference that is zero there. Throws std::invalid_argument for columns of
  /// unequal length.
  double
  relative_l2_error(std::vector<double> x,
                    std::vector<double> y,
                    std::vector<double> x_ref,
                    std::vector<double> y_ref);

  /// Which points (cost, error) are on the Pareto front: no other point is at most as costly and
  /// at most as wrong and better in one of the two; errors within 1e-9 of the largest error count
  /// as equal (round-off). Points with a NaN or a non-positive cost are never on it; `excluded`
  /// points (the reference) neither, nor do they hide others.
  std::vector<bool>
  pareto_front(const std::vector<double> &cost,
               const std::vector<double> &error,
               const std::vector<bool>   &excluded = {});

  /// `cellmech study FILE [--jobs N] [--threads N] [--output DIR]`; returns the exit code. The
  /// runs and their failures as `cellmech sweep`; then pareto.csv and pareto.png
  /// (docs/accuracy.md).
  int
  study_command(const std::vector<std::string> &arguments);
} // namespace cellmech
