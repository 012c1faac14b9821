#include "cases/common/calibration.h"

#include "cases/common/command_line_options.h"
#include "cases/common/errors.h"
#include "cases/common/experiment.h"
#include "cases/common/result_sink.h"
#include "cases/common/scene.h"
#include "cellmech/version.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/utilities.h>

#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>

namespace cellmech
{
  namespace
  {
    using dealii::Utilities::trim;


    /// The fields of one CSV line, trimmed, enclosing double quotes removed (the files this reads
    /// hold names and numbers, no quoted commas).
    std::vector<std::string>
    csv_fields(const std::string &line)
    {
      std::vector<std::string> fields;
      std::istringstream       in(line);
      for (std::string field; std::getline(in, field, ',');)
        {
          field = trim(field);
          if (field.size() >= 2 && field.front() == '"' && field.back() == '"')
            field = field.substr(1, field.size() - 2);
          fields.push_back(field);
        }
      if (!line.empty() && line.back() == ',')
        fields.emplace_back();
      return fields;
    }


    /// "a, b, c".
    std::string
    comma_list(const std::vector<std::string> &items)
    {
      std::ostringstream out;
      for (std::size_t i = 0; i < items.size(); ++i)
        out << (i ? ", " : "") << items[i];
      return out.str();
    }


    /// A finite number spelled as the whole of `text`, or nothing.
    std::optional<double>
    parse_number(const std::string &text)
    {
      if (text.empty())
        return std::nullopt;
      char        *end   = nullptr;
      const double value = std::strtod(text.c_str(), &end);
      if (end != text.c_str() + text.size() || !std::isfinite(value))
        return std::nullopt;
      return value;
    }


    std::string
    short_number(const double value, const int digits = 4)
    {
      std::ostringstream out;
      out << std::setprecision(digits) << value;
      return out.str();
    }


    /// "the default mapping" or the mapping's base units, for messages and the fragment.
    std::string
    describe_units(const particles::Units &units)
    {
      return "1 time unit = " + short_number(units.time_s, 6) +
             " s, 1 pressure unit = " + short_number(units.pressure_Pa(1.0), 6) + " Pa";
    }


    bool
    same_mapping(const particles::Units &a, const particles::Units &b)
    {
      return a.length_m == b.length_m && a.energy_J == b.energy_J && a.time_s == b.time_s;
    }


    struct CalibrateOptions
    {
      std::filesystem::path                input;
      std::filesystem::path                output = "calibrated_bulk.prm";
      std::optional<std::filesystem::path> units_scene;
      CalibrationOptions                   fit;
    };


    double
    parse_double_option(const std::string &option, const std::string &text)
    {
      const auto value = parse_number(text);
      if (!value)
        throw InputError::at(option, 0, "", "expects a number, got '" + text + "'");
      return *value;
    }


    CalibrateOptions
    parse_calibrate_options(const std::vector<std::string> &arguments)
    {
      CalibrateOptions           options;
      std::optional<std::string> input;
      OptionReader               reader(arguments);
      while (reader.next())
        {
          const std::string &argument = reader.argument();
          const std::string &name     = reader.name();
          if (name == "--output")
            options.output = reader.value();
          else if (name == "--units")
            options.units_scene = reader.value();
          else if (name == "--branches-per-decade")
            {
              const double value = parse_double_option(name, reader.value());
              if (!(value > 0 && value <= 20))
                throw InputError::at(
                    name, 0, "", "expects a number in (0, 20], got " + format_double(value));
              options.fit.branches_per_decade = value;
            }
          else if (name == "--poisson-ratio")
            {
              const double value = parse_double_option(name, reader.value());
              if (!(value > -1 && value < 0.5))
                throw InputError::at(
                    name, 0, "", "expects a number in (-1, 0.5), got " + format_double(value));
              options.fit.poisson_ratio = value;
            }
          else if (name == "--min-relaxation-time")
            {
              const double value = parse_double_option(name, reader.value());
              if (!(value > 0))
                throw InputError::at(name,
                                     0,
                                     "",
                                     "expects a positive time in simulation units, got " +
                                         format_double(value));
              options.fit.min_relaxation_time = value;
            }
          else if (name == "--long-term-modulus")
            {
              const std::string value = reader.value();
              if (value != "lowest" && value != "fit")
                throw InputError::at(name, 0, "", "expects 'lowest' or 'fit', got '" + value + "'");
              options.fit.long_term_from_lowest_frequency = value == "lowest";
            }
          else if (!argument.empty() && argument[0] == '-')
            throw InputError("calibrate: unknown option '" + argument + "'; try 'cellmech help'");
          else if (input)
            throw InputError("calibrate: unexpected argument '" + argument +
                             "' (one input: a CSV file or a cytoskeleton_rheology results "
                             "folder); try 'cellmech help'");
          else
            input = argument;
        }
      if (!input)
        throw InputError("calibrate: missing the input (a CSV file or a cytoskeleton_rheology "
                         "results folder); try 'cellmech help'");
      options.input = *input;
      return options;
    }


