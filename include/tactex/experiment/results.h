#pragma once

#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "tactex/experiment/suite.h"

namespace tactex::experiment {

/// The version of the result lines' layout (docs/experiments.md); bumped when a key that
/// readers use changes meaning.
inline constexpr int kResultsFormat = 1;

/// The project's version from CMake ("0.1.0").
std::string_view TactexVersion();

/// `{"tactex": "0.1.0", "results_format": 1}`: the "version" key of every result line and
/// of the manifest.
nlohmann::json VersionJson();

/// Whether a result line's key holds a wall-clock time: "ms", or a name ending in "_ms". Such
/// keys are the only content of a line that differs between two runs of the same trial.
bool IsTimingKey(std::string_view key);

/// `line` without its timing keys, at every depth: what must be byte-identical between runs
/// of the same trial (same suite seed and id) on one machine, whatever the job count.
nlohmann::json WithoutTimings(const nlohmann::json& line);

/// What a results folder was written for. Resuming needs every field equal, so that one
/// folder never mixes trials of two runs.
struct Manifest {
  std::string suite;
  uint64_t seed = 1;
  std::vector<std::string> objects;
  std::vector<std::string> strategies;
  std::optional<int> trials_per_group;  ///< Empty: the suite's defaults.
  std::vector<std::string> only;        ///< Trial ids picked one by one (--trial); empty for all.
  std::string world = "mujoco";         ///< The simulator (world::WorldKindName).
  std::string belief = "fixed";         ///< "fixed" or "adaptive" (Suite::adaptive_belief).
  std::string aim = "map";              ///< "map" or "goal-mass" (Suite::aim).
  std::string contact_motion = "bump";  ///< "bump" or "push" (Suite::contact_motion).
  double nominal_noise_ratio = planning::LookaheadConfig{}.nominal_noise_ratio;  ///< Suite's.
  std::string pad_contact = "face";     ///< "face" or "centre" (Suite::pad_contact_on_face).
  std::string wrist = "on";             ///< "on" or "off" (Suite::wrist_sensing).
  nlohmann::json world_options = nlohmann::json::object();  ///< Suite::world_options.
  nlohmann::json estimator_options = nlohmann::json::object();  ///< Suite's.
  nlohmann::json planner_options = nlohmann::json::object();    ///< Suite's.
  int suite_trials = 0;                 ///< Trials in the suite (after `only`).
  Shard shard;
  int shard_trials = 0;  ///< Trials in this folder's shard.
  /// BaseTrialConfig() as io::ConfigToJson writes it with ConfigFields::kResults (no thread
  /// counts, so that --jobs may change on --resume); null when the manifest has none (one
  /// written before configs were recorded).
  nlohmann::json config;
  std::string version = std::string(TactexVersion());
  int results_format = kResultsFormat;

  static Manifest For(const Suite& suite, const Shard& shard);
  nlohmann::json ToJson() const;
  /// @throws tactex::Error naming the missing or mistyped key.
  static Manifest FromJson(const nlohmann::json& json);
  /// Empty when `other` describes the same run, else the first difference in words
  /// ("suite fig4, not fig5").
  std::optional<std::string> Difference(const Manifest& other) const;
};

/// The complete result lines of a results file, and what else was found in it.
struct ResultsContents {
  std::vector<nlohmann::json> lines;  ///< Lines that parse as objects with a "trial"."id".
  /// Lines that did not (a line torn by a run killed mid-write, and nothing else normally).
  int ignored_lines = 0;
  /// The file's last byte is not a newline: the next append starts a new line first.
  bool ends_mid_line = false;
};

/// The keys of a result line that say what the trial was and how it ended ("suite",
/// "trial", "version", "outcome", "inside", "feasible", "in_goal", "lifted", "measure",
/// "depth", "ms"):
/// a few hundred bytes instead of the whole episode, for summaries of large folders.
nlohmann::json OutcomeOf(const nlohmann::json& line);

/// Reads a `results.jsonl`; an absent file is empty. With `outcomes_only`, each line is
/// kept as OutcomeOf(line).
/// @throws tactex::Error when the file exists but cannot be read.
ResultsContents ReadResults(const std::filesystem::path& file, bool outcomes_only = false);

/// A results folder: `manifest.json` (written atomically, before any result) and
/// `results.jsonl` (one JSON object per finished trial, appended).
///
/// Appends are crash-safe: each line is one write() of the whole line and its newline on an
/// O_APPEND descriptor, followed by fsync, under a mutex, so a process killed at any moment
/// leaves every earlier line complete and at worst one torn last line, which ReadResults
/// ignores and the next append moves past (it starts a new line; nothing is truncated or
/// rewritten). Thread-safe.
class ResultsFolder {
 public:
  static constexpr const char* kManifestFile = "manifest.json";
  static constexpr const char* kResultsFile = "results.jsonl";

  /// Checks, without touching anything, that `dir` can take this run: it does not exist, is
  /// an empty folder, or (with `resume`) holds a manifest equal to `manifest`. Returns the
  /// results already there as OutcomeOf lines (empty unless resuming).
  /// @throws tactex::Error saying why not: a folder with results but no --resume, one
  /// written for another suite, seed, shard or version, or one that is not a results folder.
  static ResultsContents Check(const std::filesystem::path& dir, const Manifest& manifest,
                               bool resume);

  /// Check, then creates the folder and its manifest when new, and opens the results file
  /// for appending, holding an exclusive flock on it while this object lives.
  /// @throws tactex::Error as Check, when the folder cannot be written, or when another
  /// process holds it open for writing.
  static std::unique_ptr<ResultsFolder> Open(const std::filesystem::path& dir,
                                             const Manifest& manifest, bool resume);

  /// Open for a folder that Check has already accepted for `manifest`, with the results the
  /// folder holds now (`existing`, as Check or ReadResults returns them): Open's work without
  /// checking the manifest again.
  /// @throws tactex::Error as Open does, but for the checks.
  static std::unique_ptr<ResultsFolder> OpenChecked(const std::filesystem::path& dir,
                                                    const Manifest& manifest,
                                                    ResultsContents existing);

  ~ResultsFolder();
  ResultsFolder(const ResultsFolder&) = delete;
  ResultsFolder& operator=(const ResultsFolder&) = delete;

  /// What the folder held when it was opened.
  const ResultsContents& existing() const { return existing_; }
  const std::filesystem::path& dir() const { return dir_; }

  /// Appends `line` as one line and makes it durable (see the class comment).
  /// @throws tactex::Error when the write or the fsync fails.
  void Append(const nlohmann::json& line);

 private:
  ResultsFolder(std::filesystem::path dir, int fd, ResultsContents existing);

  std::filesystem::path dir_;
  int fd_ = -1;
  ResultsContents existing_;
  bool needs_newline_ = false;
  std::mutex mutex_;
};

}  // namespace tactex::experiment
