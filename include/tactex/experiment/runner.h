#pragma once

#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "tactex/common/execution_context.h"
#include "tactex/experiment/episode.h"
#include "tactex/experiment/suite.h"
#include "tactex/geometry/signed_distance_field.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"

namespace tactex::experiment {

/// How far a run has got, for a progress display.
struct Progress {
  int done = 0;               ///< Trials finished, those found done when the run started included.
  int total = 0;              ///< Trials the run was given.
  int resumed = 0;            ///< Of `done`, those already done when the run started.
  int episodes = 0;           ///< Episode trials among `done`.
  int successes = 0;          ///< Of those, the successful ones (outcome.success).
  double elapsed_s = 0.0;     ///< Since the trials started (after Prepare).
  double trials_per_s = 0.0;  ///< This run's trials per second so far (0 before the first).
  double eta_s = -1.0;        ///< Time left at that rate; negative while unknown.
  std::string last_trial;     ///< The id of the trial that just finished.
};

/// One group's results (a bar of a figure, a side of the calibration, a timing measure).
struct GroupSummary {
  std::string group;
  TrialKind kind = TrialKind::kEpisode;
  int trials = 0;
  /// Episodes: outcome.success; calibration: lifted; timing: 0.
  int successes = 0;
  int infeasible = 0;    ///< Calibration only: grasps out of the arm's reach (not lifted).
  double mean_ms = 0.0;  ///< Timing only: the mean of "ms".
};

/// What Run did.
struct RunSummary {
  std::vector<GroupSummary> groups;  ///< In the order of the trial list.
  int total = 0;                     ///< Trials given.
  int ran = 0;                       ///< Run now.
  int skipped = 0;                   ///< Already in `RunOptions::previous`.
  double wall_s = 0.0;
};

/// How Run runs.
struct RunOptions {
  /// Worker threads. With more than one, each episode's own threads (filter, search) are set
  /// to one, so J workers use J cores; results do not depend on either count.
  int jobs = 1;
  /// Result lines of an earlier run (whole, or as OutcomeOf gives them): trials with these
  /// ids are skipped, and their outcomes count in the progress and the summary.
  std::vector<nlohmann::json> previous;
  /// Receives each finished trial's line, one call at a time, in the order trials finish.
  /// An exception thrown here stops the run and is rethrown by Run.
  std::function<void(const nlohmann::json& line)> on_result;
  /// Called after each finished trial (under the same lock as on_result).
  std::function<void(const Progress& progress)> on_progress;
};

/// Summarizes result lines by group (for a results folder read back, or a finished run).
/// Lines whose group is not in `trials` are left out; groups are in `trials` order.
std::vector<GroupSummary> Summarize(const std::vector<Trial>& trials,
                                    const std::vector<nlohmann::json>& lines);

/// Where a resumed run starts: the earlier result lines of some of `trials`.
struct ResumePoint {
  std::set<std::string> done_ids;     ///< Trials that need not run again.
  std::vector<nlohmann::json> lines;  ///< OutcomeOf the first line of each of them.
  int episodes = 0;                   ///< Episode trials among them.
  int successes = 0;                  ///< Of those, the successful ones.
};

/// Picks from `previous` (lines as ReadResults returns them, each with a string trial.id)
/// the first line of each trial in `trials`; lines of other trials, and repeats, are left
/// out. Run resumes from this.
/// @throws tactex::Error when a picked line lacks its outcome or holds it with the wrong
/// type, before any trial runs, rather than after the whole run in its summary.
ResumePoint FindResumePoint(const std::vector<Trial>& trials,
                            const std::vector<nlohmann::json>& previous);

/// Holds what the trials of a suite need (objects, their distance fields, the hand, one
/// EpisodeRunner per object) and runs trials.
///
/// Trials of kind episode and calibration run on `jobs` worker threads; timing trials run
/// afterwards one at a time on the calling thread, with nothing else running, and with the
/// library's own thread counts, so the times they report are those of a lone episode.
class ExperimentRunner {
 public:
  /// Loads the objects of `suite` from `library` and each object's SDF (from `cache_dir`, or
  /// built and cached there, where the planner's tables are cached too). Its trials run in
  /// `suite.world` with `hand`, their filters, searches and compiles on `context` (which
  /// must outlive the runner). @throws tactex::Error for an object that fails to load.
  ExperimentRunner(const Suite& suite, const model::ObjectLibrary& library, model::HandModel hand,
                   const std::filesystem::path& cache_dir, ExecutionContext& context);
  ~ExperimentRunner();

  /// Reads or compiles every planner model that `trials` need (RRG-Info strategies, timing
  /// selections), so that no worker waits on a compile. `note` hears of each compile before
  /// it starts ("compiling planner tables for power_drill (high uncertainty) ...").
  void Prepare(const std::vector<Trial>& trials,
               const std::function<void(std::string_view)>& note = {}) const;

  /// Runs one trial and returns its result line: the trial's own fields plus "suite",
  /// "trial" and "version" (docs/experiments.md). `threads` is the thread count inside the
  /// trial (filter and search); 0 keeps the library's defaults.
  /// An episode whose simulation diverged is a result (its outcome's "diverged" says why);
  /// a calibration or timing trial whose simulation diverges throws.
  /// Thread-safe. @throws tactex::Error as EpisodeRunner::Run, and world::SimulationDiverged
  /// naming the trial.
  nlohmann::json RunTrial(const Trial& trial, int threads = 0) const;

  /// Runs `trials` (skipping those in options.previous) and summarizes them all. Each line
  /// gets "cpu_ms", the CPU time the trial took (its worker thread's when jobs > 1, else
  /// the process's), which on a shared machine estimates a quiet machine's wall time.
  /// @throws tactex::Error when jobs < 1, and rethrows the first error of a trial or of
  /// on_result after the workers have stopped (lines delivered before it stay delivered).
  RunSummary Run(const std::vector<Trial>& trials, const RunOptions& options) const;

  /// The config a trial runs with in the suite's world: what RunTrial runs, so that a caller
  /// can run the same episode again with another EpisodeRecord (`tactex report`'s viewer
  /// pages). A calibration trial uses only its world.
  EpisodeConfig ConfigFor(const Trial& trial) const;

  /// The runner of an object of the suite. @throws tactex::Error for another object.
  const EpisodeRunner& runner(const std::string& object) const;
  const model::ObjectModel& object(const std::string& name) const;
  const model::HandModel& hand() const { return hand_; }

 private:
  struct ObjectEntry;
  const ObjectEntry& Entry(const std::string& name) const;
  nlohmann::json RunEpisode(const Trial& trial, int threads) const;
  nlohmann::json RunCalibration(const Trial& trial) const;
  nlohmann::json RunTiming(const Trial& trial) const;

  model::HandModel hand_;
  world::WorldKind world_kind_;
  bool adaptive_belief_ = false;
  bool wrist_sensing_ = true;
  nlohmann::json world_options_;
  planning::AimRule aim_ = planning::AimRule::kMap;
  estimation::ContactMotion contact_motion_ = estimation::ContactMotion::kBump;
  double nominal_noise_ratio_ = planning::LookaheadConfig{}.nominal_noise_ratio;
  bool pad_contact_on_face_ = true;
  nlohmann::json estimator_options_;
  nlohmann::json planner_options_;
  ExecutionContext& context_;
  std::map<std::string, std::unique_ptr<ObjectEntry>> objects_;
};

/// The "trial" object of a result line: id, index, group, kind, object, strategy, label,
/// depth, uncertainty, target_success, repetition, seed (and inside or measure).
nlohmann::json TrialJson(const Trial& trial);

}  // namespace tactex::experiment
