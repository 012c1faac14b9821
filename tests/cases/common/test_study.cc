// `cellmech study` (cases/common/study.h): the Pareto front, the error definitions, the samples for
// a 5 % relative standard error, and what a study file expands to. Every expected value is worked
// out by hand in the comments.

#include "cases/common/errors.h"
#include "cases/common/study.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

#include "temporary_folder.h"

using namespace cellmech;

namespace
{
  constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();

  /// A study file in a fresh folder (StudyFile::read does not read the scene).
  class StudyFileRead : public cellmech::testing::TemporaryFolderTest
  {
  protected:
    StudyFileRead()
        : TemporaryFolderTest("study_read_")
    {
    }

    std::filesystem::path
    write_study(const std::string &text) const
    {
      const auto path = folder / "s.study";
      std::ofstream(path) << text;
      return path;
    }
  };
} // namespace


TEST(StudyPareto, DominatedPointsAreOffTheFront)
{
  // (cost, error): (1, 10) (2, 5) (3, 5) (4, 1) (5, 2): (3, 5) is beaten by (2, 5), (5, 2) by
  // (4, 1); the others trade cost for error.
  const auto front = pareto_front({1, 2, 3, 4, 5}, {10, 5, 5, 1, 2});
  EXPECT_EQ(front, (std::vector<bool>{true, true, false, true, false}));
}

TEST(StudyPareto, TiesAndExclusions)
{
  // Two identical points hide neither; a NaN error, a zero cost and an excluded point (the
  // reference: error 0, highest cost) are never on the front and hide nothing.
  EXPECT_EQ(pareto_front({1, 1}, {2, 2}), (std::vector<bool>{true, true}));
  EXPECT_EQ(pareto_front({1, 2, 0, 9}, {not_a_number, 3, 0.1, 0}, {false, false, false, true}),
            (std::vector<bool>{false, true, false, false}));
  EXPECT_THROW(pareto_front({1, 2}, {1}), std::invalid_argument);
  // Errors equal but for round-off (1e-12 of the largest): the dearer point is off the front.
  EXPECT_EQ(pareto_front({1, 2, 3}, {0.137 + 1e-13, 0.137, 1e-16}),
            (std::vector<bool>{true, false, true}));
}

TEST(StudyErrors, Definitions)
{
  const Estimate reference{4.0, 0.5, 3};
  EXPECT_DOUBLE_EQ(study_error(StudyErrorKind::absolute, 3.0, reference), 1.0);
  EXPECT_DOUBLE_EQ(study_error(StudyErrorKind::relative, 3.0, reference), 0.25);
  EXPECT_DOUBLE_EQ(study_error(StudyErrorKind::standard_errors, 3.0, reference), 2.0);
  // Undefined: relative to 0, in units of a standard error that is 0 or unknown.
  EXPECT_TRUE(std::isnan(study_error(StudyErrorKind::relative, 3.0, {0.0, 1.0, 2})));
  EXPECT_TRUE(std::isnan(study_error(StudyErrorKind::standard_errors, 3.0, {4.0, 0.0, 1})));
  EXPECT_TRUE(
      std::isnan(study_error(StudyErrorKind::standard_errors, 3.0, {4.0, not_a_number, 1})));
}

