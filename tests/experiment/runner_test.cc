#include "tactex/experiment/runner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>

#include "tactex/common/error.h"
#include "tactex/experiment/results.h"
#include "tactex/io/config_json.h"
#include "testing/execution_context.h"
#include "testing/expect_throws_message.h"
#include "testing/paths.h"

namespace tactex::experiment {
namespace {

// A tiny mixed run, cheap enough for a unit test: open-loop and RRG-Goal episodes of the can
// and the box at high uncertainty, and calibration grasps inside and outside the box's goal.
struct Tiny {
  Suite suite;
  std::vector<Trial> trials;
  std::unique_ptr<ExperimentRunner> runner;
};

const Tiny& TinyRun() {
  static const Tiny* tiny = [] {
    const model::ObjectLibrary library = model::ObjectLibrary::Default();
    const Suite figure = MakeSuite({.name = "fig5",
                                    .objects = {"can", "box"},
                                    .strategies = {"open-loop", "rrg-goal"},
                                    .trials = 1},
                                   library.names());
    const Suite calibration =
        MakeSuite({.name = "goal-calibration", .objects = {"box"}, .trials = 1}, library.names());
    auto* out = new Tiny{figure,
                         {},
                         std::make_unique<ExperimentRunner>(
                             figure, library, model::HandModel::LoadDefault(),
                             tactex::testing::CacheDir(), tactex::testing::SharedContext())};
    for (const Trial& trial : figure.trials) {
      // One RRG-Goal episode is enough to cover the multi-action path.
      if (trial.object == "box" && trial.strategy == planning::Strategy::kRrgGoal) continue;
      out->trials.push_back(trial);
    }
    out->trials.insert(out->trials.end(), calibration.trials.begin(), calibration.trials.end());
    return out;
  }();
  return *tiny;
}

// The lines of a run keyed by trial id, timings removed.
std::map<std::string, std::string> Deterministic(const std::vector<nlohmann::json>& lines) {
  std::map<std::string, std::string> out;
  for (const nlohmann::json& line : lines) {
    const std::string id = line.at("trial").at("id");
    EXPECT_TRUE(out.emplace(id, WithoutTimings(line).dump()).second) << "duplicate " << id;
  }
  return out;
}

struct Collected {
  RunSummary summary;
  std::vector<nlohmann::json> lines;
  std::vector<Progress> progress;
};

Collected RunTiny(const std::vector<Trial>& trials, int jobs,
                  std::vector<nlohmann::json> previous = {}) {
  const Tiny& tiny = TinyRun();
  Collected collected;
  RunOptions options;
  options.jobs = jobs;
  options.previous = std::move(previous);
  options.on_result = [&](const nlohmann::json& line) { collected.lines.push_back(line); };
  options.on_progress = [&](const Progress& p) { collected.progress.push_back(p); };
  collected.summary = tiny.runner->Run(trials, options);
  return collected;
}

const Collected& TwoWorkers() {
  static const Collected* collected = new Collected(RunTiny(TinyRun().trials, 2));
  return *collected;
}

TEST(RunnerTest, EveryFinishedTrialGivesOneCompleteLine) {
  const Tiny& tiny = TinyRun();
  const Collected& run = TwoWorkers();
  ASSERT_EQ(run.lines.size(), tiny.trials.size());
  EXPECT_EQ(run.summary.ran, static_cast<int>(tiny.trials.size()));
  EXPECT_EQ(run.summary.skipped, 0);
  for (const nlohmann::json& line : run.lines) {
    ASSERT_TRUE(line.contains("suite") && line.contains("trial") && line.contains("version"));
    EXPECT_EQ(line["version"]["tactex"], std::string(TactexVersion()));
    EXPECT_EQ(line["version"]["results_format"], kResultsFormat);
    const nlohmann::json& trial = line["trial"];
    for (const char* key : {"id", "index", "group", "kind", "object", "strategy", "depth",
                            "uncertainty", "target_success", "seed"}) {
      EXPECT_TRUE(trial.contains(key)) << key;
    }
    EXPECT_EQ(nlohmann::json::parse(line.dump()), line) << "serializes and parses back";
    if (trial["kind"] == "episode") {
      EXPECT_EQ(line["suite"], "fig5");
      EXPECT_EQ(trial["uncertainty"], "high");
      EXPECT_EQ(line["object"], trial["object"]);
      EXPECT_EQ(line["seed"], trial["seed"]);
      EXPECT_TRUE(line["outcome"]["success"].is_boolean());
      EXPECT_GE(line["outcome"]["actions"].get<int>(), 1);
      EXPECT_TRUE(trial["depth"].is_null()) << "open-loop and rrg-goal search no depth";
    } else {
      ASSERT_EQ(trial["kind"], "calibration");
      EXPECT_EQ(line["suite"], "goal-calibration");
      EXPECT_TRUE(line["feasible"].get<bool>());
      // The aim is built from the settled pose, so the goal region's verdict is the design.
      EXPECT_EQ(line["in_goal"], line["inside"]);
      EXPECT_EQ(line["inside"], trial["inside"]);
      const nlohmann::json& ratio = line["error_ratio"];
      const double worst =
          std::max({ratio["x"].get<double>(), ratio["y"].get<double>(),
                    ratio["theta"].is_null() ? 0.0 : ratio["theta"].get<double>()});
      if (line["inside"].get<bool>()) {
        EXPECT_LE(worst, 1.0);
        EXPECT_TRUE(line["axis"].is_null());
      } else {
        EXPECT_GT(worst, 1.0);
        EXPECT_LE(worst, 1.5 + 1e-9);
      }
      EXPECT_TRUE(line["lifted"].is_boolean());
    }
  }
  // Progress counts every trial once, in order, and ends at the total.
  ASSERT_EQ(run.progress.size(), tiny.trials.size());
  for (size_t i = 0; i < run.progress.size(); ++i) {
    EXPECT_EQ(run.progress[i].done, static_cast<int>(i + 1));
    EXPECT_EQ(run.progress[i].total, static_cast<int>(tiny.trials.size()));
  }
  EXPECT_EQ(run.progress.back().episodes, 3);
  EXPECT_EQ(run.progress.back().eta_s, 0.0);
}

TEST(RunnerTest, ResultsDoNotDependOnTheNumberOfWorkers) {
  const Collected one = RunTiny(TinyRun().trials, 1);
  EXPECT_EQ(Deterministic(one.lines), Deterministic(TwoWorkers().lines));
}

TEST(RunnerTest, ATrialRerunAloneGivesTheSameResult) {
  const Tiny& tiny = TinyRun();
  const std::map<std::string, std::string> batch = Deterministic(TwoWorkers().lines);
  for (const Trial& trial : tiny.trials) {
    if (trial.strategy != planning::Strategy::kRrgGoal) continue;
    EXPECT_EQ(WithoutTimings(tiny.runner->RunTrial(trial)).dump(), batch.at(trial.id));
    // And as `tactex episode --seed <trial.seed>` runs it: the same episode JSON.
    nlohmann::json episode =
        ToJson(tiny.runner->runner(trial.object).Run(trial.EpisodeConfigFor()));
    nlohmann::json line = nlohmann::json::parse(batch.at(trial.id));
    for (const char* key : {"suite", "trial", "version"}) line.erase(key);
    EXPECT_EQ(WithoutTimings(episode), line);
  }
}

TEST(RunnerTest, AResumedRunCompletesWithoutDuplicates) {
  const Tiny& tiny = TinyRun();
  // A run that dies after three trials were delivered...
  RunOptions options;
  std::vector<nlohmann::json> delivered;
  options.jobs = 2;
  options.on_result = [&](const nlohmann::json& line) {
    if (delivered.size() == 3) throw std::runtime_error("killed");
    delivered.push_back(line);
  };
  EXPECT_THROWS_MESSAGE(tiny.runner->Run(tiny.trials, options), std::runtime_error,
                        testing::Exactly("killed"));
  ASSERT_EQ(delivered.size(), 3u);
  // ...then resumed from what it delivered.
  const Collected rest = RunTiny(tiny.trials, 2, delivered);
  EXPECT_EQ(rest.summary.skipped, 3);
  EXPECT_EQ(rest.summary.ran, static_cast<int>(tiny.trials.size()) - 3);
  EXPECT_EQ(rest.progress.front().resumed, 3);
  EXPECT_EQ(rest.progress.front().done, 4);
  std::vector<nlohmann::json> all = delivered;
  all.insert(all.end(), rest.lines.begin(), rest.lines.end());
  EXPECT_EQ(Deterministic(all), Deterministic(TwoWorkers().lines));
  // The summary counts the resumed trials too.
  int counted = 0;
  for (const GroupSummary& group : rest.summary.groups) counted += group.trials;
  EXPECT_EQ(counted, static_cast<int>(tiny.trials.size()));
}

TEST(RunnerTest, SummaryGroupsCountSuccessesAndLifts) {
  const Tiny& tiny = TinyRun();
  const std::vector<GroupSummary> groups = Summarize(tiny.trials, TwoWorkers().lines);
  ASSERT_EQ(groups.size(), tiny.trials.size()) << "one trial per group in the tiny run";
  for (const GroupSummary& group : groups) {
    EXPECT_EQ(group.trials, 1) << group.group;
    const auto line =
        std::find_if(TwoWorkers().lines.begin(), TwoWorkers().lines.end(),
                     [&](const nlohmann::json& l) { return l["trial"]["group"] == group.group; });
    ASSERT_NE(line, TwoWorkers().lines.end());
    const bool success = group.kind == TrialKind::kEpisode
                             ? (*line)["outcome"]["success"].get<bool>()
                             : (*line)["lifted"].get<bool>();
    EXPECT_EQ(group.successes, success ? 1 : 0) << group.group;
  }
}

TEST(RunnerTest, EveryTrialRunsWithTheSuitesEstimatorAndPlannerOptions) {
  const model::ObjectLibrary library = model::ObjectLibrary::Default();
  Suite suite =
      MakeSuite({.name = "fig5",
                 .objects = {"can"},
                 .strategies = {"rrg-info-d2"},
                 .trials = 1,
                 .estimator_options = {{"observation", {{"sigma_pad_location_m", 0.003}}}},
                 .planner_options = {{"reduction", {{"max_branches", 8}}}}},
                library.names());
  const ExperimentRunner runner(suite, library, model::HandModel::LoadDefault(),
                                tactex::testing::CacheDir(), tactex::testing::SharedContext());
  const EpisodeConfig config = runner.ConfigFor(suite.trials.at(0));
  EXPECT_EQ(config.filter.observation.sigma_pad_location_m, 0.003);
  EXPECT_EQ(config.lookahead.reduction.max_branches, 8);
  // Everything else is the trial's own config.
  EpisodeConfig expected = suite.trials.at(0).EpisodeConfigFor();
  expected.filter.observation.sigma_pad_location_m = 0.003;
  expected.lookahead.reduction.max_branches = 8;
  EXPECT_EQ(io::ConfigToJson(config), io::ConfigToJson(expected));
}

TEST(RunnerTest, RefusesZeroJobs) {
  EXPECT_THROWS_MESSAGE(RunTiny(TinyRun().trials, 0), Error, "--jobs must be >= 1, got 0");
}

// Resume points need no runner: they are built from the suite's trials and the lines alone.
Suite TwoOpenLoopTrials() {
  return MakeSuite({.name = "fig4", .objects = {"can"}, .strategies = {"open-loop"}, .trials = 2},
                   {"can"});
}

nlohmann::json EpisodeLine(const std::string& id, const nlohmann::json& success) {
  return {{"trial", {{"id", id}, {"kind", "episode"}}}, {"outcome", {{"success", success}}}};
}

TEST(ResumePointTest, KeepsTheFirstLineOfEachTrialOfTheSuite) {
  const Suite suite = TwoOpenLoopTrials();
  ASSERT_EQ(suite.trials.size(), 2u);
  const std::string first = suite.trials[0].id;
  const ResumePoint point = FindResumePoint(
      suite.trials, {EpisodeLine(first, true), EpisodeLine(first, false),
                     EpisodeLine("fig4/can/rrg-goal/t0.90/0", false)});
  EXPECT_EQ(point.done_ids, std::set<std::string>{first});
  ASSERT_EQ(point.lines.size(), 1u);
  EXPECT_EQ(point.lines[0]["outcome"]["success"], true) << "the first line wins";
  EXPECT_EQ(point.episodes, 1);
  EXPECT_EQ(point.successes, 1);
}

TEST(ResumePointTest, RefusesAFinishedTrialWithoutAReadableOutcome) {
  const Suite suite = TwoOpenLoopTrials();
  EXPECT_THROWS_MESSAGE(FindResumePoint(suite.trials, {EpisodeLine(suite.trials[1].id, "yes")}),
                        Error,
                        "the result line of trial " + suite.trials[1].id + " lacks its outcome",
                        "type must be boolean, but is string");
  nlohmann::json no_outcome = EpisodeLine(suite.trials[1].id, true);
  no_outcome.erase("outcome");
  EXPECT_THROWS_MESSAGE(FindResumePoint(suite.trials, {no_outcome}), Error,
                        "the result line of trial " + suite.trials[1].id + " lacks its outcome",
                        "key 'outcome' not found");
  // A line of a trial the suite does not have is not this run's concern.
  EXPECT_NO_THROW(FindResumePoint(suite.trials, {EpisodeLine("fig5/box/x/0", "yes")}));
}

TEST(ResultsTest, TimingKeysAreMsAndNamesEndingInMs) {
  EXPECT_TRUE(IsTimingKey("ms"));
  EXPECT_TRUE(IsTimingKey("select_ms"));
  EXPECT_FALSE(IsTimingKey("measure"));
  EXPECT_FALSE(IsTimingKey("items"));
  const nlohmann::json line = {{"ms", 1}, {"steps", {{{"update_ms", 2}, {"risk", 0.5}}}}, {"a", 3}};
  EXPECT_EQ(WithoutTimings(line), (nlohmann::json{{"steps", {{{"risk", 0.5}}}}, {"a", 3}}));
}

}  // namespace
}  // namespace tactex::experiment
