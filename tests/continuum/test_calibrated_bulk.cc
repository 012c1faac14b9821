// The calibrated bulk (docs/bulk.md). cases/common/calibrated_bulk.prm is what
//   cellmech calibrate cases/common/calibrated_bulk_input.csv --output
//   cases/common/calibrated_bulk.prm
// wrote from the particle cytoskeleton's G'(f), G''(f). Here the committed fragment is checked to
// be that fit of that data, and the finite-element solid with the fragment's material, sheared
// sinusoidally at every fitted frequency, reproduces the input G', G'' within the fit's own rms
// error plus the discretisation error of the oscillatory test (measured here against the fitted
// series' exact G*).

#include "cases/common/calibration.h"
#include "continuum/parameters.h"
#include "measure.h"
#include "oscillatory_shear.h"

#include <deal.II/base/parameter_handler.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>

namespace
{
  using namespace cellmech::continuum;
  using cellmech::continuum::testing::measure;
  using cellmech::continuum::testing::sci;

  const std::filesystem::path source_dir = CELLMECH_SOURCE_DIR;

  /// The options the committed fragment was made with (the command line in its header).
  const cellmech::CalibrationOptions fragment_options{2, 0.3};

  cellmech::ModulusData
  input_data()
  {
    return cellmech::read_si_modulus_csv(source_dir / "cases/common/calibrated_bulk_input.csv",
                                         cellmech::particles::Units());
  }

  Material
  fragment_material()
  {
    dealii::ParameterHandler prm;
    Parameters::declare_parameters(prm);
    prm.parse_input((source_dir / "cases/common/calibrated_bulk.prm").string());
    Parameters parameters;
    parameters.parse_parameters(prm);
    return parameters.material;
  }
} // namespace

TEST(CalibratedBulk, FragmentIsTheFitOfItsData)
{
  const auto      calibration = cellmech::calibrate(input_data(), fragment_options);
  const Material  committed   = fragment_material();
  const Material &fit         = calibration.fit.material;
  EXPECT_EQ(committed.long_term_shear_modulus, fit.long_term_shear_modulus);
  EXPECT_EQ(committed.poisson_ratio, fit.poisson_ratio);
  ASSERT_EQ(committed.branches.size(), fit.branches.size());
  for (std::size_t k = 0; k < fit.branches.size(); ++k)
    {
      EXPECT_EQ(committed.branches[k].shear_modulus, fit.branches[k].shear_modulus) << k;
      EXPECT_EQ(committed.branches[k].relaxation_time, fit.branches[k].relaxation_time) << k;
    }
  EXPECT_NO_THROW(committed.validate(false));
  std::string branches;
  for (const auto &b : fit.branches)
    branches += " (" + sci(b.shear_modulus) + ", tau " + sci(b.relaxation_time) + ")";
  measure("calibrated bulk: G_inf " + sci(fit.long_term_shear_modulus) + ", " +
          std::to_string(fit.branches.size()) + " of " +
          std::to_string(calibration.fit.grid_branches) + " branches:" + branches +
          "; rel rms error of G* " + sci(calibration.fit.relative_rms_error));
}

TEST(CalibratedBulk, OscillatoryShearReproducesTheInputModulus)
{
  const cellmech::ModulusData data        = input_data();
  const auto                  calibration = cellmech::calibrate(data, fragment_options);

  // Homogeneous simple shear of one Q1 cell (oscillatory_shear.h, as in
  // OscillatoryShearRecoversComplexModulus).
  Parameters p;
  p.geometry.shape                      = "block";
  p.geometry.subdivisions               = {1, 1, 1};
  p.discretization.degree               = 1;
  p.material                            = fragment_material();
  p.linear_solver.solver                = "direct";
  p.time_integration.relative_tolerance = 1e-7;
  p.time_integration.absolute_tolerance = 1e-10;
  double tau_max                        = 0;
  for (const auto &b : p.material.branches)
    tau_max = std::max(tau_max, b.relaxation_time);
  const double gamma0 = 0.01;

  double discretisation = 0, sum_fe = 0, sum_fit = 0;
  for (std::size_t i = 0; i < data.frequency.size(); ++i)
    {
      const double omega = 2 * M_PI * data.frequency[i];
      // Start-up transients decay with the longest relaxation time (e^-12 after 12 of them).
      const double t_skip = std::max(2 * 2 * M_PI / omega, 12 * tau_max);
      const auto   fe =
          cellmech::continuum::testing::oscillatory_shear_modulus(p, omega, gamma0, t_skip);
      const std::complex<double> g_fe(fe.storage, fe.loss), g_fit = calibration.fitted[i],
                                                            g_data(data.storage[i], data.loss[i]);
      const double d = std::abs(g_fe - g_fit) / std::abs(g_fit);
      const double e = std::abs(g_fe - g_data) / std::abs(g_data);
      discretisation = std::max(discretisation, d);
      sum_fe += e * e;
      sum_fit += std::norm(g_fit - g_data) / std::norm(g_data);
      measure("calibrated bulk, f " + sci(data.frequency[i]) + ": G' data " + sci(g_data.real()) +
              " fit " + sci(g_fit.real()) + " FE " + sci(fe.storage) + "; G'' data " +
              sci(g_data.imag()) + " fit " + sci(g_fit.imag()) + " FE " + sci(fe.loss) +
              "; |FE - fit|/|fit| " + sci(d) + ", |FE - data|/|data| " + sci(e));
    }
  const double n       = static_cast<double>(data.frequency.size());
  const double rms_fe  = std::sqrt(sum_fe / n);
  const double rms_fit = std::sqrt(sum_fit / n);
  measure("calibrated bulk: rel rms error against the data: FE " + sci(rms_fe) + ", fit " +
          sci(rms_fit) + " (fit's own " + sci(calibration.fit.relative_rms_error) + "), FE - fit " +
          sci(rms_fe - rms_fit) + "; largest |FE - fit|/|fit| " + sci(discretisation));
  EXPECT_NEAR(rms_fit, calibration.fit.relative_rms_error, 1e-12);
  // The discretisation tolerance: time integration at rtol 1e-7 and the sinusoid fit over three
  // periods (space is exact for homogeneous shear on Q1). Measured: largest |FE - fit|/|fit|
  // 9.6e-7 (at f = 4); the tolerance is ten times that, rounded up.
  const double tolerance = 1e-5;
  EXPECT_LT(discretisation, tolerance);
  EXPECT_LE(rms_fe, calibration.fit.relative_rms_error + tolerance);
}
