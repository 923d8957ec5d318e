#pragma once

#include <array>
#include <compare>
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tactex/experiment/statistics.h"
#include "tactex/experiment/suite.h"

namespace tactex::experiment::report {

/// Where a results line came from, for messages: "results/fig4.jsonl:17".
struct SourceLine {
  std::filesystem::path file;
  int line = 0;  ///< 1-based.
  /// "FILE:LINE".
  std::string ToString() const;
};

/// Why an episode that did not succeed failed, from its steps: the first kind that applies,
/// in the order below (docs/report.md, "Why episodes failed").
enum class Failure {
  kNone,         ///< It succeeded.
  kDiverged,     ///< The simulation of an action diverged (outcome.diverged): the episode
                 ///< ended there, and says nothing of the method.
  kObjectMoved,  ///< Before the final grasp the object had moved from where it started by
                 ///< more than kMovedM or kMovedDeg: the hand pushed it.
  kActionLimit,  ///< The risk never fell below δ: the final grasp came at the action limit
                 ///< with the risk still at or above δ (or never came).
  kMissedGrasp,  ///< A final grasp outside the goal region on an object that had not
                 ///< moved: the estimate was wrong (for open-loop, the prior's mean).
  kUnknown,      ///< The line lacks the steps or poses to tell (results of older versions).
};
inline constexpr double kMovedM = 0.005;
inline constexpr double kMovedDeg = 3.0;

/// One step whose action a lookahead search chose: what the search predicted the filter's
/// ρ0 would be once the step was taken, and what it was (the step's "predicted_risk" and
/// "risk").
struct RiskPrediction {
  double predicted = 0.0;
  double realized = 0.0;
};

/// One finished trial: one line of a results `.jsonl` file, reduced to what the report
/// uses. Every line has "suite", "version" and "trial" {"id", "index", "object"}; episode
/// lines also trial.strategy, trial.uncertainty, trial.target_success (trial.depth where the
/// strategy has one) and "outcome"; what else a line must have depends on its suite
/// (docs/report.md lists it).
struct TrialRecord {
  SuiteKind suite = SuiteKind::kFig4;
  std::string version;  ///< The line's "version", as compact JSON (the runner's is an object).
  std::string id;       ///< trial.id: unique within a suite.
  int64_t index = 0;
  std::string object;
  std::string strategy;     ///< "open-loop", "rrg-goal", "rrg-info", "rrg-info-entropy".
  int depth = 0;            ///< 0 when trial.depth is null or absent (strategies without one).
  std::string uncertainty;  ///< "low" or "high".
  double target_success = 0.0;
  SourceLine source;

  // Episode suites (fig4, fig5, fig6): the episode's "outcome".
  bool success = false;
  bool in_goal = false;
  bool lifted = false;
  int actions = 0;
  std::optional<double> wall_ms;  ///< The episode's "wall_ms", when it has one.
  Failure failure = Failure::kNone;
  /// The object's largest displacement from its true starting pose (metres, degrees) before
  /// the final grasp, from the steps' "object_after"; 0 when unknown.
  double moved_m = 0.0;
  double moved_deg = 0.0;
  /// The final grasp's aim minus the object's pose just before it, in the object's frame
  /// (metres, metres, degrees): what the goal region's tolerances bound. Absent without a
  /// final grasp or the poses.
  std::optional<std::array<double, 3>> aim_error;
  /// Every step before the final grasp with a numeric "predicted_risk", in order.
  std::vector<RiskPrediction> predictions;
  /// The filter's ρ0 when the final grasp was made (that step's "risk"); absent without a
  /// final grasp step or its risk.
  std::optional<double> final_grasp_risk;

  // goal-calibration: whether the aim error was drawn inside the goal region; "lifted"
  // and "in_goal" above are the grasp's outcome.
  bool inside = false;

  // timing: "measure" ("select", "update-contact", "update-no-contact", ...), the search
  // depth it was measured at (top-level "depth", else trial.depth, else 0), and the time.
  std::string measure;
  double ms = 0.0;

