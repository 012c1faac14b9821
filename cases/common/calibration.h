#pragma once
// `cellmech calibrate`: a measured complex shear modulus G'(f), G''(f) turned into the Prony series
// of the continuum's bulk (continuum::fit_prony_series) and written as a scene fragment, the
// `subsection Continuum / subsection Material` block of the continuum and coupled scenes, that a
// scene includes (`include FILE`, cases/common/scene.h). Usage and conventions: docs/bulk.md.
//
// Units: the fragment is in simulation units (pressure, time) like every scene value. A CSV in SI
// (`frequency_Hz, G_storage_Pa, G_loss_Pa`) is converted with a unit mapping (particles::Units:
// the default one, or the `Units` block of the scene the fragment is meant for); the output folder
// of a cytoskeleton_rheology run is read in its own simulation units (moduli.csv: frequency,
// G_storage, G_loss) and converted only where the run's mapping differs from the target's.

#include "continuum/material.h"
#include "particles/core/units.h"

#include <array>
#include <complex>
#include <filesystem>
#include <string>
#include <vector>

namespace cellmech
{
  /// Complex-modulus data: one point per frequency, in simulation units unless said otherwise.
  struct ModulusData
  {
    std::string               source; ///< the file read, as named in messages
    std::vector<double>       frequency, storage, loss;
    std::vector<unsigned int> lines;      ///< the line of each point in `source`
    std::string               units_note; ///< how the values were brought to simulation units
  };

  /// A CSV file with a header line that names (at least) `columns` = {frequency, storage, loss};
  /// blank lines and lines starting with '#' are skipped, further columns are ignored, values are
  /// returned as written. Throws InputError "<file>:<line>: <reason>" for a missing or unreadable
  /// file, a missing column, a row whose number of fields differs from the header's, a value that
  /// is not a finite number, a frequency <= 0, a negative modulus, G' = G'' = 0, and fewer than
  /// `minimum_points` rows.
  ModulusData
  read_modulus_csv(const std::filesystem::path &file, const std::array<std::string, 3> &columns);

  /// Data points a fit needs at least: the fitted series has at least two moduli (G_inf and one
  /// branch), and with three frequencies its rms error says something.
  inline constexpr std::size_t minimum_modulus_points = 3;

  /// A user CSV in SI units, columns `frequency_Hz, G_storage_Pa, G_loss_Pa`, converted to
  /// simulation units with `units` (f_sim = f_Hz * time_s, G_sim = G_Pa / pressure_Pa(1)).
  ModulusData
  read_si_modulus_csv(const std::filesystem::path &file, const particles::Units &units);

  /// The output folder of a cytoskeleton_rheology run: moduli.csv (columns frequency, G_storage,
  /// G_loss, simulation units of the run), checked against its summary.json (the case, and the
  /// run's `Units`); converted into `units` where the run's mapping differs.
  ModulusData
  read_rheology_run(const std::filesystem::path &folder, const particles::Units &units);

  struct CalibrationOptions
  {
    double branches_per_decade = 2; ///< of the relaxation-time grid (fit_prony_series)
    double poisson_ratio       = 0.3;
    /// Shortest admissible relaxation time [time]; 0: none. Grid times below it become one
    /// branch at it (a coupled scene needs >= 20 windows, docs/bulk.md).
    double min_relaxation_time = 0;
    /// G_inf := G' at the data's lowest frequency (`--long-term-modulus lowest`): for data whose
    /// lowest frequency is on the equilibrium plateau (G'' << G' there), where a free fit
    /// extrapolates G_inf below the data, and a slow experiment sees about G_inf.
    bool long_term_from_lowest_frequency = false;
  };

  struct Calibration
  {
    continuum::PronyFit               fit;
    std::vector<std::complex<double>> fitted; ///< G*_fit at each data frequency
    /// |G*_fit - G*_data| / |G*_data| at each data frequency.
    std::vector<double> relative_error;
  };

  Calibration
  calibrate(const ModulusData &data, const CalibrationOptions &options);

  /// The scene fragment: a comment with the data, the fit, its branches and error, then the
  /// `subsection Continuum / subsection Material` block (every entry of Continuum/Material, values
  /// in the shortest form that reads back to the same double).
  std::string
  calibration_fragment(const ModulusData        &data,
                       const CalibrationOptions &options,
                       const Calibration        &calibration,
                       const std::string        &command_line);

  /// `cellmech calibrate INPUT [--output FILE] [--branches-per-decade X] [--poisson-ratio NU]
  /// [--min-relaxation-time T] [--long-term-modulus lowest|fit] [--units SCENE]`. Bad input throws
  /// InputError before anything is written; the fragment appears atomically (temporary name, then
  /// rename).
  int
  calibrate_command(const std::vector<std::string> &arguments);
} // namespace cellmech
