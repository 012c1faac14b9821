// `cellmech calibrate`'s pieces (cases/common/calibration.h): the CSV reader and its refusals, the
// unit conversion of SI data, a cytoskeleton_rheology results folder, and the fragment read back
// by the continuum's own parameter declarations.

#include "cases/common/calibration.h"
#include "cases/common/errors.h"
#include "continuum/parameters.h"
#include "temporary_folder.h"

#include <deal.II/base/parameter_handler.h>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

namespace
{
  namespace fs = std::filesystem;
  using cellmech::InputError;

  /// Files in a fresh temporary folder, removed with the fixture.
  class CalibrationFiles : public cellmech::testing::TemporaryFolderTest
  {
  protected:
    CalibrationFiles()
        : TemporaryFolderTest("cellmech_calibration_")
    {
    }

    fs::path
    write(const std::string &name, const std::string &text)
    {
      const fs::path path = folder / name;
      fs::create_directories(path.parent_path());
      std::ofstream(path, std::ios::binary) << text;
      return path;
    }

    /// The message of the InputError that reading `text` as an SI CSV throws, with the folder
    /// replaced by "DIR".
    std::string
    error_of(const std::string &text)
    {
      const fs::path path = write("data.csv", text);
      try
        {
          cellmech::read_si_modulus_csv(path, cellmech::particles::Units());
        }
      catch (const InputError &error)
        {
          std::string message = error.what();
          const auto  at      = message.find(folder.string());
          if (at != std::string::npos)
            message.replace(at, folder.string().size(), "DIR");
          return message;
        }
      return "no error";
    }
  };


  TEST_F(CalibrationFiles, ReadsColumnsByNameSkippingCommentsAndBlankLines)
  {
    const fs::path path = write("data.csv",
                                "# measured 2024\r\n"
                                "\r\n"
                                "\"G_loss_Pa\", note, frequency_Hz, G_storage_Pa\r\n"
                                "10, a, 100, 50\r\n"
                                "# a comment between rows\n"
                                "20, b, 1e3, 60.5\n"
                                "\n"
                                "30.25, , 1e4, 70\n");
    const auto     data =
        cellmech::read_modulus_csv(path, {"frequency_Hz", "G_storage_Pa", "G_loss_Pa"});
    EXPECT_EQ(data.frequency, (std::vector<double>{100, 1e3, 1e4}));
    EXPECT_EQ(data.storage, (std::vector<double>{50, 60.5, 70}));
    EXPECT_EQ(data.loss, (std::vector<double>{10, 20, 30.25}));
    EXPECT_EQ(data.lines, (std::vector<unsigned int>{4, 6, 8}));
    EXPECT_EQ(data.source, path.string());
  }


  TEST_F(CalibrationFiles, ConvertsSiWithTheUnitMapping)
  {
    const fs::path path = write(
        "data.csv", "frequency_Hz,G_storage_Pa,G_loss_Pa\n30000,1.15,2.3\n60000,0,1\n3,1,0\n");
    cellmech::particles::Units units; // 1 time unit = 3.333e-5 s, 1 pressure unit = 1.15 Pa
    const auto                 data = cellmech::read_si_modulus_csv(path, units);
    EXPECT_NEAR(data.frequency[0], 1.0, 1e-14);
    EXPECT_NEAR(data.frequency[1], 2.0, 1e-14);
    EXPECT_NEAR(data.storage[0], 1.0, 1e-14);
    EXPECT_NEAR(data.loss[0], 2.0, 1e-14);
    EXPECT_EQ(data.storage[1], 0.0);
    units.energy_J   = 2.3e-18; // 1 pressure unit = 2.3 Pa
    units.time_s     = 1e-3;
    const auto other = cellmech::read_si_modulus_csv(path, units);
    EXPECT_NEAR(other.frequency[0], 30.0, 1e-12);
    EXPECT_NEAR(other.loss[0], 1.0, 1e-14);
    EXPECT_NE(other.units_note.find("1 time unit = 0.001 s, 1 pressure unit = 2.3 Pa"),
              std::string::npos)
        << other.units_note;
  }