TEST(StudyErrors, RelativeL2OfCurves)
{
  // y = 2x against y_ref = x on [0, 1]: ||x|| relative to ||x|| is 1, exactly under the
  // trapezoidal rule on any points, since the integrands are proportional.
  EXPECT_NEAR(relative_l2_error({0, 0.5, 1}, {0, 1, 2}, {0, 1}, {0, 1}), 1.0, 1e-15);
  // The same curve, in reverse order (a retraction), on other points: 0.
  EXPECT_NEAR(relative_l2_error({1, 0.3, 0}, {1, 0.3, 0}, {0, 0.5, 1}, {0, 0.5, 1}), 0.0, 1e-15);
  // y = 1.1 against 1 on [0, 2], the curve's points outside the reference's range [0, 1] left
  // out: 0.1.
  EXPECT_NEAR(relative_l2_error({0, 0.5, 1, 2}, {1.1, 1.1, 1.1, 1.1}, {0, 1}, {1, 1}), 0.1, 1e-14);
  // Fewer than two points inside, a reference of zero: not defined.
  EXPECT_TRUE(std::isnan(relative_l2_error({5, 6}, {1, 1}, {0, 1}, {1, 1})));
  EXPECT_TRUE(std::isnan(relative_l2_error({0, 1}, {1, 1}, {0, 1}, {0, 0})));
  EXPECT_THROW(relative_l2_error({0, 1}, {1}, {0, 1}, {0, 1}), std::invalid_argument);
}

TEST(StudySamples, MeanAndStandardError)
{
  // 1, 2, 3: mean 2, sample standard deviation 1, standard error 1/sqrt(3).
  const Estimate e = estimate_of({1, 2, 3}, std::nullopt, true);
  EXPECT_EQ(e.n, 3u);
  EXPECT_DOUBLE_EQ(e.mean, 2.0);
  EXPECT_NEAR(e.se, 1 / std::sqrt(3.0), 1e-15);
  // One run: its own standard error, else 0 without seeds (deterministic), unknown with.
  EXPECT_DOUBLE_EQ(estimate_of({5}, 0.2, true).se, 0.2);
  EXPECT_DOUBLE_EQ(estimate_of({5}, std::nullopt, false).se, 0.0);
  EXPECT_TRUE(std::isnan(estimate_of({5}, std::nullopt, true).se));
  EXPECT_EQ(estimate_of({}, std::nullopt, true).n, 0u);
}

TEST(StudySamples, SamplesForFivePercent)
{
  // Relative SE 0.1 with 3 seeds: 3 (0.1 / 0.05)^2 = 12 seeds.
  EXPECT_EQ(samples_for_relative_error({10.0, 1.0, 3}, 0.05), 12.0);
  // 0.06 with 4: 4 * 1.44 = 5.76 -> 6; a negative mean counts by its size.
  EXPECT_EQ(samples_for_relative_error({-10.0, 0.6, 4}, 0.05), 6.0);
  // Already better than 5 %: at least one.
  EXPECT_EQ(samples_for_relative_error({10.0, 0.01, 3}, 0.05), 1.0);
  // A deterministic run: one; an unknown SE or a zero mean: not defined.
  EXPECT_EQ(samples_for_relative_error({10.0, 0.0, 1}, 0.05), 1.0);
  EXPECT_TRUE(std::isnan(samples_for_relative_error({10.0, not_a_number, 1}, 0.05)));
  EXPECT_TRUE(std::isnan(samples_for_relative_error({0.0, 1.0, 3}, 0.05)));
}

TEST_F(StudyFileRead, VariantsSeedsAndReference)
{
  const auto      path  = write_study(R"(scene = good.prm
vary Probe/Radius = 1 | 2
seeds Probe/Steps = 10 | 20
reference = radius_1
error work_nN_um = standard errors
error probe.csv: force_nN vs time = relative L2
cost = wall
)");
  const StudyFile study = StudyFile::read(path);
  ASSERT_TRUE(study.seeds);
  EXPECT_EQ(study.seeds->label, "steps");
  EXPECT_EQ(study.cost, "wall");
  ASSERT_EQ(study.observables.size(), 2u);
  EXPECT_EQ(study.observables[1].csv, "probe.csv");
  EXPECT_EQ(study.observables[1].y, "force_nN");
  EXPECT_EQ(study.observables[1].x, "time");

  const auto [runs, plan] = expand_study(study);
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[1].name, "radius_1__steps_20");
  EXPECT_EQ(runs[1].values, (std::vector<std::string>{"1", "20"}));
  EXPECT_EQ(runs[1].overrides.back(), (std::pair<std::string, std::string>{"Probe/Steps", "20"}));
  ASSERT_EQ(plan.variants.size(), 2u);
  EXPECT_EQ(plan.variants[1].name, "radius_2");
  EXPECT_EQ(plan.variants[1].runs, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(plan.reference, 0u);
}