    /// The unit mapping of a scene's `Units` block (the scene is read through all the checks of
    /// `cellmech run`).
    particles::Units
    units_of_scene(const std::filesystem::path &file)
    {
      const Scene              scene(file, {});
      dealii::ParameterHandler prm;
      std::string              case_name;
      particles::Units         units;
      read_scene(scene, prm, case_name, &units);
      return units;
    }


    /// Check that the output file can be written before anything is computed.
    void
    check_output(const std::filesystem::path &output)
    {
      const std::string     label  = output.string();
      std::filesystem::path folder = output.parent_path();
      if (folder.empty())
        folder = ".";
      std::error_code error;
      if (std::filesystem::is_directory(output, error))
        throw InputError::at(label, 0, "", "the output is a folder, expected a file name");
      if (!std::filesystem::is_directory(folder, error))
        throw InputError::at(label, 0, "", "cannot write: no folder " + folder.string());
    }
  } // namespace


  ModulusData
  read_modulus_csv(const std::filesystem::path &file, const std::array<std::string, 3> &columns)
  {
    ModulusData data;
    data.source              = file.string();
    const std::string &label = data.source;
    std::error_code    error;
    if (!std::filesystem::exists(file, error))
      throw InputError::at(label, 0, "", "cannot open: no such file");
    if (!std::filesystem::is_regular_file(file, error))
      throw InputError::at(label, 0, "", "cannot open: not a regular file");
    std::ifstream in(file, std::ios::binary);
    if (!in)
      throw InputError::at(label, 0, "", "cannot open: not readable");

    std::vector<std::string>   header;
    std::array<std::size_t, 3> index{};
    unsigned int               header_line = 0, number = 0;
    for (std::string line; std::getline(in, line);)
      {
        ++number;
        const std::string text = trim(line);
        if (text.empty() || text[0] == '#')
          continue;
        const std::vector<std::string> fields = csv_fields(text);
        if (header.empty())
          {
            header      = fields;
            header_line = number;
            for (std::size_t c = 0; c < 3; ++c)
              {
                const auto at = std::find(header.begin(), header.end(), columns[c]);
                if (at == header.end())
                  throw InputError::at(label,
                                       number,
                                       "",
                                       "no column '" + columns[c] + "' in the header (expected " +
                                           comma_list({columns.begin(), columns.end()}) +
                                           "; the header names " + comma_list(header) + ")");
                index[c] = static_cast<std::size_t>(at - header.begin());
              }
            continue;
          }
        if (fields.size() != header.size())
          throw InputError::at(label,
                               number,
                               "",
                               std::to_string(fields.size()) + " fields, the header (line " +
                                   std::to_string(header_line) + ") has " +
                                   std::to_string(header.size()));
        std::array<double, 3> value{};
        for (std::size_t c = 0; c < 3; ++c)
          {
            const auto parsed = parse_number(fields[index[c]]);
            if (!parsed)
              throw InputError::at(label,
                                   number,
                                   "",
                                   columns[c] + ": '" + fields[index[c]] +
                                       "' is not a finite number");
            value[c] = *parsed;
          }
        if (!(value[0] > 0))
          throw InputError::at(label,
                               number,
                               "",
                               columns[0] + ": the frequency must be positive, got " +
                                   fields[index[0]]);
        for (std::size_t c = 1; c < 3; ++c)
          if (value[c] < 0)
            throw InputError::at(label,
                                 number,
                                 "",
                                 columns[c] + ": negative modulus " + fields[index[c]] +
                                     " (a Prony series has G' >= 0 and G'' >= 0 at every "
                                     "frequency)");
        if (value[1] == 0 && value[2] == 0)
          throw InputError::at(label,
                               number,
                               "",
                               columns[1] + " and " + columns[2] +
                                   " are both zero (|G*| must be positive)");
        data.frequency.push_back(value[0]);
        data.storage.push_back(value[1]);
        data.loss.push_back(value[2]);
        data.lines.push_back(number);
      }
    if (in.bad())
      throw InputError::at(label, 0, "", "cannot read");
    if (header.empty())
      throw InputError::at(label,
                           0,
                           "",
                           "no header line (expected " +
                               comma_list({columns.begin(), columns.end()}) + ")");
    if (data.frequency.size() < minimum_modulus_points)
      throw InputError::at(label,
                           0,
                           "",
                           std::to_string(data.frequency.size()) + " data rows, a fit needs " +
                               std::to_string(minimum_modulus_points) + " at least");
    return data;
  }