  TEST_F(CalibrationFiles, BadInputsNameFileLineAndReason)
  {
    const std::string header = "frequency_Hz,G_storage_Pa,G_loss_Pa\n";
    EXPECT_EQ(error_of(""),
              "DIR/data.csv: no header line (expected frequency_Hz, G_storage_Pa, G_loss_Pa)");
    EXPECT_EQ(error_of("# only a comment\n\n"),
              "DIR/data.csv: no header line (expected frequency_Hz, G_storage_Pa, G_loss_Pa)");
    EXPECT_EQ(error_of("frequency,G_storage_Pa,G_loss_Pa\n1,2,3\n"),
              "DIR/data.csv:1: no column 'frequency_Hz' in the header (expected frequency_Hz, "
              "G_storage_Pa, G_loss_Pa; the header names frequency, G_storage_Pa, G_loss_Pa)");
    EXPECT_EQ(error_of(header + "1,2,3\n2,3\n"),
              "DIR/data.csv:3: 2 fields, the header (line 1) has 3");
    EXPECT_EQ(error_of(header + "1,2,3,4\n"),
              "DIR/data.csv:2: 4 fields, the header (line 1) has 3");
    EXPECT_EQ(error_of(header + "1,2,3\n2,3,\n"),
              "DIR/data.csv:3: G_loss_Pa: '' is not a finite number");
    EXPECT_EQ(error_of(header + "1,2,x3\n"),
              "DIR/data.csv:2: G_loss_Pa: 'x3' is not a finite number");
    EXPECT_EQ(error_of(header + "1,2 Pa,3\n"),
              "DIR/data.csv:2: G_storage_Pa: '2 Pa' is not a finite number");
    EXPECT_EQ(error_of(header + "1,nan,3\n"),
              "DIR/data.csv:2: G_storage_Pa: 'nan' is not a finite number");
    EXPECT_EQ(error_of(header + "inf,1,3\n"),
              "DIR/data.csv:2: frequency_Hz: 'inf' is not a finite number");
    EXPECT_EQ(error_of(header + "-1,1,3\n"),
              "DIR/data.csv:2: frequency_Hz: the frequency must be positive, got -1");
    EXPECT_EQ(error_of(header + "1,1,3\n2,1,-0.5\n"),
              "DIR/data.csv:3: G_loss_Pa: negative modulus -0.5 (a Prony series has G' >= 0 and "
              "G'' >= 0 at every frequency)");
    EXPECT_EQ(error_of(header + "1,0,0\n"),
              "DIR/data.csv:2: G_storage_Pa and G_loss_Pa are both zero (|G*| must be positive)");
    EXPECT_EQ(error_of(header + "1,1,1\n2,2,2\n"),
              "DIR/data.csv: 2 data rows, a fit needs 3 at least");
    EXPECT_EQ(error_of(header), "DIR/data.csv: 0 data rows, a fit needs 3 at least");
    // Not a file.
    try
      {
        cellmech::read_si_modulus_csv(folder / "absent.csv", cellmech::particles::Units());
        ADD_FAILURE() << "no error for a missing file";
      }
    catch (const InputError &error)
      {
        EXPECT_EQ(std::string(error.what()),
                  (folder / "absent.csv").string() + ": cannot open: no such file");
      }
  }


  TEST_F(CalibrationFiles, RheologyRunIsReadInItsOwnUnits)
  {
    write("run/moduli.csv",
          "frequency,frequency_Hz,G_storage,G_loss,G_storage_Pa,G_loss_Pa\n"
          "0.5,15000,74.5,6,85.675,6.9\n1,30000,83.9,44.5,96.485,51.175\n"
          "2,60000,74.4,80.6,85.56,92.69\n");
    const std::string units_json =
        R"("Units": {"Energy": 1.15e-18, "Length": 1e-06, "Time": 3.3333333333333335e-05})";
    write("run/summary.json",
          "{\"case\": \"cytoskeleton_rheology\", \"scene\": {" + units_json + "}}\n");
    cellmech::particles::Units units;
    const auto                 data = cellmech::read_rheology_run(folder / "run", units);
    // The simulation columns, exactly: the run's mapping is the default one.
    EXPECT_EQ(data.frequency, (std::vector<double>{0.5, 1, 2}));
    EXPECT_EQ(data.storage, (std::vector<double>{74.5, 83.9, 74.4}));
    EXPECT_NE(data.units_note.find("simulation units of the run"), std::string::npos);
    // Into a scene whose time unit is twice the run's: frequencies double in its units.
    units.time_s     = 2 * 3.3333333333333335e-05;
    const auto other = cellmech::read_rheology_run(folder / "run", units);
    EXPECT_NEAR(other.frequency[0], 1.0, 1e-14);
    EXPECT_NEAR(other.storage[1], 83.9, 1e-12);
    EXPECT_NE(other.units_note.find("converted from the run's mapping"), std::string::npos);

    // Another case's folder, and an unfinished run.
    write("run/summary.json", "{\"case\": \"dpd_fluid\", \"scene\": {" + units_json + "}}\n");
    EXPECT_THROW(cellmech::read_rheology_run(folder / "run", units), InputError);
    fs::remove(folder / "run/summary.json");
    EXPECT_THROW(cellmech::read_rheology_run(folder / "run", units), InputError);
  }


  /// G'(f), G''(f) of `truth` at log10 f = lo, lo + 0.25, ... <= hi (simulation units).
  cellmech::ModulusData
  synthetic_data(const cellmech::continuum::Material &truth, const double lo, const double hi)
  {
    cellmech::ModulusData data;
    data.source     = "synthetic";
    data.units_note = "simulation units";
    for (double lf = lo; lf <= hi; lf += 0.25)
      {
        const double f = std::pow(10.0, lf);
        const auto   g = truth.complex_shear_modulus(2 * M_PI * f);
        data.frequency.push_back(f);
        data.storage.push_back(g.real());
        data.loss.push_back(g.imag());
      }
    return data;
  }


