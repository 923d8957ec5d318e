// `tactex experiment` and `tactex calibrate`, which both run trials into a results folder:
// they parse nothing themselves (main.cc does); they validate, run and print.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "commands.h"
#include "paths.h"
#include "tactex/common/error.h"
#include "tactex/common/execution_context.h"
#include "tactex/experiment/goal_calibration.h"
#include "tactex/experiment/results.h"
#include "tactex/experiment/runner.h"
#include "tactex/experiment/suite.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/io/json.h"
#include "tactex/model/object_model.h"

namespace tactex::cli {
namespace {

using Clock = std::chrono::steady_clock;

std::string FormatDuration(double seconds) {
  char buffer[32];
  const long s = static_cast<long>(seconds + 0.5);
  if (s >= 3600) {
    std::snprintf(buffer, sizeof(buffer), "%ldh %02ldm", s / 3600, (s / 60) % 60);
  } else if (s >= 60) {
    std::snprintf(buffer, sizeof(buffer), "%ldm %02lds", s / 60, s % 60);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%lds", s);
  }
  return buffer;
}

// Progress on stderr: a live line redrawn in place on a terminal; otherwise (a log file, a
// cluster job) a plain line every 10 s or every 5% of the trials, whichever comes first, or
// with `last_only` (many short runs, as calibrate's rounds) only the last line.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(std::string suite, bool last_only = false)
      : suite_(std::move(suite)), terminal_(::isatty(STDERR_FILENO) == 1), last_only_(last_only) {}

  void Print(const experiment::Progress& p) {
    const auto now = Clock::now();
    const bool last = p.done == p.total;
    const int step = p.total > 0 ? (20 * p.done) / p.total : 0;  // 5% steps.
    if (terminal_) {
      if (!last && now - last_print_ < std::chrono::milliseconds(250)) return;
    } else if (!last && (last_only_ ||
                         (now - last_print_ < std::chrono::seconds(10) && step == last_step_))) {
      return;
    }
    last_print_ = now;
    last_step_ = step;
    const std::string text = Line(p);
    if (terminal_) {
      std::fprintf(stderr, "\r%s\033[K%s", text.c_str(), last ? "\n" : "");
      drawn_ = !last;
    } else {
      std::fprintf(stderr, "%s\n", text.c_str());
    }
    std::fflush(stderr);
  }

  // Ends a half-drawn live line before anything else is printed.
  void Close() {
    if (drawn_) std::fprintf(stderr, "\n");
    drawn_ = false;
  }

 private:
  std::string Line(const experiment::Progress& p) const {
    char buffer[256];
    int n =
        std::snprintf(buffer, sizeof(buffer), "%s: %d/%d trials", suite_.c_str(), p.done, p.total);
    if (p.resumed > 0)
      n += std::snprintf(buffer + n, sizeof(buffer) - n, " (%d resumed)", p.resumed);
    if (p.episodes > 0) {
      n += std::snprintf(buffer + n, sizeof(buffer) - n, ", success %d/%d (%.0f%%)", p.successes,
                         p.episodes, 100.0 * p.successes / p.episodes);
    }
    if (p.trials_per_s > 0) {
      n += std::snprintf(buffer + n, sizeof(buffer) - n, ", %.2f trials/s", p.trials_per_s);
    }
    if (p.done < p.total && p.eta_s >= 0) {
      std::snprintf(buffer + n, sizeof(buffer) - n, ", %s left", FormatDuration(p.eta_s).c_str());
    } else if (p.done == p.total) {
      std::snprintf(buffer + n, sizeof(buffer) - n, ", done in %s",
                    FormatDuration(p.elapsed_s).c_str());
    }
    return buffer;
  }

