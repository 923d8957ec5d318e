#include "tactex/experiment/goal_calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "tactex/common/error.h"
#include "tactex/geometry/table_pose.h"
#include "testing/execution_context.h"
#include "testing/expect_throws_message.h"
#include "testing/paths.h"

namespace tactex::experiment {
namespace {

const model::ObjectLibrary& Library() {
  static const model::ObjectLibrary library = model::ObjectLibrary::Default();
  return library;
}

const model::ObjectModel& Box() {
  static const model::ObjectModel box = Library().Load("box");
  return box;
}

TEST(GoalCalibrationTest, LevelTrialsAlternateTheSignOfOneAxis) {
  GoalCalibrationOptions options;
  options.trials_per_level = 4;
  const std::vector<Trial> trials = LevelTrials(Box(), GoalAxis::kTheta, 0.1, options);
  ASSERT_EQ(trials.size(), 4u);
  EXPECT_EQ(trials[0].id, "calibrate/box/theta/5.73deg/0");
  EXPECT_EQ(trials[3].group, "calibrate/box/theta/5.73deg");
  for (const Trial& trial : trials) {
    EXPECT_EQ(trial.suite, "calibrate");
    EXPECT_EQ(trial.kind, TrialKind::kCalibration);
    ASSERT_TRUE(trial.aim_error.has_value());
    EXPECT_EQ(trial.aim_error->x_m, 0.0);
    EXPECT_EQ(trial.aim_error->y_m, 0.0);
    EXPECT_EQ(trial.aim_error->theta_rad, trial.repetition % 2 == 0 ? 0.1 : -0.1);
    EXPECT_EQ(trial.seed, TrialSeed(options.seed, trial.id));
  }
  EXPECT_EQ(LevelTrials(Box(), GoalAxis::kX, 0.004, options)[1].id, "calibrate/box/x/4mm/1");
}

TEST(GoalCalibrationTest, BoxTrialsDrawErrorsInsideTheBoxFromTheirIds) {
  const GoalCalibrationOptions options;
  const model::GoalRegion box{.x_m = 0.004, .y_m = 0.02, .theta_rad = 0.1};
  const std::vector<Trial> trials = BoxTrials(Box(), box, 0, 200, options);
  ASSERT_EQ(trials.size(), 200u);
  EXPECT_EQ(trials[7].id, "calibrate/box/box-x4mm-y20mm-t5.73deg/7");
  double largest_x = 0.0;
  for (const Trial& trial : trials) {
    ASSERT_TRUE(trial.aim_error.has_value());
    EXPECT_LE(std::abs(trial.aim_error->x_m), box.x_m);
    EXPECT_LE(std::abs(trial.aim_error->y_m), box.y_m);
    EXPECT_LE(std::abs(trial.aim_error->theta_rad), box.theta_rad);
    largest_x = std::max(largest_x, std::abs(trial.aim_error->x_m));
  }
  EXPECT_GT(largest_x, 0.9 * box.x_m);  // Spread over the box, not bunched at its centre.
  // The same id draws the same error, whatever else is in the list.
  const std::vector<Trial> later = BoxTrials(Box(), box, 7, 3, options);
  EXPECT_EQ(later[0].id, trials[7].id);
  EXPECT_EQ(later[0].aim_error->y_m, trials[7].aim_error->y_m);
  // A symmetric object's θ stays 0: its goal ignores it.
  const model::ObjectModel can = Library().Load("can");
  for (const Trial& trial : BoxTrials(can, box, 0, 8, options)) {
    EXPECT_EQ(trial.aim_error->theta_rad, 0.0);
  }
  EXPECT_EQ(BoxTrials(can, box, 0, 1, options)[0].group, "calibrate/can/box-x4mm-y20mm");
}

TEST(GoalCalibrationTest, OptionsThatCannotMeasureAreRefused) {
  GoalCalibrationOptions options;
  EXPECT_NO_THROW(options.Validate());
  options.box_trials = 44;  // 44 of 44 lifted bounds the rate below at 94.9%.
  EXPECT_THROWS_MESSAGE(options.Validate(), Error,
                        "--box-trials 44 cannot show 95% lifted at 90% "
                        "confidence even if every grasp lifts; use at least "
                        "45");
  options.box_trials = 45;
  EXPECT_NO_THROW(options.Validate());
  options.levels_m = {0.002, 0.002};
  EXPECT_THROWS_MESSAGE(options.Validate(), Error,
                        "the x/y levels must be positive and increasing");
  options.levels_m = {0.002};
  options.levels_deg = {NAN};
  EXPECT_THROWS_MESSAGE(options.Validate(), Error, "the θ levels must be positive and increasing");
  options.levels_deg = {3};
  options.trials_per_level = 1;
  EXPECT_THROWS_MESSAGE(options.Validate(), Error, "--trials must be >= 2");
}

TEST(GoalCalibrationTest, ALevelFailsWhenItsGraspsShowARateBelowTheClaim) {
  const GoalCalibrationOptions options;  // 95% at 90% confidence.
  EXPECT_TRUE(LevelHolds(20, 20, options));
  EXPECT_TRUE(LevelHolds(18, 20, options));   // Upper bound 97.3%.
  EXPECT_FALSE(LevelHolds(17, 20, options));  // Upper bound 94.4%.
  EXPECT_TRUE(LevelHolds(17, 19, options));
  EXPECT_FALSE(LevelHolds(0, 0, options));  // Nothing in reach shows nothing.
  EXPECT_EQ(MostBoxFailures(options), 5);   // 195 of 200: lower bound 95.0%.
  GoalCalibrationOptions few = options;
  few.box_trials = 45;
  EXPECT_EQ(MostBoxFailures(few), 0);
}

TEST(GoalCalibrationTest, ToleranceYamlIsObjectYamlsLine) {
  EXPECT_EQ(ToleranceYaml({.x_m = 0.004, .y_m = 0.03, .theta_rad = 0.1}, /*symmetric=*/true),
            "tolerance: {x: 0.004, y: 0.03}");
  EXPECT_EQ(ToleranceYaml({.x_m = 0.0032, .y_m = 0.024, .theta_rad = geometry::DegToRad(4.8)},
                          /*symmetric=*/false),
            "tolerance: {x: 0.0032, y: 0.024, theta_deg: 4.8}");
}

// A whole calibration of the box in MuJoCo, small enough for a unit test: a 2 mm / 2° level
// that holds and an error far outside the box on each axis that cannot, then one box check
// at a looser claim (90% at 60% confidence, which 9 grasps can show).
TEST(GoalCalibrationTest, FindsWhereLiftingDropsAndChecksThatBoxAndResumesToTheSameResult) {
  const model::ObjectLibrary& library = Library();
  const Suite suite{.name = "calibrate", .seed = 5, .objects = {"box"}};
  const ExperimentRunner runner(suite, library, model::HandModel::LoadDefault(),
                                tactex::testing::CacheDir(), tactex::testing::SharedContext());
  GoalCalibrationOptions options;
  options.levels_m = {0.002, 0.2};
  options.levels_deg = {2, 90};
  options.trials_per_level = 2;
  options.box_trials = 9;
  options.lift_rate = 0.9;
  options.confidence = 0.6;
  options.seed = 5;
  GoalCalibrationRun run;
  run.run.jobs = 2;
  std::vector<nlohmann::json> lines;
  std::vector<std::string> phases;
  run.run.on_result = [&](const nlohmann::json& line) { lines.push_back(line); };
  run.on_phase = [&](std::string_view phase) { phases.emplace_back(phase); };
  const GoalCalibration first = CalibrateGoal(runner, "box", options, run);

  ASSERT_EQ(first.levels.size(), 6u);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_TRUE(first.levels[2 * axis].holds) << axis;
    EXPECT_FALSE(first.levels[2 * axis + 1].holds) << axis;
    EXPECT_FALSE(first.open[axis]);
  }
  EXPECT_EQ(first.limits[0], 0.002);
  EXPECT_EQ(first.limits[1], 0.002);
  EXPECT_DOUBLE_EQ(first.limits[2], geometry::DegToRad(2));
  ASSERT_EQ(first.checks.size(), 1u);
  EXPECT_EQ(first.checks[0].lifted, 9);
  EXPECT_TRUE(first.checks[0].holds);
  ASSERT_TRUE(first.region.has_value());
  EXPECT_EQ(first.region->y_m, 0.002);
  EXPECT_EQ(lines.size(), 12u + 9u);
  EXPECT_EQ(phases.size(), 3u);  // Two rounds of levels and a box.
  for (const nlohmann::json& line : lines) {
    EXPECT_EQ(line.at("suite"), "calibrate");
    EXPECT_TRUE(line.at("inside").is_null());
  }

  // Resumed from its own lines it runs nothing and decides the same.
  run.run.previous = lines;
  lines.clear();
  const GoalCalibration again = CalibrateGoal(runner, "box", options, run);
  EXPECT_TRUE(lines.empty());
  ASSERT_TRUE(again.region.has_value());
  EXPECT_EQ(again.region->x_m, first.region->x_m);
  EXPECT_EQ(again.checks[0].lifted, first.checks[0].lifted);
  EXPECT_EQ(again.levels.size(), first.levels.size());
}

}  // namespace
}  // namespace tactex::experiment