  TEST_F(CalibrationFiles, FragmentReadsBackAsTheFittedMaterial)
  {
    // G_inf = 1 plus two branches, over three decades of simulation frequency.
    cellmech::continuum::Material truth;
    truth.long_term_shear_modulus           = 1;
    truth.branches                          = {{2, 1}, {4, 0.01}};
    const cellmech::ModulusData        data = synthetic_data(truth, -1.5, 1.51);
    const cellmech::CalibrationOptions options{3, 0.35};
    const auto                         calibration = cellmech::calibrate(data, options);
    EXPECT_LT(calibration.fit.relative_rms_error, 0.02);
    ASSERT_EQ(calibration.relative_error.size(), data.frequency.size());
    const std::string text =
        cellmech::calibration_fragment(data, options, calibration, "cellmech calibrate test");

    dealii::ParameterHandler prm;
    cellmech::continuum::Parameters::declare_parameters(prm);
    prm.parse_input_from_string(text);
    cellmech::continuum::Parameters parameters;
    parameters.parse_parameters(prm);
    const auto &m = parameters.material;
    const auto &f = calibration.fit.material;
    EXPECT_EQ(m.long_term_shear_modulus, f.long_term_shear_modulus);
    EXPECT_EQ(m.poisson_ratio, 0.35);
    EXPECT_EQ(m.bulk_modulus, 0.0);
    ASSERT_EQ(m.branches.size(), f.branches.size());
    for (std::size_t k = 0; k < m.branches.size(); ++k)
      {
        EXPECT_EQ(m.branches[k].shear_modulus, f.branches[k].shear_modulus);
        EXPECT_EQ(m.branches[k].relaxation_time, f.branches[k].relaxation_time);
      }
    EXPECT_NO_THROW(m.validate(false));
  }


  TEST_F(CalibrationFiles, MinimumRelaxationTimeReplacesTheFasterGridTimes)
  {
    // The same kind of data with a branch at tau = 0.01, fitted with tau >= 0.05: the grid's
    // faster times are gone, their share goes to one branch at 0.05, the fit is worse than
    // without the bound, and the fragment's header says what was replaced.
    cellmech::continuum::Material truth;
    truth.long_term_shear_modulus           = 1;
    truth.branches                          = {{2, 1}, {4, 0.01}};
    const cellmech::ModulusData        data = synthetic_data(truth, -1.5, 1.51);
    const cellmech::CalibrationOptions plain{3, 0.3}, bounded{3, 0.3, 0.05};
    const auto                         unbounded = cellmech::calibrate(data, plain);
    const auto                         fit       = cellmech::calibrate(data, bounded);
    EXPECT_EQ(unbounded.fit.grid_times_below_minimum, 0u);
    ASSERT_GT(fit.fit.grid_times_below_minimum, 0u);
    EXPECT_EQ(fit.fit.grid_branches,
              unbounded.fit.grid_branches - fit.fit.grid_times_below_minimum + 1);
    double shortest = 1e300;
    for (const auto &branch : fit.fit.material.branches)
      shortest = std::min(shortest, branch.relaxation_time);
    EXPECT_EQ(shortest, 0.05);
    EXPECT_GT(fit.fit.relative_rms_error, unbounded.fit.relative_rms_error);
    const std::string text =
        cellmech::calibration_fragment(data, bounded, fit, "cellmech calibrate test");
    EXPECT_NE(text.find("shortest relaxation time 0.05 (--min-relaxation-time): " +
                        std::to_string(fit.fit.grid_times_below_minimum) +
                        " grid times below it replaced by one at it"),
              std::string::npos)
        << text;
  }

  TEST_F(CalibrationFiles, LongTermModulusFromTheLowestFrequency)
  {
    // Data on the equilibrium plateau at their lowest frequency: G_inf is that G' exactly, the
    // branches fit the rest, and the free fit of the same data differs from it. A series whose
    // G_inf lies below the data (the plateau not reached) is met by the free fit, not the fixed.
    cellmech::continuum::Material truth;
    truth.long_term_shear_modulus     = 3;
    truth.branches                    = {{2, 0.2}, {5, 0.02}};
    const cellmech::ModulusData  data = synthetic_data(truth, -0.5, 1.01);
    cellmech::CalibrationOptions fixed{3, 0.3};
    fixed.long_term_from_lowest_frequency = true;
    const auto free_fit                   = cellmech::calibrate(data, {3, 0.3});
    const auto fit                        = cellmech::calibrate(data, fixed);
    EXPECT_EQ(fit.fit.material.long_term_shear_modulus, data.storage.front());
    EXPECT_FALSE(fit.fit.long_term_modulus_floored);
    EXPECT_NE(free_fit.fit.material.long_term_shear_modulus, data.storage.front());
    EXPECT_LT(free_fit.fit.relative_rms_error, 1e-2);
    EXPECT_GT(fit.fit.relative_rms_error, free_fit.fit.relative_rms_error);
    for (const auto &branch : fit.fit.material.branches)
      EXPECT_GT(branch.shear_modulus, 0);
    const std::string text =
        cellmech::calibration_fragment(data, fixed, fit, "cellmech calibrate test");
    EXPECT_NE(text.find("G_inf fixed at G' of the lowest frequency (--long-term-modulus lowest): "
                        "f = 0.3162"),
              std::string::npos)
        << text;
  }
} // namespace