  std::string suite_;
  bool terminal_;
  bool last_only_;
  bool drawn_ = false;
  Clock::time_point last_print_{};
  int last_step_ = 0;
};

void PrintSummary(const experiment::RunSummary& summary, const experiment::Suite& suite,
                  const experiment::Shard& shard, const std::filesystem::path& out) {
  std::printf("%s, seed %llu, shard %s: %d trials (%d run now, %d already done) in %s\n",
              suite.name.c_str(), static_cast<unsigned long long>(suite.seed),
              shard.ToString().c_str(), summary.total, summary.ran, summary.skipped,
              FormatDuration(summary.wall_s).c_str());
  size_t width = 5;
  for (const experiment::GroupSummary& g : summary.groups) width = std::max(width, g.group.size());
  for (const experiment::GroupSummary& g : summary.groups) {
    std::printf("  %-*s  ", static_cast<int>(width), g.group.c_str());
    if (g.trials == 0) {
      std::printf("no trials\n");
      continue;
    }
    switch (g.kind) {
      case experiment::TrialKind::kEpisode:
        std::printf("success %d/%d (%.0f%%)\n", g.successes, g.trials,
                    100.0 * g.successes / g.trials);
        break;
      case experiment::TrialKind::kCalibration:
        std::printf("lifted %d/%d (%.0f%%)", g.successes, g.trials, 100.0 * g.successes / g.trials);
        if (g.infeasible > 0) std::printf(", %d out of reach", g.infeasible);
        std::printf("\n");
        break;
      case experiment::TrialKind::kTiming:
        std::printf("mean %.1f ms over %d\n", g.mean_ms, g.trials);
        break;
    }
  }
  std::printf("results in %s\n", (out / experiment::ResultsFolder::kResultsFile).string().c_str());
}

// A level's or a box's errors in words: "±4 mm" or "±3°".
std::string ErrorText(experiment::GoalAxis axis, double error) {
  char buffer[32];
  if (axis == experiment::GoalAxis::kTheta) {
    std::snprintf(buffer, sizeof(buffer), "±%.3g°", geometry::RadToDeg(error));
  } else {
    std::snprintf(buffer, sizeof(buffer), "±%.3g mm", 1000.0 * error);
  }
  return buffer;
}

std::string BoxText(const model::GoalRegion& box, bool symmetric) {
  std::string text = "x " + ErrorText(experiment::GoalAxis::kX, box.x_m) + ", y " +
                     ErrorText(experiment::GoalAxis::kY, box.y_m);
  if (!symmetric) text += ", θ " + ErrorText(experiment::GoalAxis::kTheta, box.theta_rad);
  return text;
}

void PrintCalibration(const experiment::GoalCalibration& c,
                      const experiment::GoalCalibrationOptions& options) {
  std::printf("%s: grasps aimed off along one axis at a time, the object drawn from the high "
              "prior (seed %llu); a level holds unless its grasps in reach show lifting below "
              "%.0f%% at %.0f%% confidence\n",
              c.object.c_str(), static_cast<unsigned long long>(options.seed),
              100.0 * options.lift_rate, 100.0 * options.confidence);
  for (const experiment::LevelCount& level : c.levels) {
    // Padded by characters, not bytes: "±" and "°" take two bytes each.
    std::string error = ErrorText(level.axis, level.error);
    const auto characters = std::count_if(error.begin(), error.end(),
                                          [](char byte) { return (byte & 0xC0) != 0x80; });
    error.append(characters < 9 ? 9 - characters : 0, ' ');
    std::printf("  %-5s %s lifted %2d/%-2d (+ %d/%d, − %d/%d)",
                std::string(experiment::GoalAxisName(level.axis)).c_str(), error.c_str(),
                level.lifted, level.reached(),
                level.lifted_by_sign[0], level.reached_by_sign[0], level.lifted_by_sign[1],
                level.reached_by_sign[1]);
    if (level.infeasible > 0) std::printf(", %d out of reach", level.infeasible);
    std::printf("%s\n", level.holds ? "" : "  <- lifting drops");
  }
  for (int axis = 0; axis < 3; ++axis) {
    if (!c.open[axis]) continue;
    std::printf(
        "  %s: every level held, so its limit is at least the largest tried\n",
        std::string(experiment::GoalAxisName(static_cast<experiment::GoalAxis>(axis))).c_str());
  }
  for (const experiment::BoxCheck& check : c.checks) {
    std::printf("  box %s: lifted %d/%d", BoxText(check.box, c.symmetric).c_str(), check.lifted,
                check.reached());
    if (check.infeasible > 0) std::printf(", %d out of reach", check.infeasible);
    std::printf(
        ", %.0f%% one-sided lower bound %.1f%%: %s\n", 100.0 * options.confidence,
        100.0 * check.lower_bound,
        check.holds
            ? "holds"
            : ("below " + std::to_string(static_cast<int>(100.0 * options.lift_rate + 0.5)) + "%")
                  .c_str());
  }
}

nlohmann::json CalibrationJson(const experiment::GoalCalibration& c,
                               const experiment::GoalCalibrationOptions& options) {
  const auto region = [&](const model::GoalRegion& r) {
    nlohmann::json json = {{"x_m", r.x_m}, {"y_m", r.y_m}};
    json["theta_deg"] =
        c.symmetric ? nlohmann::json(nullptr) : nlohmann::json(geometry::RadToDeg(r.theta_rad));
    return json;
  };
  nlohmann::json levels = nlohmann::json::array();
  for (const experiment::LevelCount& level : c.levels) {
    levels.push_back(
        {{"axis", std::string(experiment::GoalAxisName(level.axis))},
         {"error", level.axis == experiment::GoalAxis::kTheta ? geometry::RadToDeg(level.error)
                                                              : level.error},
         {"unit", level.axis == experiment::GoalAxis::kTheta ? "deg" : "m"},
         {"trials", level.trials},
         {"lifted", level.lifted},
         {"infeasible", level.infeasible},
         {"lifted_plus", level.lifted_by_sign[0]},
         {"reached_plus", level.reached_by_sign[0]},
         {"lifted_minus", level.lifted_by_sign[1]},
         {"reached_minus", level.reached_by_sign[1]},
         {"holds", level.holds}});
  }
  nlohmann::json checks = nlohmann::json::array();
  for (const experiment::BoxCheck& check : c.checks) {
    checks.push_back({{"box", region(check.box)},
                      {"trials", check.trials},
                      {"lifted", check.lifted},
                      {"infeasible", check.infeasible},
                      {"lower_bound", check.lower_bound},
                      {"holds", check.holds}});
  }
  return {{"object", c.object},
          {"seed", options.seed},
          {"trials_per_level", options.trials_per_level},
          {"box_trials", options.box_trials},
          {"lift_rate", options.lift_rate},
          {"confidence", options.confidence},
          {"before", region(c.before)},
          {"levels", levels},
          {"limits", region({c.limits[0], c.limits[1], c.limits[2]})},
          {"open", {{"x", c.open[0]}, {"y", c.open[1]}, {"theta", c.open[2]}}},
          {"checks", checks},
          {"region", c.region ? region(*c.region) : nlohmann::json(nullptr)}};
}

// object.yaml's lines, and which of them is its one-line `tolerance: {...}`.
struct YamlLines {
  std::vector<std::string> lines;
  size_t tolerance = 0;
};

// @throws tactex::Error unless `file` has exactly one line `tolerance: {...}`, before any
// grasp runs, so that --write never fails after the measurement.
YamlLines FindToleranceLine(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) TACTEX_THROW(file.string() << ": cannot be read");
  YamlLines yaml;
  for (std::string line; std::getline(in, line);) yaml.lines.push_back(line);
  std::vector<size_t> found;
  for (size_t i = 0; i < yaml.lines.size(); ++i) {
    const std::string& line = yaml.lines[i];
    const size_t start = line.find_first_not_of(' ');
    if (start != std::string::npos && line.compare(start, 10, "tolerance:") == 0) {
      found.push_back(i);
    }
  }
  if (found.size() != 1 || yaml.lines[found[0]].find('{') == std::string::npos ||
      yaml.lines[found[0]].find('}') == std::string::npos) {
    TACTEX_THROW(file.string() << ": --write replaces one one-line 'tolerance: {...}', and "
                                  "this file has "
                               << found.size()
                               << (found.size() == 1 ? " tolerance line in another form"
                                                     : " tolerance lines")
                               << "; calibrate without --write and set it by hand");
  }
  yaml.tolerance = found[0];
  return yaml;
}

