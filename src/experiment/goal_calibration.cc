#include "tactex/experiment/goal_calibration.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <sstream>

#include "tactex/common/error.h"
#include "tactex/experiment/results.h"
#include "tactex/experiment/statistics.h"
#include "tactex/geometry/table_pose.h"

namespace tactex::experiment {
namespace {

constexpr GoalAxis kAxes[3] = {GoalAxis::kX, GoalAxis::kY, GoalAxis::kTheta};
// Grasps per batch of a box check.
constexpr int kBoxBatch = 50;

// "4mm", "2.5mm", "10deg": short and exact enough for an id.
std::string ErrorLabel(GoalAxis axis, double error) {
  char buffer[32];
  if (axis == GoalAxis::kTheta) {
    std::snprintf(buffer, sizeof(buffer), "%.3gdeg", geometry::RadToDeg(error));
  } else {
    std::snprintf(buffer, sizeof(buffer), "%.3gmm", 1000.0 * error);
  }
  return buffer;
}

std::string BoxLabel(const model::GoalRegion& box, bool symmetric) {
  std::string label =
      "box-x" + ErrorLabel(GoalAxis::kX, box.x_m) + "-y" + ErrorLabel(GoalAxis::kY, box.y_m);
  if (!symmetric) label += "-t" + ErrorLabel(GoalAxis::kTheta, box.theta_rad);
  return label;
}

Trial CalibrateTrial(const std::string& object, const std::string& group, int repetition,
                     const geometry::TablePose& error, uint64_t suite_seed) {
  Trial trial{.suite = std::string(kCalibrateSuite),
              .id = group + "/" + std::to_string(repetition),
              .group = group,
              .kind = TrialKind::kCalibration,
              .object = object,
              .aim_error = error,
              .repetition = repetition};
  trial.seed = TrialSeed(suite_seed, trial.id);
  return trial;
}

// Runs `trials` and returns their lines by id (those of an earlier run included).
std::map<std::string, nlohmann::json> RunPhase(const ExperimentRunner& runner,
                                               const std::vector<Trial>& trials,
                                               const GoalCalibrationRun& run) {
  std::map<std::string, nlohmann::json> lines;
  for (const nlohmann::json& line : FindResumePoint(trials, run.run.previous).lines) {
    lines[line.at("trial").at("id").get<std::string>()] = line;
  }
  RunOptions options = run.run;
  options.on_result = [&](const nlohmann::json& line) {
    lines[line.at("trial").at("id").get<std::string>()] = OutcomeOf(line);
    if (run.run.on_result) run.run.on_result(line);
  };
  runner.Run(trials, options);
  return lines;
}

struct Counts {
  int trials = 0;
  int lifted = 0;
  int infeasible = 0;
};

Counts Count(const std::vector<Trial>& trials, const std::map<std::string, nlohmann::json>& lines,
             std::array<int, 2>* lifted_by_sign, std::array<int, 2>* reached_by_sign) {
  Counts counts;
  for (const Trial& trial : trials) {
    const nlohmann::json& line = lines.at(trial.id);
    const bool feasible = line.value("feasible", true);
    const bool lifted = line.at("lifted").get<bool>();
    ++counts.trials;
    counts.infeasible += feasible ? 0 : 1;
    counts.lifted += lifted ? 1 : 0;
    if (lifted_by_sign != nullptr && feasible) {
      const int sign = trial.repetition % 2;
      ++(*reached_by_sign)[sign];
      (*lifted_by_sign)[sign] += lifted ? 1 : 0;
    }
  }
  return counts;
}

// The axes a failed box check blames: those whose outer half (|error| above half the box's
// extent) fails at least twice as often as their inner half, with at least two failures
// there. An axis that does not limit lifting fails as often in both halves.
std::array<bool, 3> Blame(const std::vector<Trial>& trials,
                          const std::map<std::string, nlohmann::json>& lines,
                          const model::GoalRegion& box, int axes) {
  const double extent[3] = {box.x_m, box.y_m, box.theta_rad};
  // [axis][outer?] = {failures, grasps in reach}
  std::array<std::array<std::array<int, 2>, 2>, 3> counts{};
  for (const Trial& trial : trials) {
    const nlohmann::json& line = lines.at(trial.id);
    if (!line.value("feasible", true)) continue;
    const bool failed = !line.at("lifted").get<bool>();
    const double error[3] = {trial.aim_error->x_m, trial.aim_error->y_m,
                             trial.aim_error->theta_rad};
    for (int axis = 0; axis < axes; ++axis) {
      auto& half = counts[axis][std::abs(error[axis]) > 0.5 * extent[axis] ? 1 : 0];
      half[0] += failed ? 1 : 0;
      half[1] += 1;
    }
  }
  std::array<bool, 3> blamed{};
  for (int axis = 0; axis < axes; ++axis) {
    const auto& [inner, outer] = counts[axis];
    if (outer[0] < 2 || outer[1] == 0) continue;
    const double inner_rate = inner[1] > 0 ? static_cast<double>(inner[0]) / inner[1] : 0.0;
    blamed[axis] = static_cast<double>(outer[0]) / outer[1] >= 2.0 * inner_rate;
  }
  return blamed;
}

// The one-sided bounds at c are the ends of the two-sided interval at 2c - 1.
double LowerBound(int lifted, int reached, const GoalCalibrationOptions& options) {
  return ClopperPearson(lifted, reached, 2.0 * options.confidence - 1.0).lower;
}
double UpperBound(int lifted, int reached, const GoalCalibrationOptions& options) {
  return ClopperPearson(lifted, reached, 2.0 * options.confidence - 1.0).upper;
}

}  // namespace

std::string_view GoalAxisName(GoalAxis axis) {
  switch (axis) {
    case GoalAxis::kX:
      return "x";
    case GoalAxis::kY:
      return "y";
    case GoalAxis::kTheta:
      return "theta";
  }
  return "unknown";
}

void GoalCalibrationOptions::Validate() const {
  const auto increasing = [](const std::vector<double>& levels) {
    if (levels.empty() || !(levels.front() > 0.0)) return false;
    for (size_t i = 1; i < levels.size(); ++i) {
      if (!(levels[i] > levels[i - 1])) return false;
    }
    return std::all_of(levels.begin(), levels.end(), [](double v) { return std::isfinite(v); });
  };
  if (!increasing(levels_m))
    TACTEX_THROW("calibrate: the x/y levels must be positive and increasing");
  if (!increasing(levels_deg))
    TACTEX_THROW("calibrate: the θ levels must be positive and increasing");
  if (trials_per_level < 2) {
    TACTEX_THROW("calibrate: --trials must be >= 2 (one grasp of each sign), got "
                 << trials_per_level);
  }
  if (!(lift_rate > 0.0 && lift_rate < 1.0)) {
    TACTEX_THROW("calibrate: the lift rate must be in (0, 1), got " << lift_rate);
  }
  if (!(confidence > 0.5 && confidence < 1.0)) {
    TACTEX_THROW("calibrate: the confidence must be in (0.5, 1), got " << confidence);
  }
  // n of n lifted bounds the rate below by (1 - c)^(1/n): fewer grasps can never show it.
  const int fewest = static_cast<int>(std::ceil(std::log(1.0 - confidence) / std::log(lift_rate)));
  if (box_trials < fewest) {
    TACTEX_THROW("calibrate: --box-trials " << box_trials << " cannot show " << 100.0 * lift_rate
                                            << "% lifted at " << 100.0 * confidence
                                            << "% confidence even if every grasp lifts; use at "
                                               "least "
                                            << fewest);
  }
  if (!(shrink > 0.0 && shrink < 1.0)) {
    TACTEX_THROW("calibrate: the shrink factor must be in (0, 1), got " << shrink);
  }
  if (max_checks < 1) TACTEX_THROW("calibrate: max checks must be >= 1, got " << max_checks);
}

bool LevelHolds(int lifted, int reached, const GoalCalibrationOptions& options) {
  return reached > 0 && UpperBound(lifted, reached, options) >= options.lift_rate;
}

int MostBoxFailures(const GoalCalibrationOptions& options) {
  int most = 0;
  while (most + 1 < options.box_trials &&
         LowerBound(options.box_trials - most - 1, options.box_trials, options) >=
             options.lift_rate) {
    ++most;
  }
  return most;
}

std::vector<Trial> LevelTrials(const model::ObjectModel& object, GoalAxis axis, double error,
                               const GoalCalibrationOptions& options) {
  const std::string group = std::string(kCalibrateSuite) + "/" + object.name + "/" +
                            std::string(GoalAxisName(axis)) + "/" + ErrorLabel(axis, error);
  std::vector<Trial> trials;
  for (int repetition = 0; repetition < options.trials_per_level; ++repetition) {
    const double signed_error = repetition % 2 == 0 ? error : -error;
    geometry::TablePose aim_error{0.0, 0.0, 0.0};
    switch (axis) {
      case GoalAxis::kX:
        aim_error.x_m = signed_error;
        break;
      case GoalAxis::kY:
        aim_error.y_m = signed_error;
        break;
      case GoalAxis::kTheta:
        aim_error.theta_rad = signed_error;
        break;
    }
    trials.push_back(CalibrateTrial(object.name, group, repetition, aim_error, options.seed));
  }
  return trials;
}

std::vector<Trial> BoxTrials(const model::ObjectModel& object, const model::GoalRegion& box,
                             int first, int count, const GoalCalibrationOptions& options) {
  const std::string group =
      std::string(kCalibrateSuite) + "/" + object.name + "/" + BoxLabel(box, object.symmetric);
  std::vector<Trial> trials;
  for (int repetition = first; repetition < first + count; ++repetition) {
    // The error comes from the trial's own id, so a resumed run draws the same one.
    const std::string id = group + "/" + std::to_string(repetition);
    std::mt19937_64 rng(DeriveSeed(TrialSeed(options.seed, id), 3));
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    const double x = box.x_m * unit(rng);
    const double y = box.y_m * unit(rng);
    const double theta = object.symmetric ? 0.0 : box.theta_rad * unit(rng);
    trials.push_back(CalibrateTrial(object.name, group, repetition, {x, y, theta}, options.seed));
  }
  return trials;
}

GoalCalibration CalibrateGoal(const ExperimentRunner& runner, const std::string& object_name,
                              const GoalCalibrationOptions& options,
                              const GoalCalibrationRun& run) {
  options.Validate();
  const model::ObjectModel& object = runner.object(object_name);
  GoalCalibration result;
  result.object = object.name;
  result.symmetric = object.symmetric;
  result.before = object.goal_region;
  const int axes = object.symmetric ? 2 : 3;
  std::vector<double> levels_rad;
  for (double deg : options.levels_deg) levels_rad.push_back(geometry::DegToRad(deg));
  const auto levels_of = [&](int axis) -> const std::vector<double>& {
    return kAxes[axis] == GoalAxis::kTheta ? levels_rad : options.levels_m;
  };

  // The axis search: a level of every axis still searching per round, so that the workers
  // share each round; an axis stops at its first level that does not hold.
  std::array<size_t, 3> next{0, 0, 0};
  std::array<bool, 3> searching{true, true, axes == 3};
  for (int round = 1; searching[0] || searching[1] || searching[2]; ++round) {
    std::vector<Trial> trials;
    std::vector<std::pair<int, std::vector<Trial>>> parts;
    std::string phase = "axes, round " + std::to_string(round) + ":";
    for (int axis = 0; axis < axes; ++axis) {
      if (!searching[axis]) continue;
      const double error = levels_of(axis)[next[axis]];
      parts.emplace_back(axis, LevelTrials(object, kAxes[axis], error, options));
      trials.insert(trials.end(), parts.back().second.begin(), parts.back().second.end());
      phase += " " + std::string(GoalAxisName(kAxes[axis])) + " ±" + ErrorLabel(kAxes[axis], error);
    }
    if (run.on_phase) run.on_phase(phase + " (" + std::to_string(trials.size()) + " grasps)");
    const std::map<std::string, nlohmann::json> lines = RunPhase(runner, trials, run);
    for (const auto& [axis, part] : parts) {
      LevelCount level{.axis = kAxes[axis], .error = levels_of(axis)[next[axis]]};
      const Counts counts = Count(part, lines, &level.lifted_by_sign, &level.reached_by_sign);
      level.trials = counts.trials;
      level.lifted = counts.lifted;
      level.infeasible = counts.infeasible;
      // Lifting drops where the grasps show a rate below the claim, not at one miss: an
      // object whose grasp lifts 97% of the time anywhere would otherwise stop at random.
      level.holds = LevelHolds(level.lifted, level.reached(), options);
      result.levels.push_back(level);
      if (!level.holds) {
        searching[axis] = false;
        continue;
      }
      result.limits[axis] = level.error;
      if (++next[axis] == levels_of(axis).size()) {
        result.open[axis] = true;
        searching[axis] = false;
      }
    }
  }
  std::stable_sort(result.levels.begin(), result.levels.end(),
                   [](const LevelCount& a, const LevelCount& b) { return a.axis < b.axis; });
  for (int axis = 0; axis < axes; ++axis) {
    if (result.limits[axis] == 0.0) return result;  // Not even the smallest error lifts.
  }

  // The box of the limits, checked whole and shrunk until it holds.
  model::GoalRegion box{.x_m = result.limits[0],
                        .y_m = result.limits[1],
                        .theta_rad = axes == 3 ? result.limits[2] : result.before.theta_rad};
  // A check with more failures than this stops, so that a box far from holding costs a
  // batch, not box_trials grasps.
  const int most_failures = MostBoxFailures(options);
  const int batch = std::min(options.box_trials, kBoxBatch);
  for (int check = 1; check <= options.max_checks; ++check) {
    // In batches; grasps out of reach say nothing of the region, so more are drawn until
    // box_trials are in reach, up to twice as many in all.
    std::vector<Trial> trials;
    std::map<std::string, nlohmann::json> lines;
    Counts counts;
    while (counts.trials - counts.infeasible < options.box_trials &&
           counts.trials < 2 * options.box_trials &&
           counts.trials - counts.infeasible - counts.lifted <= most_failures) {
      const int count = std::min({batch, options.box_trials - (counts.trials - counts.infeasible),
                                  2 * options.box_trials - counts.trials});
      const std::vector<Trial> more = BoxTrials(object, box, counts.trials, count, options);
      if (run.on_phase) {
        run.on_phase("box " + std::to_string(check) + ": " +
                     BoxLabel(box, object.symmetric).substr(4) + ", grasps " +
                     std::to_string(counts.trials) + "-" +
                     std::to_string(counts.trials + count - 1));
      }
      lines.merge(RunPhase(runner, more, run));
      trials.insert(trials.end(), more.begin(), more.end());
      counts = Count(trials, lines, nullptr, nullptr);
    }
    BoxCheck result_check{.box = box,
                          .trials = counts.trials,
                          .lifted = counts.lifted,
                          .infeasible = counts.infeasible};
    if (result_check.reached() > 0) {
      result_check.lower_bound = LowerBound(counts.lifted, result_check.reached(), options);
    }
    result_check.holds = result_check.lower_bound >= options.lift_rate;
    result.checks.push_back(result_check);
    if (result_check.holds) {
      result.region = box;
      break;
    }
    const std::array<bool, 3> blamed = Blame(trials, lines, box, axes);
    const bool any = blamed[0] || blamed[1] || blamed[2];
    if (!any || blamed[0]) box.x_m *= options.shrink;
    if (!any || blamed[1]) box.y_m *= options.shrink;
    if (axes == 3 && (!any || blamed[2])) box.theta_rad *= options.shrink;
  }
  return result;
}

std::string ToleranceYaml(const model::GoalRegion& region, bool symmetric) {
  std::ostringstream out;
  out.precision(4);
  out << "tolerance: {x: " << region.x_m << ", y: " << region.y_m;
  if (!symmetric) out << ", theta_deg: " << geometry::RadToDeg(region.theta_rad);
  out << "}";
  return out.str();
}

}  // namespace tactex::experiment
