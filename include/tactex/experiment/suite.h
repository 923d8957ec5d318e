#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tactex/experiment/episode.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/planning/policy.h"

namespace tactex::experiment {

/// The configuration every trial starts from: the library's defaults. An episode trial sets
/// its strategy, depth, prior, target success and seed over it (Trial::EpisodeConfigFor), a
/// timing trial its depth, prior and seed; the results manifest records it whole.
EpisodeConfig BaseTrialConfig();

/// What a trial does, and so which fields of its result line carry the outcome.
enum class TrialKind {
  kEpisode,      ///< A whole episode (EpisodeRunner::Run): figures 4, 5 and 6.
  kCalibration,  ///< One goal grasp aimed at a chosen pose error, lifted in MuJoCo.
  kTiming,       ///< One timed first-action selection or filter update.
};
std::string_view TrialKindName(TrialKind kind);  ///< "episode", "calibration", "timing".

/// What a timing trial measures.
enum class TimingMeasure {
  kSelect,           ///< RRG-Info's first action from the prior, at `depth`.
  kUpdateContact,    ///< Filter::Update of the prior with an observation that touched.
  kUpdateNoContact,  ///< Filter::Update of the prior with one that touched nothing.
};
/// "select", "update-contact", "update-no-contact".
std::string_view TimingMeasureName(TimingMeasure measure);

/// One trial of a suite. Its `id` is its identity: the same id under the same suite seed is
/// the same trial (same seed, same result) whatever else the suite holds, however it is
/// sharded and on however many workers it runs.
struct Trial {
  std::string suite;  ///< The suite that defines it ("fig5"), also inside "all".
  /// "<suite>/<object>/<strategy label>/t<target>/<repetition>" for episodes
  /// ("fig5/can/rrg-info-d2/t0.90/17"), "goal-calibration/<object>/inside|outside/<rep>",
  /// "timing/<object>/select-d<depth>|update-contact|update-no-contact/<rep>".
  std::string id;
  /// The trial's group: its id without the repetition ("fig5/can/rrg-info-d2/t0.90").
  std::string group;
  int index = 0;  ///< Position in the suite's whole list (what --shard counts).
  TrialKind kind = TrialKind::kEpisode;
  std::string object;
  /// Episodes and select timings; empty otherwise.
  std::optional<planning::Strategy> strategy;
  std::optional<int> depth;                        ///< RRG-Info's depth (episodes, select timings).
  std::optional<std::string> uncertainty;          ///< "low" or "high" (episodes, timings).
  std::optional<double> target_success;            ///< Episodes only.
  bool inside = false;                             ///< Calibration: aimed inside the goal region.
  /// Calibration with a chosen error (`tactex calibrate`): the aim's error in the settled
  /// object's frame (in the world's axes, θ unused, for a symmetric object), with the true
  /// pose drawn from the high prior. Empty for goal-calibration's drawn errors (`inside`).
  std::optional<geometry::TablePose> aim_error;
  TimingMeasure measure = TimingMeasure::kSelect;  ///< Timing only.
  int repetition = 0;
  uint64_t seed = 0;  ///< TrialSeed(suite seed, id).