  ModulusData
  read_si_modulus_csv(const std::filesystem::path &file, const particles::Units &units)
  {
    ModulusData  data = read_modulus_csv(file, {"frequency_Hz", "G_storage_Pa", "G_loss_Pa"});
    const double pressure_unit = units.pressure_Pa(1.0);
    for (std::size_t i = 0; i < data.frequency.size(); ++i)
      {
        data.frequency[i] = data.frequency[i] * units.time_s;
        data.storage[i] /= pressure_unit;
        data.loss[i] /= pressure_unit;
      }
    data.units_note = "converted from SI with " + describe_units(units);
    return data;
  }


  ModulusData
  read_rheology_run(const std::filesystem::path &folder, const particles::Units &units)
  {
    const std::string           label   = folder.string();
    const std::filesystem::path moduli  = folder / "moduli.csv";
    const std::filesystem::path summary = folder / "summary.json";
    std::error_code             error;
    if (!std::filesystem::exists(moduli, error))
      throw InputError::at(
          label, 0, "", "not the output folder of a cytoskeleton_rheology run: no moduli.csv");
    if (!std::filesystem::exists(summary, error))
      throw InputError::at(label, 0, "", "no summary.json: the run did not finish");

    boost::property_tree::ptree tree;
    try
      {
        boost::property_tree::read_json(summary.string(), tree);
      }
    catch (const boost::property_tree::json_parser_error &e)
      {
        throw InputError::at(summary.string(),
                             static_cast<unsigned int>(e.line()),
                             "",
                             "malformed JSON: " + e.message());
      }
    const std::string case_name = tree.get<std::string>("case", "");
    if (case_name != "cytoskeleton_rheology")
      throw InputError::at(summary.string(),
                           0,
                           "case",
                           "a run of '" + case_name + "', expected cytoskeleton_rheology");
    particles::Units run_units;
    try
      {
        run_units.length_m = tree.get<double>("scene.Units.Length");
        run_units.energy_J = tree.get<double>("scene.Units.Energy");
        run_units.time_s   = tree.get<double>("scene.Units.Time");
      }
    catch (const boost::property_tree::ptree_error &e)
      {
        throw InputError::at(summary.string(), 0, "scene/Units", e.what());
      }

    ModulusData data = read_modulus_csv(moduli, {"frequency", "G_storage", "G_loss"});
    if (same_mapping(run_units, units))
      data.units_note = "simulation units of the run (its unit mapping is the target's: " +
                        describe_units(units) + ")";
    else
      {
        // Through SI: the run's simulation units into the target's.
        const double time_factor     = units.time_s / run_units.time_s;
        const double pressure_factor = run_units.pressure_Pa(1.0) / units.pressure_Pa(1.0);
        for (std::size_t i = 0; i < data.frequency.size(); ++i)
          {
            data.frequency[i] *= time_factor;
            data.storage[i] *= pressure_factor;
            data.loss[i] *= pressure_factor;
          }
        data.units_note = "converted from the run's mapping (" + describe_units(run_units) +
                          ") to " + describe_units(units);
      }
    return data;
  }