// Replaces the tolerance line of `file` by `tolerance` and a comment, through a temporary
// file and a rename, so that a failed write leaves the file as it was.
void WriteTolerance(const std::filesystem::path& file, const std::string& tolerance,
                    const std::string& comment) {
  YamlLines yaml = FindToleranceLine(file);
  std::string& line = yaml.lines[yaml.tolerance];
  line = line.substr(0, line.find_first_not_of(' ')) + tolerance + "  # " + comment;
  const std::filesystem::path temporary = file.string() + ".tmp";
  {
    std::ofstream out(temporary);
    for (const std::string& each : yaml.lines) out << each << "\n";
    out.close();
    if (!out) TACTEX_THROW(temporary.string() << ": cannot be written");
  }
  std::filesystem::rename(temporary, file);
}

}  // namespace

int RunExperiment(const ExperimentOptions& options) {
  // Everything a user can get wrong is checked before any file is created.
  if (options.jobs < 1) TACTEX_THROW("--jobs must be >= 1, got " << options.jobs);
  const experiment::Shard shard = experiment::Shard::Parse(options.shard);
  const model::ObjectLibrary library = OpenLibrary(options.extra_roots);
  const experiment::Suite suite =
      experiment::MakeSuite({.name = options.suite,
                             .objects = options.objects,
                             .strategies = options.strategies,
                             .trials = options.trials,
                             .seed = options.seed,
                             .only = options.only,
                             .world = world::ParseWorldKind(options.world),
                             .adaptive_belief = ParseBeliefKind(options.belief),
                             .wrist_sensing = ParseWristSensing(options.wrist),
                             .world_options = ParseOptionSettings(options.world_options),
                             .aim = ParseAimRule(options.aim),
                             .contact_motion = ParseContactMotion(options.contact_motion),
                             .nominal_noise_ratio = options.nominal_noise,
                             .pad_contact_on_face = ParsePadContact(options.pad_contact),
                             .estimator_options = ParseOptionSettings(options.estimator_options),
                             .planner_options = ParseOptionSettings(options.planner_options)},
                            library.names());
  // A world option that names no field, or gives one a bad value, is refused before any
  // file is created.
  experiment::EpisodeConfig checked = experiment::BaseTrialConfig();
  checked.world_kind = suite.world;
  ApplyWorldOptionFlags(options.world_options, &checked);
  ApplyModelOptionFlags(options.estimator_options, options.planner_options, &checked);
  const std::filesystem::path out = options.out.value_or("results/" + options.suite);
  const experiment::Manifest manifest = experiment::Manifest::For(suite, shard);
  const experiment::ResultsContents done =
      experiment::ResultsFolder::Check(out, manifest, options.resume);

  const std::vector<experiment::Trial> trials = experiment::SelectShard(suite, shard);
  // A bad line of a finished trial is refused now, not after the run.
  const experiment::ResumePoint resumed = [&] {
    try {
      return experiment::FindResumePoint(trials, done.lines);
    } catch (const Error& e) {
      TACTEX_THROW((out / experiment::ResultsFolder::kResultsFile).string()
                   << ": " << e.what() << "; remove or repair that line and resume again");
    }
  }();
  std::vector<experiment::Trial> pending;
  for (const experiment::Trial& trial : trials) {
    if (!resumed.done_ids.contains(trial.id)) pending.push_back(trial);
  }
  // The threads inside trials (one verb runs per process); the runner's jobs are its own.
  ExecutionContext context;
  const experiment::ExperimentRunner runner(suite, library, LoadHand(), CacheDir(), context);
  // Only the tables that the trials still to run need.
  runner.Prepare(pending, [](std::string_view note) {
    std::fprintf(stderr, "tactex: %.*s\n", static_cast<int>(note.size()), note.data());
  });

  const std::unique_ptr<experiment::ResultsFolder> folder =
      experiment::ResultsFolder::Open(out, manifest, options.resume);
  const experiment::ResultsContents& existing = folder->existing();
  if (existing.ignored_lines > 0) {
    std::fprintf(stderr,
                 "tactex: %s: ignored %d incomplete line%s (left by a run killed while writing; "
                 "%s again, on a new line)\n",
                 (out / experiment::ResultsFolder::kResultsFile).string().c_str(),
                 existing.ignored_lines, existing.ignored_lines == 1 ? "" : "s",
                 existing.ignored_lines == 1 ? "its trial runs" : "their trials run");
  }
  std::fprintf(stderr, "tactex: %s: %zu trials%s into %s, %d job%s\n", suite.name.c_str(),
               trials.size(), shard.count > 1 ? (" (shard " + shard.ToString() + ")").c_str() : "",
               out.string().c_str(), options.jobs, options.jobs == 1 ? "" : "s");

  ProgressPrinter printer(suite.name);
  experiment::RunOptions run;
  run.jobs = options.jobs;
  run.previous = existing.lines;
  run.on_result = [&folder](const nlohmann::json& line) { folder->Append(line); };
  run.on_progress = [&printer](const experiment::Progress& p) { printer.Print(p); };
  experiment::RunSummary summary;
  try {
    summary = runner.Run(trials, run);
  } catch (...) {
    printer.Close();
    throw;
  }
  printer.Close();
  PrintSummary(summary, suite, shard, out);
  return 0;
}