TEST_F(StudyFileRead, ReferenceRunOfItsOwnAndStatedValues)
{
  const auto      path  = write_study(R"(scene = good.prm
vary Probe/Radius = 1 | 2
set Probe/Steps = 12
reference set Probe/Loading/Mode = sine
reference value peak_force_nN = 1 +- 0.1
error work_nN_um = relative
error peak_force_nN = standard errors
)");
  const StudyFile study = StudyFile::read(path);
  EXPECT_DOUBLE_EQ(*study.observables[1].value, 1.0);
  EXPECT_DOUBLE_EQ(*study.observables[1].value_se, 0.1);
  const auto [runs, plan] = expand_study(study);
  ASSERT_EQ(runs.size(), 3u); // the reference's run first
  EXPECT_EQ(runs[0].name, "reference");
  EXPECT_EQ(runs[0].overrides,
            (std::vector<std::pair<std::string, std::string>>{{"Probe/Steps", "12"},
                                                              {"Probe/Loading/Mode", "sine"}}));
  EXPECT_EQ(plan.reference, 0u);
  EXPECT_EQ(plan.variants[0].values, (std::vector<std::string>{""}));
}

TEST_F(StudyFileRead, BadInput)
{
  const auto fails = [&](const std::string &text, const std::string &message) {
    const auto path = write_study("scene = good.prm\nvary Probe/Radius = 1 | 2\n" + text);
    try
      {
        expand_study(StudyFile::read(path));
        ADD_FAILURE() << "accepted: " << text;
      }
    catch (const InputError &error)
      {
        EXPECT_NE(std::string(error.what()).find(message), std::string::npos) << error.what();
      }
  };
  fails("reference = radius_1\n", "no 'error RESULT");
  fails("error work_nN_um = absolute\n", "error work_nN_um: no reference");
  fails("reference = radius_3\nerror work_nN_um = absolute\n",
        "reference: 'radius_3' is not a variant of the study (its variants: radius_1, radius_2)");
  fails("reference = radius_1\nerror work_nN_um = squared\n", "expected 'absolute', 'relative'");
  fails("reference = radius_1\nerror work_nN_um = standard errors\n",
        "'standard errors' needs the reference's standard error");
  fails("reference = radius_1\nerror probe.csv: force_nN vs time = absolute\n",
        "a curve's error is 'relative L2'");
  fails("reference = radius_1\nerror work_nN_um = relative L2\n", "is the error of a curve");
  fails("reference value work_nN_um = abc\nerror work_nN_um = absolute\n",
        "expected 'NUMBER' or 'NUMBER +- SE'");
  fails("reference = radius_1\nreference set Probe/Steps = 3\nerror work_nN_um = absolute\n",
        "not both");
  fails("reference = radius_1\nseeds Probe/Radius = 1 | 2\nerror work_nN_um = absolute\n",
        "seeds Probe/Radius: also varied");
  fails("reference = radius_1\nseeds Probe/Steps = 1 | 1\nerror work_nN_um = absolute\n",
        "the value '1' appears twice");
  fails("reference = radius_1\nerror work_nN_um = absolute\ncost = money\n",
        "cost: expected 'cpu', 'wall' or 'solution'");
  fails("reference = radius_1\nerror work_nN_um = absolute\nstderr other = x\n",
        "stderr other: not a result of an 'error' line");
  fails("reference radius = 1\nerror work_nN_um = absolute\n", "cannot parse 'reference radius'");
  fails("repeat = 3\n", "known: scene, combine, vary, set, name, plot, curve, seeds, reference");
}