  namespace
  {
    /// The line that says which grid times the minimum relaxation time replaced (none without one).
    std::string
    minimum_time_note(const CalibrationOptions &options,
                      const Calibration        &calibration,
                      const std::string        &indent)
    {
      if (!(options.min_relaxation_time > 0))
        return "";
      return indent + "shortest relaxation time " + format_double(options.min_relaxation_time) +
             " (--min-relaxation-time): " +
             std::to_string(calibration.fit.grid_times_below_minimum) +
             " grid times below it replaced by one at it\n";
    }
    std::string
    long_term_note(const ModulusData        &data,
                   const CalibrationOptions &options,
                   const std::string        &indent)
    {
      if (!options.long_term_from_lowest_frequency)
        return "";
      const auto        lowest = std::min_element(data.frequency.begin(), data.frequency.end());
      const std::size_t i      = static_cast<std::size_t>(lowest - data.frequency.begin());
      return indent +
             "G_inf fixed at G' of the lowest frequency (--long-term-modulus lowest): f = " +
             short_number(data.frequency[i]) + ", G' = " + short_number(data.storage[i]) +
             ", G''/G' = " + short_number(data.loss[i] / data.storage[i], 3) + "\n";
    }

    double
    fixed_long_term_modulus(const ModulusData &data, const CalibrationOptions &options)
    {
      if (!options.long_term_from_lowest_frequency || data.frequency.empty())
        return std::numeric_limits<double>::quiet_NaN();
      const auto lowest = std::min_element(data.frequency.begin(), data.frequency.end());
      return data.storage[static_cast<std::size_t>(lowest - data.frequency.begin())];
    }
  } // namespace


  Calibration
  calibrate(const ModulusData &data, const CalibrationOptions &options)
  {
    Calibration calibration;
    try
      {
        calibration.fit = continuum::fit_prony_series(data.frequency,
                                                      data.storage,
                                                      data.loss,
                                                      options.branches_per_decade,
                                                      options.poisson_ratio,
                                                      options.min_relaxation_time,
                                                      fixed_long_term_modulus(data, options));
      }
    catch (const continuum::ContinuumInputError &error)
      {
        throw InputError::at(data.source, 0, error.parameter(), error.reason());
      }
    for (std::size_t i = 0; i < data.frequency.size(); ++i)
      {
        const auto fitted =
            calibration.fit.material.complex_shear_modulus(2 * M_PI * data.frequency[i]);
        const std::complex<double> measured(data.storage[i], data.loss[i]);
        calibration.fitted.push_back(fitted);
        calibration.relative_error.push_back(std::abs(fitted - measured) / std::abs(measured));
      }
    return calibration;
  }


