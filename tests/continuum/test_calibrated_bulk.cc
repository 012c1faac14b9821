// The calibrated bulk (docs/bulk.md). cases/common/calibrated_bulk.prm is what
//   cellmech calibrate cases/common/calibrated_bulk_input.csv --output
//   cases/common/calibrated_bulk.prm
// wrote from the particle cytoskeleton's G'(f), G''(f); cases/common/calibrated_bulk_coupled.prm
// is the same fit with --min-relaxation-time 0.1 (20 windows of the coupled scenes) and
// --long-term-modulus lowest, the coupled cases' default bulk. Here each committed fragment is
// checked to be that fit of that data, the coupled cases' declared default to be the coupled
// fragment, and the finite-element solid with a fragment's material, sheared sinusoidally at every
// fitted frequency, reproduces the input G', G'' within the fit's own rms error plus the
// discretisation error of the oscillatory test (measured here against the fitted series' exact G*).

#include "cases/common/calibration.h"
#include "cases/common/coupled_cell.h"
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

  /// A committed fragment and the options it was made with (the command line in its header).
  struct Fragment
  {
    const char                  *file;
    cellmech::CalibrationOptions options;
  };
  const Fragment fragments[] = {{"calibrated_bulk.prm", {2, 0.3, 0}},
                                {"calibrated_bulk_coupled.prm", {2, 0.3, 0.1, true}}};

  /// The fragment's file, for gtest's and ctest's test names.
  [[maybe_unused]] void
  PrintTo(const Fragment &fragment, std::ostream *out)
  {
    *out << fragment.file;
  }

  class CalibratedBulk : public ::testing::TestWithParam<Fragment>
  {
  };

  cellmech::ModulusData
  input_data()
  {
    return cellmech::read_si_modulus_csv(source_dir / "cases/common/calibrated_bulk_input.csv",
                                         cellmech::particles::Units());
  }

  Material
  material_of(dealii::ParameterHandler &prm)
  {
    Parameters parameters;
    parameters.parse_parameters(prm);
    return parameters.material;
  }

  Material
  fragment_material(const char *file)
  {
    dealii::ParameterHandler prm;
    Parameters::declare_parameters(prm);
    prm.parse_input((source_dir / "cases/common" / file).string());
    return material_of(prm);
  }

  void
  expect_same_material(const Material &a, const Material &b)
  {
    EXPECT_EQ(a.long_term_shear_modulus, b.long_term_shear_modulus);
    EXPECT_EQ(a.poisson_ratio, b.poisson_ratio);
    EXPECT_EQ(a.bulk_modulus, b.bulk_modulus);
    ASSERT_EQ(a.branches.size(), b.branches.size());
    for (std::size_t k = 0; k < a.branches.size(); ++k)
      {
        EXPECT_EQ(a.branches[k].shear_modulus, b.branches[k].shear_modulus) << k;
        EXPECT_EQ(a.branches[k].relaxation_time, b.branches[k].relaxation_time) << k;
      }
  }
} // namespace

INSTANTIATE_TEST_SUITE_P(Fragments,
                         CalibratedBulk,
                         ::testing::ValuesIn(fragments),
                         [](const ::testing::TestParamInfo<Fragment> &info) {
                           return info.index == 0 ? std::string("Unconstrained")
                                                  : std::string("Coupled");
                         });

TEST_P(CalibratedBulk, FragmentIsTheFitOfItsData)
{
  const auto      calibration = cellmech::calibrate(input_data(), GetParam().options);
  const Material  committed   = fragment_material(GetParam().file);
  const Material &fit         = calibration.fit.material;
  expect_same_material(committed, fit);
  EXPECT_NO_THROW(committed.validate(false));
  for (const auto &b : fit.branches)
    EXPECT_GE(b.relaxation_time, GetParam().options.min_relaxation_time);
  std::string branches;
  for (const auto &b : fit.branches)
    branches += " (" + sci(b.shear_modulus) + ", tau " + sci(b.relaxation_time) + ")";
  measure(std::string(GetParam().file) + ": G_inf " + sci(fit.long_term_shear_modulus) + ", " +
          std::to_string(fit.branches.size()) + " of " +
          std::to_string(calibration.fit.grid_branches) + " branches:" + branches +
          "; rel rms error of G* " + sci(calibration.fit.relative_rms_error));
}

// The coupled cases declare the coupled fragment's material as their default bulk (values copied
// into cases/common/coupled_cell.cc, so that a scene needs no include for it).
TEST(CalibratedBulkDefault, CoupledCasesDefaultToTheCoupledFragment)
{
  for (const bool dish : {true, false})
    {
      dealii::ParameterHandler prm;
      cellmech::CoupledCellScene::declare_parameters(prm, dish);
      expect_same_material(material_of(prm), fragment_material("calibrated_bulk_coupled.prm"));
    }
}

TEST_P(CalibratedBulk, OscillatoryShearReproducesTheInputModulus)
{
  const cellmech::ModulusData data        = input_data();
  const auto                  calibration = cellmech::calibrate(data, GetParam().options);

  // Homogeneous simple shear of one Q1 cell (oscillatory_shear.h, as in
  // OscillatoryShearRecoversComplexModulus).
  Parameters p;
  p.geometry.shape                      = "block";
  p.geometry.subdivisions               = {1, 1, 1};
  p.discretization.degree               = 1;
  p.material                            = fragment_material(GetParam().file);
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