experiment::GoalCalibrationOptions CalibrationFromFlags(int trials_per_level, int box_trials,
                                                        uint64_t seed,
                                                        const std::vector<double>& levels_mm,
                                                        const std::vector<double>& levels_deg) {
  experiment::GoalCalibrationOptions calibration;
  calibration.trials_per_level = trials_per_level;
  calibration.box_trials = box_trials;
  calibration.seed = seed;
  if (!levels_mm.empty()) {
    calibration.levels_m.clear();
    for (double mm : levels_mm) calibration.levels_m.push_back(mm / 1000.0);
  }
  if (!levels_deg.empty()) calibration.levels_deg = levels_deg;
  calibration.Validate();
  return calibration;
}

int RunCalibrate(const CalibrateOptions& options) {
  if (options.jobs < 1) TACTEX_THROW("--jobs must be >= 1, got " << options.jobs);
  const experiment::GoalCalibrationOptions calibration = CalibrationFromFlags(
      options.trials, options.box_trials, options.seed, options.levels_mm, options.levels_deg);

  const model::ObjectLibrary library = OpenLibrary(options.extra_roots);
  // The trials' world: MuJoCo, which lifts (the geometric world has no physics to lift with).
  experiment::Suite suite{.name = std::string(experiment::kCalibrateSuite),
                          .seed = options.seed,
                          .objects = {options.object},
                          .trials_per_group = options.trials,
                          .world_options = ParseOptionSettings(options.world_options)};
  // An unknown object is refused, with the valid names, before any file is created.
  const std::vector<std::string> names = library.names();
  if (std::find(names.begin(), names.end(), options.object) == names.end()) {
    library.Load(options.object);
  }
  experiment::EpisodeConfig checked = experiment::BaseTrialConfig();
  ApplyWorldOptionFlags(options.world_options, &checked);
  const std::filesystem::path out =
      options.out.value_or("results/" + suite.name + "/" + options.object);
  const experiment::Manifest manifest = experiment::Manifest::For(suite, experiment::Shard{});
  experiment::ResultsFolder::Check(out, manifest, options.resume);

  ExecutionContext context;
  const experiment::ExperimentRunner runner(suite, library, LoadHand(), CacheDir(), context);
  const model::ObjectModel& object = runner.object(options.object);
  if (options.write) FindToleranceLine(object.directory / "object.yaml");
  const std::unique_ptr<experiment::ResultsFolder> folder =
      experiment::ResultsFolder::Open(out, manifest, options.resume);
  std::fprintf(stderr, "tactex: calibrate %s into %s, %d job%s\n", options.object.c_str(),
               out.string().c_str(), options.jobs, options.jobs == 1 ? "" : "s");

  std::unique_ptr<ProgressPrinter> printer;
  experiment::GoalCalibrationRun run;
  run.run.jobs = options.jobs;
  run.run.previous = folder->existing().lines;
  run.run.on_result = [&folder](const nlohmann::json& line) { folder->Append(line); };
  run.run.on_progress = [&printer](const experiment::Progress& p) { printer->Print(p); };
  run.on_phase = [&](std::string_view phase) {
    if (printer) printer->Close();
    printer = std::make_unique<ProgressPrinter>(
        "calibrate " + options.object + ", " + std::string(phase), /*last_only=*/true);
  };
  experiment::GoalCalibration result;
  try {
    result = experiment::CalibrateGoal(runner, options.object, calibration, run);
  } catch (...) {
    if (printer) printer->Close();
    throw;
  }
  if (printer) printer->Close();

  const bool to_stdout = options.json_path && *options.json_path == "-";
  if (options.json_path) io::WriteJson(CalibrationJson(result, calibration), *options.json_path);
  if (!to_stdout) {
    PrintCalibration(result, calibration);
    std::printf("results in %s\n",
                (out / experiment::ResultsFolder::kResultsFile).string().c_str());
  }
  if (!result.region) {
    for (const experiment::LevelCount& level : result.levels) {
      if (level.holds || result.limits[static_cast<int>(level.axis)] != 0.0) continue;
      TACTEX_THROW("calibrate: " << object.name << "'s goal grasp does not lift reliably even "
                                 << ErrorText(level.axis, level.error) << " off along "
                                 << experiment::GoalAxisName(level.axis) << " (" << level.lifted
                                 << " of " << level.reached()
                                 << " in reach lifted): the goal WRT needs work, not a region");
    }
    TACTEX_THROW("calibrate: no box held " << 100.0 * calibration.lift_rate << "% lifted at "
                                           << 100.0 * calibration.confidence << "% confidence in "
                                           << calibration.max_checks
                                           << " checks; see the table above");
  }
  const experiment::BoxCheck& held = result.checks.back();
  const std::string tolerance = experiment::ToleranceYaml(*result.region, object.symmetric);
  std::ostringstream comment;
  comment.precision(3);
  comment << "tactex calibrate --seed " << calibration.seed << ": " << held.lifted << " of "
          << held.reached() << " lifted inside, " << 100.0 * calibration.confidence
          << "% lower bound " << 100.0 * held.lower_bound << "%";
  if (!to_stdout) {
    std::printf("goal region: %s (object.yaml: %s)\n",
                BoxText(*result.region, object.symmetric).c_str(),
                BoxText(result.before, object.symmetric).c_str());
    std::printf("  %s  # %s\n", tolerance.c_str(), comment.str().c_str());
  }
  if (options.write) {
    const std::filesystem::path file = object.directory / "object.yaml";
    WriteTolerance(file, tolerance, comment.str());
    if (!to_stdout) {
      std::printf("wrote it into %s; the comments above it describe the old region\n",
                  file.string().c_str());
    }
  }
  return 0;
}

}  // namespace tactex::cli