  std::string
  calibration_fragment(const ModulusData        &data,
                       const CalibrationOptions &options,
                       const Calibration        &calibration,
                       const std::string        &command_line)
  {
    const continuum::Material &m = calibration.fit.material;
    std::vector<std::string>   moduli, times;
    for (const continuum::MaxwellBranch &branch : m.branches)
      {
        moduli.push_back(format_double(branch.shear_modulus));
        times.push_back(format_double(branch.relaxation_time));
      }
    const auto [f_min, f_max] = std::minmax_element(data.frequency.begin(), data.frequency.end());

    std::ostringstream out;
    out << "# Calibrated bulk: a Prony series fitted to a measured complex shear modulus by\n"
        << "#   " << command_line << "\n"
        << "# (cellmech " << version_string << ", git " << git_hash << ").\n"
        << "# A scene includes it with `include FILE` at its top level (docs/bulk.md); lines "
           "after\n"
        << "# the include override its values.\n"
        << "#\n"
        << "# Data: " << data.source << ", " << data.frequency.size()
        << " frequencies, f = " << short_number(*f_min) << " .. " << short_number(*f_max)
        << " [1/time]\n"
        << "#   (" << data.units_note << ")\n"
        << "# Fit: fit_prony_series, " << format_double(options.branches_per_decade)
        << " branches per decade: " << m.branches.size() << " of " << calibration.fit.grid_branches
        << " relaxation times on the grid kept\n"
        << minimum_time_note(options, calibration, "#   ") << long_term_note(data, options, "#   ")
        << "#   (non-negative least squares: every modulus >= 0"
        << (calibration.fit.long_term_modulus_floored ? "; G_inf at its floor, 1e-6 max G_k" : "")
        << ")\n"
        << "# Relative rms error of G* over the data, |G*_fit - G*_data| / |G*_data|: "
        << short_number(calibration.fit.relative_rms_error) << "\n"
        << "#\n"
        << "#   f [1/time]   G' data   G'' data    G' fit   G'' fit   rel. error\n";
    for (std::size_t i = 0; i < data.frequency.size(); ++i)
      out << "#   " << std::setw(10) << short_number(data.frequency[i]) << std::setw(10)
          << short_number(data.storage[i]) << std::setw(11) << short_number(data.loss[i])
          << std::setw(10) << short_number(calibration.fitted[i].real()) << std::setw(10)
          << short_number(calibration.fitted[i].imag()) << std::setw(13)
          << short_number(calibration.relative_error[i], 3) << "\n";
    out << "subsection Continuum\n"
        << "  subsection Material\n"
        << "    set Long-term shear modulus = " << format_double(m.long_term_shear_modulus) << "\n"
        << "    set Poisson ratio           = " << format_double(m.poisson_ratio) << "\n"
        << "    set Bulk modulus            = 0\n"
        << "    set Branch shear moduli     = " << comma_list(moduli) << "\n"
        << "    set Branch relaxation times = " << comma_list(times) << "\n"
        << "  end\n"
        << "end\n";
    return out.str();
  }


  int
  calibrate_command(const std::vector<std::string> &arguments)
  {
    const CalibrateOptions options = parse_calibrate_options(arguments);
    check_output(options.output);
    const particles::Units units =
        options.units_scene ? units_of_scene(*options.units_scene) : particles::Units();

    std::error_code   error;
    const ModulusData data        = std::filesystem::is_directory(options.input, error)
                                        ? read_rheology_run(options.input, units)
                                        : read_si_modulus_csv(options.input, units);
    const Calibration calibration = calibrate(data, options.fit);

    std::string command_line = "cellmech calibrate";
    for (const std::string &argument : arguments)
      command_line += " " + argument;
    try
      {
        write_file_atomically(options.output,
                              calibration_fragment(data, options.fit, calibration, command_line));
      }
    catch (const RunFailure &failure)
      {
        throw InputError::at(options.output.string(), 0, "", failure.what());
      }

    const continuum::Material &m = calibration.fit.material;
    std::cout << "Prony fit of " << data.source << ": " << data.frequency.size() << " frequencies ("
              << data.units_note << ")\n"
              << "  branches: " << m.branches.size() << " of " << calibration.fit.grid_branches
              << " on the grid (" << format_double(options.fit.branches_per_decade)
              << " per decade); every modulus >= 0 (non-negative least squares)"
              << (calibration.fit.long_term_modulus_floored ? "; G_inf at its floor" : "") << "\n"
              << minimum_time_note(options.fit, calibration, "  ")
              << long_term_note(data, options.fit, "  ")
              << "  G_inf = " << short_number(m.long_term_shear_modulus, 6)
              << ", nu = " << format_double(m.poisson_ratio) << "\n";
    for (const continuum::MaxwellBranch &branch : m.branches)
      std::cout << "  G_k = " << short_number(branch.shear_modulus, 6)
                << ", tau_k = " << short_number(branch.relaxation_time, 6) << "\n";
    std::cout << "  relative rms error of G*: " << short_number(calibration.fit.relative_rms_error)
              << "\n";
    for (std::size_t i = 0; i < data.frequency.size(); ++i)
      std::cout << "  f = " << short_number(data.frequency[i]) << ": G' "
                << short_number(data.storage[i]) << " (fit "
                << short_number(calibration.fitted[i].real()) << "), G'' "
                << short_number(data.loss[i]) << " (fit "
                << short_number(calibration.fitted[i].imag()) << "), rel. error "
                << short_number(calibration.relative_error[i], 3) << "\n";
    std::cout << "Written: " << options.output.string() << std::endl;
    return 0;
  }
} // namespace cellmech
