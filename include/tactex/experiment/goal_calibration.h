#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tactex/experiment/runner.h"
#include "tactex/experiment/suite.h"
#include "tactex/model/object_model.h"

namespace tactex::experiment {

/// An axis of a goal region.
enum class GoalAxis { kX, kY, kTheta };
std::string_view GoalAxisName(GoalAxis axis);  ///< "x", "y", "theta".

/// How `tactex calibrate` measures a goal region (docs/objects.md, "Calibrating a goal
/// region"): first each axis alone, at increasing errors of either sign, level by level, to
/// find where lifting drops; then the box of those limits as a whole, with errors drawn
/// uniformly inside it, shrunk until a box holds the claim with the stated confidence. True
/// poses are drawn from the high prior (5 cm, 5 cm, 30°), where final grasps happen.
struct GoalCalibrationOptions {
  /// The errors tried along x and along y alone (metres), in increasing order.
  /// An axis stops at its first level that does not hold.
  std::vector<double> levels_m = {0.001, 0.002, 0.003, 0.004, 0.005, 0.006, 0.008, 0.010,
                                  0.012, 0.015, 0.020, 0.025, 0.030, 0.040, 0.050, 0.070};
  /// The errors tried along θ alone (degrees), in increasing order; unused for a symmetric
  /// object, whose goal ignores θ.
  std::vector<double> levels_deg = {1, 2, 3, 4, 6, 8, 10, 12, 15, 20, 25, 30};
  /// Grasps per level, alternately +error and −error.
  int trials_per_level = 20;
  /// Grasps in reach per check of a whole box (more are drawn for those out of reach, up to
  /// twice as many in all). They run in batches of 50, and a check stops after the batch in
  /// which its failures passed the most that could still hold the claim.
  int box_trials = 200;
  /// The claim a box must hold: at least this share of the grasps aimed inside it lift...
  double lift_rate = 0.95;
  /// ...at this one-sided confidence: the Clopper–Pearson lower bound of its lift rate at
  /// `confidence` is at least `lift_rate`. A level holds unless its grasps show lifting
  /// below `lift_rate` at that confidence (the upper bound is below it: with 20 grasps, 3
  /// or more failed); an axis's limit is its largest level below the first that does not.
  double confidence = 0.9;
  /// A box that fails its check is scaled by this and checked again: on the axes its
  /// failures blame (those whose outer half fails at least twice as often as their inner
  /// half, with two failures or more there), or on every axis when they blame none...
  double shrink = 0.8;
  /// ...up to this many checks in all.
  int max_checks = 10;
  uint64_t seed = 1;  ///< Each trial's seed derives from it and the trial's id.

  /// @throws tactex::Error naming the first option out of its range.
  void Validate() const;
};

/// One level of one axis: grasps aimed at that error along that axis alone.
struct LevelCount {
  GoalAxis axis = GoalAxis::kX;
  double error = 0.0;  ///< Metres, or radians for θ; tried as +error and −error.
  int trials = 0;
  int lifted = 0;
  int infeasible = 0;                    ///< Out of the arm's reach: counted in no rate.
  std::array<int, 2> lifted_by_sign{};   ///< [+error, −error].
  std::array<int, 2> reached_by_sign{};  ///< Grasps in reach, [+error, −error].
  bool holds = false;
  int reached() const { return trials - infeasible; }
};

/// One check of a whole box: grasps aimed with errors drawn uniformly inside it.
struct BoxCheck {
  model::GoalRegion box;
  int trials =
      0;  ///< Run: fewer than box_trials when it stopped early, more with grasps out of reach.
  int lifted = 0;
  int infeasible = 0;
  double lower_bound = 0.0;  ///< One-sided Clopper–Pearson at the options' confidence.
  bool holds = false;
  int reached() const { return trials - infeasible; }
};

/// What `tactex calibrate` measured for one object.
struct GoalCalibration {
  std::string object;
  bool symmetric = false;
  model::GoalRegion before;        ///< The region object.yaml gave.
  std::vector<LevelCount> levels;  ///< Axis by axis, each in increasing error.
  /// Per axis (x, y, θ): its limit; 0 when its first level failed (then no box is checked).
  std::array<double, 3> limits{};
  /// Per axis: every level held, so its limit is at least the largest level tried.
  std::array<bool, 3> open{};
  std::vector<BoxCheck> checks;
  /// The first box that held; empty when none did.
  std::optional<model::GoalRegion> region;
};

/// Whether a level whose `reached` grasps in reach lifted `lifted` times holds: unless the
/// one-sided upper Clopper–Pearson bound of its rate at options.confidence is below
/// options.lift_rate (20 grasps: 18 lifted hold, 17 do not).
bool LevelHolds(int lifted, int reached, const GoalCalibrationOptions& options);

/// The most failures among options.box_trials grasps in reach that still hold the claim
/// (200 grasps at 95% and 90% confidence: 5).
int MostBoxFailures(const GoalCalibrationOptions& options);

/// The trials of one level ("calibrate/<object>/<axis>/<error>/<repetition>", e.g.
/// "calibrate/can/x/4mm/7"): `error` (metres, or radians for θ) along `axis` alone, its sign
/// alternating with the repetition, + first.
std::vector<Trial> LevelTrials(const model::ObjectModel& object, GoalAxis axis, double error,
                               const GoalCalibrationOptions& options);

/// Repetitions `first` … `first + count − 1` of one box check
/// ("calibrate/<object>/box-x4mm-y25mm/<repetition>"): errors uniform inside `box` (θ left at
/// 0 for a symmetric object), each drawn from its trial's seed.
std::vector<Trial> BoxTrials(const model::ObjectModel& object, const model::GoalRegion& box,
                             int first, int count, const GoalCalibrationOptions& options);

/// How CalibrateGoal runs its trials.
struct GoalCalibrationRun {
  /// jobs, earlier lines to skip (a resumed run) and the callbacks, as ExperimentRunner::Run.
  RunOptions run;
  /// Hears of each phase before its trials start ("axes: 760 grasps", "box 1: ...").
  std::function<void(std::string_view phase)> on_phase;
};

/// Measures `object`'s goal region on `runner` (which must hold the object): the axis search,
/// then box checks from the box of the axes' limits, shrinking it until one holds.
/// Deterministic in the options and the trials' ids: a resumed run decides as the whole one.
/// @throws tactex::Error as ExperimentRunner::Run, or for invalid options.
GoalCalibration CalibrateGoal(const ExperimentRunner& runner, const std::string& object,
                              const GoalCalibrationOptions& options, const GoalCalibrationRun& run);

/// The `goal:` tolerance line of object.yaml for `region` ("tolerance: {x: 0.004, y: 0.025}",
/// θ in degrees, none for a symmetric object).
std::string ToleranceYaml(const model::GoalRegion& region, bool symmetric);

}  // namespace tactex::experiment
