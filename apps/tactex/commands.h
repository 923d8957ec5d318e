#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tactex/experiment/episode.h"
#include "tactex/experiment/goal_calibration.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/planning/risk.h"

namespace tactex::cli {

/// `tactex objects`: lists the objects, their WRTs and goal tolerances; with --check, what
/// in each loads without a word but fails in episodes (experiment::CheckObject).
struct ObjectsOptions {
  std::vector<std::filesystem::path> extra_roots;  ///< --path DIR, searched after data/objects.
  std::optional<std::string> json_path;            ///< --json FILE|-
  std::optional<std::string> object;               ///< --object NAME: only this one.
  bool check = false;  ///< --check: warn of mistakes that load silently.
  int pushes = 0;      ///< --pushes N: with --check, N aims per WRT in MuJoCo.
};
int RunObjects(const ObjectsOptions& options);

/// `tactex simulate`: one action in a simulated world.
struct SimulateOptions {
  std::vector<std::filesystem::path> extra_roots;
  std::string object;
  std::string wrt;
  geometry::TablePose true_pose;
  std::optional<geometry::TablePose> at;  ///< ŵ; the true pose when absent.
  bool lift = false;
  uint64_t seed = 1;
  std::string world = "mujoco";  ///< --world mujoco|geometric
  std::string wrist = "on";      ///< --wrist on|off
  std::vector<std::string> world_options;  ///< --world-option KEY=VALUE, repeatable
  std::optional<std::string> json_path;
};
int RunSimulate(const SimulateOptions& options);

/// `tactex pushes`: how often each WRT pushes the object when aimed at the prior's mean
/// while the object lies where the prior puts it (docs/objects.md, "Pushes by WRT").
struct PushesOptions {
  std::vector<std::filesystem::path> extra_roots;
  std::string object;
  std::vector<std::string> wrts;  ///< --wrt NAME (repeatable): empty for every WRT.
  int aims = 200;
  std::string uncertainty = "high";
  uint64_t seed = 1;
  std::string world = "mujoco";
  std::string wrist = "on";  ///< --wrist on|off
  std::vector<std::string> world_options;  ///< --world-option KEY=VALUE, repeatable
  std::optional<std::string> json_path;
};
int RunPushes(const PushesOptions& options);

/// `tactex episode`: one tactile localization and grasp episode in a simulated world.
struct EpisodeOptions {
  std::vector<std::filesystem::path> extra_roots;
  std::string object;
  std::string strategy = "rrg-goal";
  int depth = 1;
  std::string uncertainty = "high";
  double target_success = 0.9;
  uint64_t seed = 1;
  std::string world = "mujoco";  ///< --world mujoco|geometric
  std::string belief = "fixed";  ///< --belief fixed|adaptive
  std::string aim = "map";       ///< --aim map|goal-mass|local-mean
  std::string contact_motion = "bump";  ///< --contact-motion bump|push
  /// --nominal-noise RATIO (planning::LookaheadConfig::nominal_noise_ratio).
  double nominal_noise = planning::LookaheadConfig{}.nominal_noise_ratio;
  std::string pad_contact = "face";  ///< --pad-contact face|centre
  std::string wrist = "on";      ///< --wrist on|off
  std::vector<std::string> world_options;  ///< --world-option KEY=VALUE, repeatable
  std::vector<std::string> estimator_options;  ///< --estimator-option KEY=VALUE, repeatable
  std::vector<std::string> planner_options;    ///< --planner-option KEY=VALUE, repeatable
  std::optional<std::string> json_path;
  bool record_view = false;  ///< --record-view: the JSON gets what `tactex view` draws.
};
int RunEpisode(const EpisodeOptions& options);

/// `tactex diagnose`: whether the object's WRTs are informative enough (the paper, III-D).
struct DiagnoseOptions {
  std::vector<std::filesystem::path> extra_roots;
  std::string object;
  std::optional<std::string> json_path;
};
int RunDiagnose(const DiagnoseOptions& options);

/// `tactex experiment`: runs a suite of trials into a results folder (docs/experiments.md).
struct ExperimentOptions {
  std::vector<std::filesystem::path> extra_roots;
  std::string suite;
  std::vector<std::string> objects;     ///< --objects a,b: empty for the suite's own.
  std::vector<std::string> strategies;  ///< --strategies a,b: empty for the suite's own.
  std::optional<int> trials;            ///< --trials N per group.
  int jobs = 1;
  std::optional<std::string> out;  ///< --out DIR; results/<suite> when absent.
  uint64_t seed = 1;
  bool resume = false;
  std::string shard = "0/1";
  std::vector<std::string> only;  ///< --trial ID,...: rerun these trials alone.
  std::string world = "mujoco";   ///< --world mujoco|geometric
  std::string belief = "fixed";   ///< --belief fixed|adaptive
  std::string aim = "map";        ///< --aim map|goal-mass|local-mean
  std::string contact_motion = "bump";  ///< --contact-motion bump|push
  /// --nominal-noise RATIO (planning::LookaheadConfig::nominal_noise_ratio).
  double nominal_noise = planning::LookaheadConfig{}.nominal_noise_ratio;
  std::string pad_contact = "face";  ///< --pad-contact face|centre
  std::string wrist = "on";       ///< --wrist on|off
  std::vector<std::string> world_options;  ///< --world-option KEY=VALUE, repeatable
  std::vector<std::string> estimator_options;  ///< --estimator-option KEY=VALUE, repeatable
  std::vector<std::string> planner_options;    ///< --planner-option KEY=VALUE, repeatable
};
int RunExperiment(const ExperimentOptions& options);

/// `tactex calibrate`: measures an object's goal region in MuJoCo (docs/objects.md,
/// "Calibrating a goal region") into a results folder, and prints (or writes) its tolerance.
struct CalibrateOptions {
  std::vector<std::filesystem::path> extra_roots;
  std::string object;
  int trials = 20;                 ///< --trials: grasps per level of an axis.
  int box_trials = 200;            ///< --box-trials: grasps per check of a whole box.
  std::vector<double> levels_mm;   ///< --levels-mm: the x/y errors tried; empty for the defaults.
  std::vector<double> levels_deg;  ///< --levels-deg: the θ errors tried; empty for the defaults.
  int jobs = 1;
  std::optional<std::string> out;  ///< --out DIR; results/calibrate/<object> when absent.
  uint64_t seed = 1;
  bool resume = false;
  bool write = false;  ///< --write: replace the tolerance line of the object's object.yaml.
  std::vector<std::string> world_options;  ///< --world-option KEY=VALUE, repeatable
  std::optional<std::string> json_path;
};
int RunCalibrate(const CalibrateOptions& options);

/// The goal calibration's options from `calibrate`'s and `synthesize`'s flags: grasps per
/// level and per box check, the seed, and the errors tried (millimetres and degrees; empty
/// for the defaults). @throws tactex::Error as GoalCalibrationOptions::Validate.
experiment::GoalCalibrationOptions CalibrationFromFlags(int trials_per_level, int box_trials,
                                                        uint64_t seed,
                                                        const std::vector<double>& levels_mm,
                                                        const std::vector<double>& levels_deg);

/// `tactex synthesize`: an object folder from a mesh alone: convex parts (HACD), a goal grasp
/// chosen among sampled candidates by its lift rate in MuJoCo, its region calibrated
/// (docs/objects.md, "Synthesizing an object").
struct SynthesizeOptions {
  std::filesystem::path mesh;  ///< --mesh FILE (OBJ, STL or PLY), z up, m.
  double mass_kg = 0.0;        ///< --mass KG
  double friction = 0.8;       ///< --friction MU
  bool symmetric = false;      ///< --symmetric: a body of revolution about z (the goal ignores θ).
  std::optional<std::filesystem::path> convex_parts;  ///< --convex-parts FILE: else HACD's.
  std::filesystem::path out;  ///< --out DIR: new or empty; its name is the object's.
  int jobs = 1;
  uint64_t seed = 1;
  int screen_trials = 24;          ///< --screen-trials: grasps per goal candidate.
  int calibration_trials = 20;     ///< --trials: grasps per level of the calibration's axes.
  int box_trials = 200;            ///< --box-trials: grasps per check of a whole box.
  std::vector<double> levels_mm;   ///< --levels-mm: calibration's x/y errors; empty: defaults.
  std::vector<double> levels_deg;  ///< --levels-deg: calibration's θ errors; empty: defaults.
  int push_aims = 20;  ///< --push-aims: push survey per information candidate; 0: none chosen.
};
int RunSynthesize(const SynthesizeOptions& options);

/// --aim: "map", "goal-mass" or "local-mean" (planning::AimRule). @throws tactex::Error for
/// anything else.
using planning::ParseAimRule;

/// --contact-motion: "bump" or "push" (estimation::ContactMotion).
/// @throws tactex::Error for anything else.
estimation::ContactMotion ParseContactMotion(const std::string& text);

/// --pad-contact: true for "face" (ObservationModelConfig::pad_contact_on_face on), false
/// for "centre". @throws tactex::Error for anything else.
bool ParsePadContact(const std::string& text);

/// --belief: true for "adaptive" (FilterConfig::adaptive_grid on), false for "fixed".
/// @throws tactex::Error for anything else.
bool ParseBeliefKind(const std::string& text);

/// --wrist: true for "on" (the hand's wrist force/torque sensor), false for "off" (the
/// paper's hand). @throws tactex::Error for anything else.
bool ParseWristSensing(const std::string& text);

/// --world-option, --estimator-option and --planner-option KEY=VALUE (repeatable): a JSON
/// object of config fields (experiment::ApplyWorldOptions and its kin), KEY a field's dotted
/// path (wrist.force_threshold_n) and VALUE JSON (5, true, [1,2,3]) or else a bare string (an
/// enum's name).
/// @throws tactex::Error for a setting without '=' or with an empty key part.
nlohmann::json ParseOptionSettings(const std::vector<std::string>& settings);

/// The --world-option settings read over `config`'s world (experiment::ApplyWorldOptions)
/// and the result checked. @throws tactex::Error "--world-option: ..." naming the field.
void ApplyWorldOptionFlags(const std::vector<std::string>& settings,
                           experiment::EpisodeConfig* config);

/// The --estimator-option and --planner-option settings read over `config`'s filter and
/// lookahead (experiment::ApplyCheckedEstimatorOptions and ApplyCheckedPlannerOptions).
/// @throws tactex::Error "--estimator-option: ..." or "--planner-option: ..." naming the field.
void ApplyModelOptionFlags(const std::vector<std::string>& estimator_settings,
                           const std::vector<std::string>& planner_settings,
                           experiment::EpisodeConfig* config);

}  // namespace tactex::cli