  /// The line's JSON with every timing ("ms" and "*_ms" keys) and trial.index removed,
  /// compact: two lines for the same trial must agree on it.
  std::string fingerprint;
};

/// Parses one results line. Extra fields are ignored.
/// @throws tactex::Error naming `source` when the line is not a JSON object, lacks a field
/// its suite needs, or holds a field of the wrong type or an unknown suite.
TrialRecord ParseResultLine(std::string_view line, const SourceLine& source);

/// A results folder's manifest.json, as far as the report shows it: its scalars and lists
/// of scalars, with first-level objects flattened ("shard.count"), in key order.
struct ManifestFields {
  std::filesystem::path path;
  std::vector<std::pair<std::string, std::string>> fields;
};

/// Every trial of some results folders, merged.
struct ResultSet {
  std::vector<TrialRecord> records;          ///< Sorted by suite, then trial index, then id.
  std::vector<std::filesystem::path> files;  ///< The `.jsonl` files read, in order.
  int duplicates = 0;                        ///< Identical repeated lines dropped.
  std::vector<std::string> warnings;         ///< One line each: torn last lines, mixed versions.
  std::vector<ManifestFields> manifests;     ///< The folders' manifest.json files, when present.
};

/// Reads every `*.jsonl` directly inside each folder (files in name order, folders in the
/// order given) and merges them. A trial is identified by (suite, trial.id): a repeat that
/// agrees with the first up to timings is dropped and counted; a repeat that disagrees is
/// an error naming both places. A last line without a trailing newline that does not parse
/// (a run killed mid-write) is skipped with a warning; any other bad line is an error.
/// Blank lines are skipped. A folder's `manifest.json` is read for the report's sources
/// (a malformed one is a warning); other files are not read.
/// @throws tactex::Error for a missing folder, a folder without `.jsonl` files, a bad
/// line (with file:line) or a conflicting duplicate.
ResultSet ReadResultFolders(std::span<const std::filesystem::path> folders);

/// The fields trials are grouped by.
struct GroupKey {
  SuiteKind suite = SuiteKind::kFig4;
  std::string object;
  std::string strategy;
  int depth = 0;
  std::string uncertainty;
  double target_success = 0.0;
  auto operator<=>(const GroupKey&) const = default;
};

/// Orders strategies as the paper does: open-loop, rrg-goal, rrg-info, rrg-info-entropy,
/// then any other name alphabetically.
int StrategyRank(std::string_view strategy);
/// The paper's name: "Open-loop", "RRG-Goal", "RRG-Info D=2" ("RRG-Info" for depth 0),
/// "RRG-Info-Entropy".
std::string StrategyLabel(std::string_view strategy, int depth);

/// One bar of Fig. 4 or 5, or one point of Fig. 6: the episodes of one group.
struct EpisodeGroup {
  GroupKey key;
  ProportionInterval success;  ///< outcome.success, Clopper–Pearson.
  int in_goal = 0;
  int lifted = 0;
  MeanInterval actions;  ///< outcome.actions, Student-t.
};

/// The episodes of `suite`, grouped by object, strategy, depth, uncertainty and target
/// success, in object name order, then StrategyRank, depth, uncertainty, target.
std::vector<EpisodeGroup> SummarizeEpisodes(const ResultSet& results, SuiteKind suite);

/// One row of the goal-calibration table.
struct CalibrationRow {
  std::string object;
  std::optional<ProportionInterval> inside_lifted;   ///< Absent without inside trials.
  std::optional<ProportionInterval> outside_lifted;  ///< Absent without outside trials.
};
/// The failures of one group of episodes, by kind.
struct FailureRow {
  GroupKey key;
  int trials = 0;
  int action_limit = 0;
  int object_moved = 0;
  int missed_grasp = 0;
  int diverged = 0;  ///< Simulations that diverged (Failure::kDiverged).
  int unknown = 0;
  /// Of the missed grasps, the median absolute aim error per axis (metres, metres,
  /// degrees); absent without missed grasps.
  std::optional<std::array<double, 3>> median_miss;
};
/// The groups of `suite` with at least one failed episode, in SummarizeEpisodes' order.
std::vector<FailureRow> SummarizeFailures(const ResultSet& results, SuiteKind suite);

/// The goal-calibration trials per object (name order).
std::vector<CalibrationRow> SummarizeCalibration(const ResultSet& results);

/// One row of the timing table.
struct TimingRow {
  std::string object;
  std::string measure;
  int depth = 0;  ///< 0 for a measure without one.
  int count = 0;
  double median_ms = 0.0;
  double p90_ms = 0.0;  ///< Quantile 0.9 (type 7).
};
/// The timing trials grouped by object, measure and depth, in that order.
std::vector<TimingRow> SummarizeTiming(const ResultSet& results);

/// The bins of the risk calibration tables: tenths of the risk scale.
inline constexpr int kRiskBins = 10;
/// The tenth of [0, 1] that `risk` falls in: k for k/10 ≤ risk < (k+1)/10, and 9 for
/// 0.9 ≤ risk ≤ 1 (values outside [0, 1] are clamped). The edges are compared as the
/// doubles k/10.0, so that 0.3 is in bin 3 and 1.0 in bin 9 exactly.
int RiskBin(double risk);
/// "[0.1, 0.2)", and "[0.9, 1.0]" for the last.
std::string RiskBinLabel(int bin);

/// One bin of the predicted-risk table: the steps whose prediction fell in it.
struct PredictionBin {
  int bin = 0;  ///< RiskBin of the predictions.
  int steps = 0;
  double mean_predicted = 0.0;
  double mean_realized = 0.0;
  /// mean_predicted − mean_realized: negative when the search was over-confident.
  double mean_error() const { return mean_predicted - mean_realized; }
};
/// Does the search's one-step predicted risk match the filter's risk after the step? Over
/// every episode step with a prediction, in every episode suite.
struct PredictionCalibration {
  std::vector<PredictionBin> bins;  ///< The non-empty bins, in increasing order.
  int steps = 0;
  int episodes = 0;  ///< Episodes with at least one prediction.
  /// predicted − realized over all steps, with its Student-t interval; absent without steps.
  std::optional<MeanInterval> signed_error;
  double mean_absolute_error = 0.0;
};
PredictionCalibration SummarizePredictions(const ResultSet& results);

/// One bin of the final-grasp table: the final grasps made at a filter risk in it.
struct GraspRiskBin {
  int bin = 0;  ///< RiskBin of the risks.
  double mean_risk = 0.0;
  /// Failed grasps (outcome.success false) of those made, Clopper–Pearson.
  ProportionInterval failures;
};
/// Is the filter's risk at the final grasp the grasp's failure rate? Over every episode with
/// a final grasp, in every episode suite (open-loop's included: its risk is the prior's).
struct GraspRiskCalibration {
  std::vector<GraspRiskBin> bins;  ///< The non-empty bins, in increasing order.
  int grasps = 0;
  int failures = 0;
  double mean_risk = 0.0;
};
GraspRiskCalibration SummarizeGraspRisk(const ResultSet& results);

/// The suites that have at least one trial in `results`, in enum order.
std::vector<SuiteKind> SuitesPresent(const ResultSet& results);

/// What the report's figures came to, for the Markdown's figure section.
struct FigureFile {
  SuiteKind suite = SuiteKind::kFig4;
  std::string file;  ///< Relative to the report folder: "fig4.png".
};

/// The failed episodes whose viewer pages the report links (`tactex report --views N`): per
/// suite, group and kind of failure (object moved, action limit, missed grasp), the first
/// `per_cause` in the results' order (suite, trial index, id). The same sample RenderMarkdown
/// links. @throws tactex::Error when per_cause < 0.
std::vector<const TrialRecord*> SampleFailedEpisodes(const ResultSet& results, int per_cause);

/// The viewer page of a trial, relative to the report folder: "views/" and the trial id with
/// every character but [A-Za-z0-9._-] replaced by '_', then ".html"
/// ("fig5/box/rrg-goal/t0.90/3" → "views/fig5_box_rrg-goal_t0.90_3.html").
std::string ViewFileName(std::string_view trial_id);

/// What re-running a failed episode with view recording gave.
enum class RerunStatus {
  kReproduced,  ///< Same true pose, actions, outcome and final estimate as its results line.
  kDiffers,     ///< A page was made, but of an episode that differs from its results line.
  kNotRerun,    ///< No page: the trial could not be re-run (why in `detail`).
};

/// A failed episode's viewer page, as the report links it.
struct EpisodeViewLink {
  RerunStatus status = RerunStatus::kNotRerun;
  std::string file;    ///< ViewFileName; empty for kNotRerun.
  std::string detail;  ///< kDiffers: what differs; kNotRerun: why it was not re-run.
};

/// The viewer pages of SampleFailedEpisodes(results, per_cause), by (suite, trial id).
struct FailureViews {
  int per_cause = 0;  ///< 0: no pages, and the report says nothing of them.
  std::map<std::pair<SuiteKind, std::string>, EpisodeViewLink> links;
  double seconds = 0.0;  ///< The re-runs' wall time, for the report's note.
};

/// The field of `root` at a dotted path ("trial.seed"), or nullptr when a part is absent or
/// null.
const nlohmann::json* FindField(const nlohmann::json& root, std::string_view dotted_path);

/// How a re-run episode (ToJson(EpisodeResult)) differs from the results line it re-ran,
/// in the keys that say which episode it was: the true pose, the number of steps and each
/// step's WRT, the outcome (in_goal, lifted, success, actions), and the final estimate (the
/// last step's "map") and aim ("at"). Numbers agree within 1e-9. One phrase per difference
/// ("outcome.actions 7, re-run 8"); empty when the re-run reproduces the line.
std::vector<std::string> EpisodeDifferences(const nlohmann::json& recorded,
                                            const nlohmann::json& rerun);

/// The Markdown summary: the paper's claims (Section V-A) beside the results, then one
/// section per suite present with its table (Fig. 4/5: object × strategy; Fig. 6:
/// strategy × target; timing; goal-calibration) and its figure from `figures`, and
/// `figures_note` (why figures are missing, when they are); the sources last. With
/// views.per_cause > 0, each cell of "why episodes failed" links the viewer pages of its
/// sample (SampleFailedEpisodes), a page of a re-run that differs marked "re-run differs",
/// and the report counts the pages that reproduced, differ or could not be made.
std::string RenderMarkdown(const ResultSet& results, std::span<const FigureFile> figures,
                           std::string_view figures_note, const FailureViews& views = {});

/// The report as one self-contained HTML page, from the Markdown RenderMarkdown writes: its
/// headings, paragraphs, lists, tables, bold, code and links, and each image inlined as a
/// data: URI read from `image_dir` (PNG or SVG, by extension; an image that cannot be read
/// is shown as its alt text and why). The page loads nothing else: no script, no style
/// sheet, no font, no image from anywhere but itself.
std::string RenderHtml(std::string_view markdown, const std::filesystem::path& image_dir);

}  // namespace tactex::experiment::report