  /// "open-loop", "rrg-goal", "rrg-info-d2", "rrg-info-entropy"; empty without a strategy.
  std::string strategy_label() const;
  /// The episode this trial runs (kEpisode): the library defaults with its strategy, depth,
  /// prior, target success and seed, the same config `tactex episode` builds from those flags.
  /// @throws tactex::Error for a trial of another kind.
  EpisodeConfig EpisodeConfigFor() const;
};

/// What to run.
struct SuiteOptions {
  std::string name;  ///< fig4, fig5, fig6, timing, goal-calibration or all.
  /// Restricts the suite to these objects; empty for the suite's own. Each must be in
  /// `available_objects` of MakeSuite.
  std::vector<std::string> objects;
  /// Restricts episode trials to these strategy labels ("rrg-goal", "rrg-info-d2"; a bare
  /// "rrg-info" means every depth); empty for all. Trials without a strategy are kept.
  std::vector<std::string> strategies;
  /// Trials per group (per bar of a figure, per side of a calibration, per timing measure);
  /// empty for the suite's default (100 for figures, 50 for calibration, 5 for timing).
  std::optional<int> trials;
  uint64_t seed = 1;
  /// Only the trials with these ids (rerunning single trials); empty for all. Each must be
  /// in the list the other options give.
  std::vector<std::string> only;
  /// The simulator every trial runs in (not part of a trial's id or seed).
  world::WorldKind world = world::WorldKind::kMujoco;
  /// Whether every trial's filter uses the adaptive belief (FilterConfig::adaptive_grid), or
  /// the paper's fixed grid (not part of a trial's id or seed).
  bool adaptive_belief = false;
  /// Whether the hand has its wrist force/torque sensor (EpisodeConfig::SetWristSensing), or
  /// is the paper's (not part of a trial's id or seed).
  bool wrist_sensing = true;
  /// Fields of every trial's world options set over the defaults (ApplyWorldOptions): the
  /// world's physics changes, the estimator's does not (not part of a trial's id or seed).
  nlohmann::json world_options = nlohmann::json::object();
  /// Where every episode aims its final grasp (EpisodeConfig::aim; not part of a trial's id
  /// or seed).
  planning::AimRule aim = planning::AimRule::kMap;
  /// What every filter's transition model predicts of a contact
  /// (estimation::TransitionModelConfig::contact_motion; not part of a trial's id or seed).
  estimation::ContactMotion contact_motion = estimation::ContactMotion::kBump;
  /// The noise the search expects of an action's readings
  /// (planning::LookaheadConfig::nominal_noise_ratio; not part of a trial's id or seed).
  double nominal_noise_ratio = planning::LookaheadConfig{}.nominal_noise_ratio;
  /// Whether every estimator reads a pad's touch anywhere on its face
  /// (estimation::ObservationModelConfig::pad_contact_on_face; not part of a trial's id or
  /// seed).
  bool pad_contact_on_face = estimation::ObservationModelConfig{}.pad_contact_on_face;
  /// Fields of every trial's filter config set over the above (ApplyCheckedEstimatorOptions):
  /// the estimator's models change, the world does not (not part of a trial's id or seed).
  nlohmann::json estimator_options = nlohmann::json::object();
  /// Fields of every trial's lookahead config set over the above (ApplyCheckedPlannerOptions;
  /// not part of a trial's id or seed).
  nlohmann::json planner_options = nlohmann::json::object();
};

/// A suite's trial list. Repetitions are the outer loop, so that every group fills at the
/// same pace; each repetition's block of groups is rotated by one more than the last, so
/// that every shard gets a share of every group.
struct Suite {
  std::string name;
  uint64_t seed = 1;
  std::vector<std::string> objects;     ///< The objects its trials use, sorted.
  std::vector<std::string> strategies;  ///< The strategy labels of its episode trials.
  std::optional<int> trials_per_group;  ///< As asked (SuiteOptions::trials).
  std::vector<std::string> only;        ///< As asked (SuiteOptions::only).
  world::WorldKind world = world::WorldKind::kMujoco;  ///< As asked (SuiteOptions::world).
  bool adaptive_belief = false;  ///< As asked (SuiteOptions::adaptive_belief).
  bool wrist_sensing = true;     ///< As asked (SuiteOptions::wrist_sensing).
  nlohmann::json world_options = nlohmann::json::object();  ///< SuiteOptions::world_options.
  planning::AimRule aim = planning::AimRule::kMap;  ///< As asked (SuiteOptions::aim).
  /// As asked (SuiteOptions::contact_motion).
  estimation::ContactMotion contact_motion = estimation::ContactMotion::kBump;
  /// As asked (SuiteOptions::nominal_noise_ratio).
  double nominal_noise_ratio = planning::LookaheadConfig{}.nominal_noise_ratio;
  /// As asked (SuiteOptions::pad_contact_on_face).
  bool pad_contact_on_face = estimation::ObservationModelConfig{}.pad_contact_on_face;
  nlohmann::json estimator_options = nlohmann::json::object();  ///< SuiteOptions'.
  nlohmann::json planner_options = nlohmann::json::object();    ///< SuiteOptions'.
  /// The trials, in list order. Each one's `index` is its position in the whole list, which
  /// is its position here unless `only` picked some.
  std::vector<Trial> trials;
};

/// The suite name of `tactex calibrate`'s trials in result lines and trial ids (not a suite
/// of `tactex experiment`: its trials depend on the results before them).
inline constexpr std::string_view kCalibrateSuite = "calibrate";

/// The suites of `tactex experiment`, in the order `all` runs them: the paper's Figs. 4, 5
/// and 6, its timing claims, and the calibration of the goal regions.
enum class SuiteKind { kFig4, kFig5, kFig6, kTiming, kGoalCalibration };

/// The suite's name in results lines and on the command line: "fig4", "fig5", "fig6",
/// "timing", "goal-calibration".
std::string_view SuiteName(SuiteKind suite);
/// The suite named `name`. @throws tactex::Error for any other name, listing the valid ones.
SuiteKind ParseSuite(std::string_view name);
/// Whether the suite's trials are whole episodes (fig4, fig5 and fig6).
bool IsEpisodeSuite(SuiteKind suite);

/// The suite names, in the order `all` runs them.
std::vector<std::string> SuiteNames();

/// The ten objects of the figures and the calibration table.
std::vector<std::string> PaperObjects();

/// Builds a suite's trial list (docs/experiments.md):
/// - fig4: the paper objects at low uncertainty (1 cm, 1 cm, 3°), open-loop, rrg-goal and
///   rrg-info depth 2, target success 0.9;
/// - fig5: the same at high uncertainty (5 cm, 5 cm, 30°);
/// - fig6: power_drill at high uncertainty, target success 0.1 … 0.9, rrg-goal, rrg-info
///   depth 1, 2, 3 and rrg-info-entropy;
/// - timing: power_drill, high uncertainty: first-action selection at depth 1, 2, 3, and a
///   filter update with and without contact;
/// - goal-calibration: per object, goal grasps aimed inside and just outside the goal region;
/// - all: the five above, each trial keeping its own suite's id and seed.
/// @throws tactex::Error for an unknown suite, object or strategy, an object or strategy
/// the suite does not use, trials < 1, or an `only` id not in the list.
Suite MakeSuite(const SuiteOptions& options, const std::vector<std::string>& available_objects);

/// The seed of a trial: DeriveSeed(suite seed, FNV-1a 64 of the id), so it depends on the
/// suite seed and the id alone.
uint64_t TrialSeed(uint64_t suite_seed, std::string_view trial_id);

/// Every N-th trial of a suite, from the I-th: `--shard I/N`, 0 ≤ I < N.
struct Shard {
  int index = 0;
  int count = 1;

  /// "I/N". @throws tactex::Error unless 0 ≤ I < N.
  static Shard Parse(std::string_view text);
  bool Contains(const Trial& trial) const { return trial.index % count == index; }
  std::string ToString() const;
};

/// The trials of `suite` in `shard`, in suite order.
std::vector<Trial> SelectShard(const Suite& suite, const Shard& shard);

}  // namespace tactex::experiment
