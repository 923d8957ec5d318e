#include "tactex/experiment/report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "experiment/results_fixture.h"
#include "tactex/common/error.h"
#include "testing/expect_throws_message.h"

namespace tactex::experiment::report {
namespace {

using nlohmann::json;
using testing::AppendLines;
using testing::CalibrationLine;
using testing::EpisodeLine;
using testing::TempFolder;
using testing::TimingLine;
using testing::WriteText;

// 10 open-loop trials of the can (9 successes, 1 action each), 10 RRG-Goal trials of the
// can (all succeed; 2, 3, 2, 3, ... actions), 4 RRG-Info D=2 trials of the box (1 success).
std::vector<json> Fig4Lines() {
  std::vector<json> lines;
  for (int i = 0; i < 10; ++i) {
    lines.push_back(EpisodeLine("fig4", "can/open-loop/" + std::to_string(i), i, "can", "open-loop",
                                2, i != 3, 1));
  }
  for (int i = 0; i < 10; ++i) {
    lines.push_back(EpisodeLine("fig4", "can/rrg-goal/" + std::to_string(i), 10 + i, "can",
                                "rrg-goal", 2, true, 2 + i % 2));
  }
  for (int i = 0; i < 4; ++i) {
    lines.push_back(EpisodeLine("fig4", "box/rrg-info/" + std::to_string(i), 20 + i, "box",
                                "rrg-info", 2, i == 0, 4));
  }
  return lines;
}

using Folders = std::vector<std::filesystem::path>;

TEST(ReportTest, GroupsEpisodesByObjectAndStrategyInThePapersOrder) {
  TempFolder tmp;
  AppendLines(tmp.path() / "fig4.jsonl", Fig4Lines());
  const std::vector<std::filesystem::path> folders = {tmp.path()};
  const ResultSet results = ReadResultFolders(folders);
  ASSERT_EQ(results.records.size(), 24u);
  EXPECT_TRUE(results.warnings.empty());

  const std::vector<EpisodeGroup> groups = SummarizeEpisodes(results, SuiteKind::kFig4);
  ASSERT_EQ(groups.size(), 3u);
  EXPECT_EQ(groups[0].key.object, "box");
  EXPECT_EQ(groups[0].key.strategy, "rrg-info");
  EXPECT_EQ(groups[0].success.successes, 1);
  EXPECT_EQ(groups[0].success.trials, 4);
  EXPECT_EQ(groups[1].key.object, "can");
  EXPECT_EQ(groups[1].key.strategy, "open-loop");
  EXPECT_EQ(groups[1].success.successes, 9);
  EXPECT_EQ(groups[1].success.trials, 10);
  EXPECT_NEAR(groups[1].success.lower, 0.605836697563, 1e-9);
  EXPECT_EQ(groups[1].lifted, 9);
  EXPECT_DOUBLE_EQ(groups[1].actions.mean, 1.0);
  EXPECT_EQ(groups[2].key.strategy, "rrg-goal");
  EXPECT_DOUBLE_EQ(groups[2].actions.mean, 2.5);
  EXPECT_TRUE(SummarizeEpisodes(results, SuiteKind::kFig5).empty());
}

TEST(ReportTest, StrategiesWithoutADepthAreReadWithDepthZero) {
  TempFolder tmp;
  AppendLines(tmp.path() / "fig4.jsonl",
              {EpisodeLine("fig4", "can/0", 0, "can", "open-loop", 2, true, 1)});
  const std::vector<std::filesystem::path> folders = {tmp.path()};
  const ResultSet results = ReadResultFolders(folders);
  ASSERT_TRUE(results.records.front().source.line == 1);
  EXPECT_TRUE(results.records.front().fingerprint.find("\"depth\":null") != std::string::npos);
  EXPECT_EQ(results.records.front().depth, 0);
  EXPECT_EQ(StrategyLabel("rrg-info", 0), "RRG-Info");
  EXPECT_EQ(StrategyLabel("rrg-info", 3), "RRG-Info D=3");
}

TEST(ReportTest, SplitsGroupsByDepthAndTargetSuccess) {
  TempFolder tmp;
  std::vector<json> lines;
  for (int i = 0; i < 6; ++i) {
    const int depth = 1 + i % 2;
    const double target = i < 4 ? 0.5 : 0.9;
    lines.push_back(EpisodeLine("fig6", "t" + std::to_string(i), i, "power_drill", "rrg-info",
                                depth, true, 3, 1.0, "high", target));
  }
  AppendLines(tmp.path() / "fig6.jsonl", lines);
  const std::vector<std::filesystem::path> folders = {tmp.path()};
  const std::vector<EpisodeGroup> groups =
      SummarizeEpisodes(ReadResultFolders(folders), SuiteKind::kFig6);
  ASSERT_EQ(groups.size(), 4u);
  EXPECT_EQ(groups[0].key.depth, 1);
  EXPECT_DOUBLE_EQ(groups[0].key.target_success, 0.5);
  EXPECT_EQ(groups[0].success.trials, 2);
  EXPECT_EQ(groups[1].key.depth, 1);
  EXPECT_DOUBLE_EQ(groups[1].key.target_success, 0.9);
  EXPECT_EQ(groups[1].success.trials, 1);
  EXPECT_EQ(groups[2].key.depth, 2);
}

TEST(ReportTest, MergesFoldersAndDropsRepeatsThatDifferOnlyInTimings) {
  TempFolder tmp;
  const std::vector<json> lines = Fig4Lines();
  AppendLines(tmp.Sub("shard1") / "fig4.jsonl", {lines.begin(), lines.begin() + 12});
  std::vector<json> second(lines.begin() + 10, lines.end());
  second[0]["wall_ms"] = 99.0;  // A rerun of trial 10: slower, same outcome.
  second[0]["steps"][0]["select_ms"] = 42.0;
  AppendLines(tmp.Sub("shard2") / "fig4.jsonl", second);
  const std::vector<std::filesystem::path> folders = {tmp.path() / "shard1", tmp.path() / "shard2"};
  const ResultSet results = ReadResultFolders(folders);
  EXPECT_EQ(results.records.size(), 24u);
  EXPECT_EQ(results.duplicates, 2);
  EXPECT_EQ(results.files.size(), 2u);
}

TEST(ReportTest, TheSameTrialRunFromTwoSuiteListsIsARepeat) {
  // `--suite all` and `--suite fig6` run the same fig6 trial at different list indices.
  TempFolder tmp;
  json from_all = EpisodeLine("fig6", "fig6/d/0", 6000, "power_drill", "rrg-goal", 1, true, 3);
  json alone = from_all;
  alone["trial"]["index"] = 0;
  AppendLines(tmp.Sub("all") / "results.jsonl", {from_all});
  AppendLines(tmp.Sub("fig6") / "results.jsonl", {alone});
  const std::vector<std::filesystem::path> folders = {tmp.path() / "all", tmp.path() / "fig6"};
  const ResultSet results = ReadResultFolders(folders);
  EXPECT_EQ(results.records.size(), 1u);
  EXPECT_EQ(results.duplicates, 1);
}

TEST(ReportTest, TheSameTrialIdInTwoSuitesIsTwoTrials) {
  TempFolder tmp;
  AppendLines(tmp.path() / "a.jsonl",
              {EpisodeLine("fig4", "can/0", 0, "can", "rrg-goal", 2, true, 1),
               EpisodeLine("fig5", "can/0", 0, "can", "rrg-goal", 2, false, 3)});
  const std::vector<std::filesystem::path> folders = {tmp.path()};
  const ResultSet results = ReadResultFolders(folders);
  EXPECT_EQ(results.records.size(), 2u);
  EXPECT_EQ(results.duplicates, 0);
}

TEST(ReportTest, AConflictingDuplicateIsAnErrorNamingBothPlaces) {
  TempFolder tmp;
  AppendLines(tmp.Sub("a") / "fig4.jsonl",
              {EpisodeLine("fig4", "can/0", 0, "can", "rrg-goal", 2, true, 1)});
  AppendLines(tmp.Sub("b") / "fig4.jsonl",
              {EpisodeLine("fig4", "can/1", 1, "can", "rrg-goal", 2, true, 1),
               EpisodeLine("fig4", "can/0", 0, "can", "rrg-goal", 2, false, 1)});
  EXPECT_THROWS_MESSAGE(ReadResultFolders(Folders{tmp.path() / "a", tmp.path() / "b"}), Error,
                        "conflicting duplicate of trial can/0",
                        (tmp.path() / "a" / "fig4.jsonl").string() + ":1",
                        (tmp.path() / "b" / "fig4.jsonl").string() + ":2 disagree");
}

TEST(ReportTest, ATornLastLineIsSkippedWithAWarning) {
  TempFolder tmp;
  const std::string whole = EpisodeLine("fig4", "can/0", 0, "can", "rrg-goal", 2, true, 1).dump();
  const std::string torn = EpisodeLine("fig4", "can/1", 1, "can", "rrg-goal", 2, true, 1).dump();
  WriteText(tmp.path() / "fig4.jsonl", whole + "\n" + torn.substr(0, torn.size() / 2));
  const std::vector<std::filesystem::path> folders = {tmp.path()};
  const ResultSet results = ReadResultFolders(folders);
  ASSERT_EQ(results.records.size(), 1u);
  EXPECT_EQ(results.records[0].id, "can/0");
  ASSERT_EQ(results.warnings.size(), 1u);
  EXPECT_NE(results.warnings[0].find("fig4.jsonl:2: ignoring a torn last line"), std::string::npos)
      << results.warnings[0];
}

TEST(ReportTest, AWholeLastLineWithoutNewlineIsRead) {
  TempFolder tmp;
  WriteText(tmp.path() / "fig4.jsonl",
            EpisodeLine("fig4", "can/0", 0, "can", "rrg-goal", 2, true, 1).dump());
  const std::vector<std::filesystem::path> folders = {tmp.path()};
  const ResultSet results = ReadResultFolders(folders);
  EXPECT_EQ(results.records.size(), 1u);
  EXPECT_TRUE(results.warnings.empty());
}

TEST(ReportTest, AnUnparseableLineBeforeTheLastIsAnErrorWithFileAndLine) {
  TempFolder tmp;
  const std::string line = EpisodeLine("fig4", "can/0", 0, "can", "rrg-goal", 2, true, 1).dump();
  WriteText(tmp.path() / "fig4.jsonl", line + "\n{\"suite\": \"fig4\", \n" + line + "\n");
  EXPECT_THROWS_MESSAGE(ReadResultFolders(Folders{tmp.path()}), Error,
                        (tmp.path() / "fig4.jsonl").string() + ":2: not valid JSON");
  // A torn line that does end with a newline was not torn by a kill: also an error.
  WriteText(tmp.path() / "fig4.jsonl", line + "\n{\"suite\": \"fig4\", \n");
  EXPECT_THROWS_MESSAGE(ReadResultFolders(Folders{tmp.path()}), Error,
                        (tmp.path() / "fig4.jsonl").string() + ":2: not valid JSON");
}

TEST(ReportTest, AMissingFieldIsAnErrorNamingTheFieldFileAndLine) {
  TempFolder tmp;
  json bad = EpisodeLine("fig4", "can/1", 1, "can", "rrg-goal", 2, true, 1);
  bad["trial"]["uncertainty"] = nullptr;  // null counts as missing.
  AppendLines(tmp.path() / "fig4.jsonl",
              {EpisodeLine("fig4", "can/0", 0, "can", "rrg-goal", 2, true, 1), bad});
  EXPECT_THROWS_MESSAGE(
      ReadResultFolders(Folders{tmp.path()}), Error,
      (tmp.path() / "fig4.jsonl").string() + ":2: missing field trial.uncertainty");

  json no_outcome = EpisodeLine("fig5", "can/0", 0, "can", "rrg-goal", 2, true, 1);
  no_outcome["outcome"].erase("actions");
  WriteText(tmp.path() / "fig4.jsonl", no_outcome.dump() + "\n");
  EXPECT_THROWS_MESSAGE(ReadResultFolders(Folders{tmp.path()}), Error,
                        (tmp.path() / "fig4.jsonl").string() + ":1: missing field outcome.actions");

  json no_inside = CalibrationLine("c0", 0, "can", true, true);
  no_inside.erase("inside");
  WriteText(tmp.path() / "fig4.jsonl", no_inside.dump() + "\n");
  EXPECT_THROWS_MESSAGE(ReadResultFolders(Folders{tmp.path()}), Error,
                        (tmp.path() / "fig4.jsonl").string() + ":1: missing field inside");
}

TEST(ReportTest, AFieldOfTheWrongTypeOrAnUnknownSuiteIsAnError) {
  TempFolder tmp;
  json bad = EpisodeLine("fig4", "can/0", 0, "can", "rrg-goal", 2, true, 1);
  bad["outcome"]["success"] = "yes";
  WriteText(tmp.path() / "fig4.jsonl", bad.dump() + "\n");
  EXPECT_THROWS_MESSAGE(ReadResultFolders(Folders{tmp.path()}), Error,
                        (tmp.path() / "fig4.jsonl").string() +
                            ":1: outcome.success must be true or false, got \"yes\"");

  json bad_depth = EpisodeLine("fig4", "can/0", 0, "can", "rrg-info", 2, true, 1);
  bad_depth["trial"]["depth"] = "two";
  WriteText(tmp.path() / "fig4.jsonl", bad_depth.dump() + "\n");
  EXPECT_THROWS_MESSAGE(
      ReadResultFolders(Folders{tmp.path()}), Error,
      (tmp.path() / "fig4.jsonl").string() + ":1: trial.depth must be an integer, got \"two\"");

  bad_depth["trial"]["depth"] = 99999999999;
  WriteText(tmp.path() / "fig4.jsonl", bad_depth.dump() + "\n");
  EXPECT_THROWS_MESSAGE(ReadResultFolders(Folders{tmp.path()}), Error,
                        (tmp.path() / "fig4.jsonl").string() +
                            ":1: trial.depth must be a depth in [0, 100], got 99999999999");

  json unknown = EpisodeLine("fig7", "can/0", 0, "can", "rrg-goal", 2, true, 1);
  WriteText(tmp.path() / "fig4.jsonl", unknown.dump() + "\n");
  EXPECT_THROWS_MESSAGE(ReadResultFolders(Folders{tmp.path()}), Error,
                        (tmp.path() / "fig4.jsonl").string() + ":1: unknown suite \"fig7\"");

  json calibrate = EpisodeLine("calibrate", "can/0", 0, "can", "rrg-goal", 2, true, 1);
  WriteText(tmp.path() / "fig4.jsonl", calibrate.dump() + "\n");
  EXPECT_THROWS_MESSAGE(ReadResultFolders(Folders{tmp.path()}), Error,
                        (tmp.path() / "fig4.jsonl").string() +
                            ":1: a line of tactex calibrate, whose folders the report does not "
                            "read; tactex calibrate --object NAME --seed S --out DIR --resume");

  WriteText(tmp.path() / "fig4.jsonl", "[1, 2]\n");
  EXPECT_THROWS_MESSAGE(ReadResultFolders(Folders{tmp.path()}), Error,
                        (tmp.path() / "fig4.jsonl").string() + ":1: not a JSON object");
}

TEST(ReportTest, AFolderThatIsMissingOrHoldsNoResultsIsAnError) {
  TempFolder tmp;
  EXPECT_THROWS_MESSAGE(ReadResultFolders(Folders{tmp.path() / "nowhere"}), Error,
                        tactex::testing::Exactly((tmp.path() / "nowhere").string() +
                                                 ": not a results folder (no such directory)"));
  WriteText(tmp.path() / "manifest.json", "{}\n");
  EXPECT_THROWS_MESSAGE(
      ReadResultFolders(Folders{tmp.path()}), Error,
      tactex::testing::Exactly(tmp.path().string() + ": no *.jsonl results files in it"));
}

TEST(ReportTest, MixedVersionsInOneSuiteGiveAWarning) {
  TempFolder tmp;
  json newer = EpisodeLine("fig4", "can/1", 1, "can", "rrg-goal", 2, true, 1);
  newer["version"] = testing::Version(2);
  AppendLines(tmp.path() / "fig4.jsonl",
              {EpisodeLine("fig4", "can/0", 0, "can", "rrg-goal", 2, true, 1), newer});
  const std::vector<std::filesystem::path> folders = {tmp.path()};
  const ResultSet results = ReadResultFolders(folders);
  ASSERT_EQ(results.warnings.size(), 1u);
  EXPECT_EQ(results.warnings[0],
            "suite fig4 mixes results versions {\"results_format\":1,\"tactex\":\"0.1.0\"}, "
            "{\"results_format\":2,\"tactex\":\"0.1.0\"}");
}

TEST(ReportTest, CalibrationCountsLiftedGraspsInsideAndOutsideTheGoalRegion) {
  TempFolder tmp;
  std::vector<json> lines;
  // can: inside 19 of 20 lifted, outside 2 of 5; box: inside only, 3 of 3.
  for (int i = 0; i < 20; ++i)
    lines.push_back(CalibrationLine("can/in/" + std::to_string(i), i, "can", true, i != 0));
  for (int i = 0; i < 5; ++i)
    lines.push_back(CalibrationLine("can/out/" + std::to_string(i), 20 + i, "can", false, i < 2));
  for (int i = 0; i < 3; ++i)
    lines.push_back(CalibrationLine("box/in/" + std::to_string(i), 30 + i, "box", true, true));
  AppendLines(tmp.path() / "goal-calibration.jsonl", lines);
  const std::vector<std::filesystem::path> folders = {tmp.path()};
  const std::vector<CalibrationRow> rows = SummarizeCalibration(ReadResultFolders(folders));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].object, "box");
  ASSERT_TRUE(rows[0].inside_lifted.has_value());
  EXPECT_EQ(rows[0].inside_lifted->successes, 3);
  EXPECT_FALSE(rows[0].outside_lifted.has_value());
  EXPECT_EQ(rows[1].object, "can");
  EXPECT_EQ(rows[1].inside_lifted->successes, 19);
  EXPECT_EQ(rows[1].inside_lifted->trials, 20);
  EXPECT_EQ(rows[1].outside_lifted->successes, 2);
  EXPECT_EQ(rows[1].outside_lifted->trials, 5);
}

TEST(ReportTest, TimingGivesMedianAndP90PerMeasureAndDepth) {
  TempFolder tmp;
  std::vector<json> lines;
  const double depth1[] = {10, 20, 30, 40};
  const double depth2[] = {100, 300};
  const auto add = [&lines](const std::string& measure, int depth, double ms) {
    const int index = static_cast<int>(lines.size());
    lines.push_back(TimingLine(measure + "/" + std::to_string(index), index, measure, depth, ms));
  };
  for (double ms : depth1) add("select", 1, ms);
  for (double ms : depth2) add("select", 2, ms);
  add("update_contact", 1, 5);
  json no_depth = TimingLine("u/none", 99, "update_no_contact", 1, 3);
  no_depth.erase("depth");
  no_depth["trial"].erase("depth");
  lines.push_back(no_depth);
  AppendLines(tmp.path() / "timing.jsonl", lines);
  const std::vector<std::filesystem::path> folders = {tmp.path()};
  const ResultSet results = ReadResultFolders(folders);
  const std::vector<TimingRow> rows = SummarizeTiming(results);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].measure, "select");
  EXPECT_EQ(rows[0].depth, 1);
  EXPECT_EQ(rows[0].count, 4);
  EXPECT_DOUBLE_EQ(rows[0].median_ms, 25.0);
  EXPECT_DOUBLE_EQ(rows[0].p90_ms, 37.0);
  EXPECT_EQ(rows[1].depth, 2);
  EXPECT_DOUBLE_EQ(rows[1].median_ms, 200.0);
  EXPECT_EQ(rows[2].measure, "update_contact");
  EXPECT_EQ(rows[3].measure, "update_no_contact");
  EXPECT_EQ(rows[3].depth, 0);

  const std::string markdown = RenderMarkdown(results, {}, "");
  EXPECT_NE(markdown.find("| power_drill | select | 2 | 2 | 200.00 | 280.00 | ×8.0 |"),
            std::string::npos)
      << markdown;
  EXPECT_NE(markdown.find("| power_drill | update_no_contact | — | 1 | 3.00 | 3.00 |  |"),
            std::string::npos)
      << markdown;
}

TEST(ReportTest, MarkdownHasOneRowPerGroupWithCountsRateIntervalAndActions) {
  TempFolder tmp;
  AppendLines(tmp.path() / "fig4.jsonl", Fig4Lines());
  std::vector<json> fig6;
  for (int i = 0; i < 10; ++i) {
    fig6.push_back(EpisodeLine("fig6", "d/" + std::to_string(i), i, "power_drill", "rrg-goal", 1,
                               i < 5, 1 + i % 3, 1.0, "high", 0.5));
  }
  AppendLines(tmp.path() / "fig6.jsonl", fig6);
  WriteText(
      tmp.path() / "manifest.json",
      R"({"command": "tactex experiment --suite fig4", "trials": 10, "objects": ["can", "box"],
                "version": {"tactex": "0.1.0", "deep": {"x": 1}}, "mixed": [1, {"a": 2}]})");
  const std::vector<std::filesystem::path> folders = {tmp.path()};
  const ResultSet results = ReadResultFolders(folders);
  const FigureFile figures[] = {{SuiteKind::kFig4, "fig4.png"}};
  const std::string markdown = RenderMarkdown(results, figures, "");

  // Fig. 4: 9/10 → Clopper–Pearson 60.6% – 99.5%; constant actions → ± 0.00.
  EXPECT_NE(
      markdown.find("| can | Open-loop | 9/10 | 90.0% | 60.6% – 99.5% | 9/10 | 1.00 ± 0.00 |"),
      std::string::npos)
      << markdown;
  // 1/4 at 90%: [0.0127, 0.7514] (the same bisection as statistics_test.cc).
  EXPECT_NE(
      markdown.find("| box | RRG-Info D=2 | 1/4 | 25.0% | 1.3% – 75.1% | 1/4 | 4.00 ± 0.00 |"),
      std::string::npos)
      << markdown;
  // Actions 2, 3, 2, 3, ...: mean 2.5, s = 0.527, t(0.95, 9) = 1.833 → ± 0.31.
  EXPECT_NE(
      markdown.find("| can | RRG-Goal | 10/10 | 100.0% | 74.1% – 100.0% | 10/10 | 2.50 ± 0.31 |"),
      std::string::npos)
      << markdown;
  // The glance table: one row per object, a column per strategy, "—" where none ran.
  EXPECT_NE(markdown.find("| object | Open-loop | RRG-Goal | RRG-Info D=2 |\n"), std::string::npos)
      << markdown;
  EXPECT_NE(markdown.find("| box | — | — | 25.0% (1.3–75.1) |\n"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("| can | 90.0% (60.6–99.5) | 100.0% (74.1–100.0) | — |\n"),
            std::string::npos)
      << markdown;
  EXPECT_NE(markdown.find("![fig4](fig4.png)"), std::string::npos);
  EXPECT_EQ(markdown.find("![fig6]"), std::string::npos);
  // Fig. 6: one object, so no object column; the target is a column.
  EXPECT_NE(markdown.find("10 episodes of power_drill, uncertainty high."), std::string::npos)
      << markdown;
  EXPECT_NE(markdown.find("| RRG-Goal | 50% | 5/10 | 50.0% | 22.2% – 77.8% | 5/10 |"),
            std::string::npos)
      << markdown;
  EXPECT_EQ(markdown.find("## Timing"), std::string::npos);
  // Beside the paper: Fig. 4's RRG-Info misses 97% on the box, Fig. 6's RRG-Goal never
  // reaches 90%.
  EXPECT_NE(markdown.find("Ours: at or above 97.0% on 0 of 1 objects (none); below on box 25.0% "
                          "(1.3–75.1).\n"),
            std::string::npos)
      << markdown;
  EXPECT_NE(markdown.find("Ours: median 90.0% over 1 objects, lowest can 90.0% (60.6–99.5)"),
            std::string::npos)
      << markdown;
  EXPECT_NE(markdown.find("Ours: RRG-Goal never (best 50.0% at target 50%)."), std::string::npos)
      << markdown;
  // 24 episodes of 12.5 ms each.
  EXPECT_NE(markdown.find("An episode took 0.01 s on average"), std::string::npos) << markdown;
  // The manifest's scalars, lists of scalars and first-level objects are shown with the
  // sources (keys in order); deeper objects and mixed lists are not.
  EXPECT_NE(markdown.find("manifest.json`: command = `tactex experiment --suite fig4`, objects = "
                          "`can,box`, trials = `10`, version.tactex = `0.1.0`\n"),
            std::string::npos)
      << markdown;
  EXPECT_NE(markdown.find("0 s of worker time in all"), std::string::npos) << markdown;
}

TEST(ReportTest, AMalformedManifestIsAWarningNotAnError) {
  TempFolder tmp;
  AppendLines(tmp.path() / "fig4.jsonl",
              {EpisodeLine("fig4", "can/0", 0, "can", "rrg-goal", 2, true, 1)});
  WriteText(tmp.path() / "manifest.json", "{\"command\": ");
  const std::vector<std::filesystem::path> folders = {tmp.path()};
  const ResultSet results = ReadResultFolders(folders);
  EXPECT_EQ(results.records.size(), 1u);
  ASSERT_EQ(results.warnings.size(), 1u);
  EXPECT_NE(results.warnings[0].find("manifest.json: not a JSON object"), std::string::npos);
}

TEST(ReportTest, BesideThePaperGivesActionsToNinetyPercentRiskAgainstEntropyAndDepthRatios) {
  TempFolder tmp;
  std::vector<json> lines;
  int index = 0;
  // target, successes of 10 and actions: D=1 reaches 90% only at 0.9 (7 actions), D=2 already
  // at 0.5 (4 actions); entropy succeeds less often at both targets and needs more actions.
  const auto add = [&](const std::string& strategy, int depth, double target, int k, int a) {
    for (int i = 0; i < 10; ++i, ++index) {
      lines.push_back(EpisodeLine("fig6", "t" + std::to_string(index), index, "power_drill",
                                  strategy, depth, i < k, a, 1.0, "high", target));
    }
  };
  add("rrg-info", 1, 0.5, 6, 3);
  add("rrg-info", 1, 0.9, 9, 7);
  add("rrg-info", 2, 0.5, 9, 4);
  add("rrg-info", 2, 0.9, 10, 5);
  add("rrg-info-entropy", 1, 0.5, 5, 4);
  add("rrg-info-entropy", 1, 0.9, 8, 8);
  for (int depth = 1; depth <= 3; ++depth) {
    for (int i = 0; i < 3; ++i, ++index) {
      lines.push_back(testing::TimingLine("s" + std::to_string(index), index, "select", depth,
                                          (depth == 1   ? 10.0
                                           : depth == 2 ? 100.0
                                                        : 600.0) +
                                              i));
    }
  }
  AppendLines(tmp.path() / "r.jsonl", lines);
  const std::vector<std::filesystem::path> folders = {tmp.path()};
  const std::string markdown = RenderMarkdown(ReadResultFolders(folders), {}, "");
  EXPECT_NE(markdown.find("Ours: RRG-Info D=1 in 7.00 ± 0.00 actions (target 90%, 90.0%), "
                          "RRG-Info D=2 in 4.00 ± 0.00 actions (target 50%, 90.0%), "
                          "RRG-Info-Entropy never (best 80.0% at target 90%).\n"),
            std::string::npos)
      << markdown;
  EXPECT_NE(markdown.find("RRG-Info D=1 succeeds more often than RRG-Info-Entropy at 2 of 2 "
                          "targets, and takes fewer actions at 2 of 2."),
            std::string::npos)
      << markdown;
  // Medians 11, 101, 601.
  EXPECT_NE(markdown.find("Ours: 11.0 ms at depth 1 (median), ×9.2 at depth 2, ×54.6 at depth 3."),
            std::string::npos)
      << markdown;
}

TEST(ReportTest, MarkdownCalibrationTableFlagsAGoalRegionBelowNinetyFivePercent) {
  TempFolder tmp;
  std::vector<json> lines;
  for (int i = 0; i < 10; ++i)
    lines.push_back(CalibrationLine("cup/in/" + std::to_string(i), i, "cup", true, i < 9));
  lines.push_back(CalibrationLine("cup/out/0", 10, "cup", false, false));
  AppendLines(tmp.path() / "cal.jsonl", lines);
  const std::vector<std::filesystem::path> folders = {tmp.path()};
  const std::string markdown = RenderMarkdown(ReadResultFolders(folders), {}, "skipped: test");
  EXPECT_NE(
      markdown.find("| cup | 9/10 | 90.0% | 60.6% – 99.5% | 0/1 | 0.0% | 0.0% – 95.0% | **no** |"),
      std::string::npos)
      << markdown;
  EXPECT_NE(markdown.find("Figures: skipped: test"), std::string::npos);
}

// An episode line whose steps carry the poses a failure is classified by: the object starts
// at `start`, is at `after` once each earlier action is done, and the last step is a final
// grasp at `at` unless `at` is null.
json StepsLine(const std::string& id, bool success, const json& start,
               const std::vector<json>& after, const json& at) {
  json line = EpisodeLine("fig5", id, 0, "box", "rrg-info", 2, success, 3, 1.0, "high");
  line["true_pose"] = start;
  json steps = json::array();
  for (const json& pose : after) {
    steps.push_back({{"wrt", "end_touch"}, {"final_grasp", false}, {"object_after", pose}});
  }
  if (!at.is_null()) {
    steps.push_back({{"wrt", "grasp"},
                     {"final_grasp", true},
                     {"at", at},
                     // After the lift: far from the table, and not a push.
                     {"object_after", {{"x", 0.3}, {"y", 0.2}, {"theta_deg", 50.0}}}});
  }
  line["steps"] = steps;
  return line;
}

json Pose(double x, double y, double theta_deg) {
  return {{"x", x}, {"y", y}, {"theta_deg", theta_deg}};
}

TrialRecord Parsed(const json& line) { return ParseResultLine(line.dump(), {"f.jsonl", 1}); }

TEST(ReportTest, AFailedEpisodeIsClassifiedByItsSteps) {
  const json start = Pose(0.1, 0.0, 90.0);
  // No final grasp, or one at a risk still above δ = 0.1: the action limit.
  EXPECT_EQ(Parsed(StepsLine("a", false, start, {start, start}, nullptr)).failure,
            Failure::kActionLimit);
  json at_limit = StepsLine("a2", false, start, {start}, start);
  at_limit["steps"].back()["risk"] = 0.3;
  EXPECT_EQ(Parsed(at_limit).failure, Failure::kActionLimit);
  at_limit["steps"].back()["risk"] = 0.05;
  EXPECT_EQ(Parsed(at_limit).failure, Failure::kMissedGrasp);
  // Pushed 8 mm before the final grasp.
  const TrialRecord moved =
      Parsed(StepsLine("b", false, start, {Pose(0.108, 0.0, 90.0)}, Pose(0.108, 0.0, 90.0)));
  EXPECT_EQ(moved.failure, Failure::kObjectMoved);
  EXPECT_NEAR(moved.moved_m, 0.008, 1e-12);
  // Turned 5° (across ±180°) before it.
  EXPECT_EQ(
      Parsed(StepsLine("c", false, Pose(0, 0, 178), {Pose(0, 0, -177)}, Pose(0, 0, -177))).failure,
      Failure::kObjectMoved);
  // Not moved, aimed 4 mm off along world y: along the object's x, which is turned by 90°.
  const TrialRecord missed =
      Parsed(StepsLine("d", false, start, {Pose(0.1, 0.001, 90.0)}, Pose(0.1, 0.005, 91.0)));
  EXPECT_EQ(missed.failure, Failure::kMissedGrasp);
  ASSERT_TRUE(missed.aim_error.has_value());
  EXPECT_NEAR((*missed.aim_error)[0], 0.004, 1e-12);
  EXPECT_NEAR((*missed.aim_error)[1], 0.0, 1e-12);
  EXPECT_NEAR((*missed.aim_error)[2], 1.0, 1e-12);
  // A success has no failure; a failure without poses cannot be told.
  EXPECT_EQ(Parsed(StepsLine("e", true, start, {}, start)).failure, Failure::kNone);
  json bare = StepsLine("f", false, start, {start}, start);
  bare.erase("true_pose");
  EXPECT_EQ(Parsed(bare).failure, Failure::kUnknown);
}

TEST(ReportTest, AnEpisodeWhoseSimulationDivergedIsAFailureOfItsOwn) {
  const json start = Pose(0.0, 0.0, 0.0);
  // Its steps would say "missed grasp"; the divergence comes first.
  json diverged = StepsLine("fig5/box/0", false, start, {start}, Pose(0.0, 0.003, 2.0));
  diverged["outcome"]["diverged"] = "the simulation of WRT 'grasp' at … diverged";
  EXPECT_EQ(Parsed(diverged).failure, Failure::kDiverged);
  TempFolder tmp;
  AppendLines(tmp.path() / "fig5.jsonl",
              {diverged, StepsLine("fig5/box/1", false, start, {start}, Pose(0.0, 0.003, 2.0)),
               StepsLine("fig5/box/2", true, start, {start}, Pose(0.0, 0.001, 0.0))});
  const std::vector<std::filesystem::path> folders = {tmp.path()};
  const ResultSet results = ReadResultFolders(folders);
  const std::vector<FailureRow> rows = SummarizeFailures(results, SuiteKind::kFig5);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].diverged, 1);
  EXPECT_EQ(rows[0].missed_grasp, 1);
  const std::string markdown = RenderMarkdown(results, {}, "");
  EXPECT_NE(markdown.find("| box | RRG-Info D=2 | 2/3 (1 simulation diverged) | 0 | 0 | 1 |"),
            std::string::npos)
      << markdown;
}

TEST(ReportTest, MarkdownCountsFailuresByKindWithTheMedianMiss) {
  TempFolder tmp;
  const json start = Pose(0.0, 0.0, 0.0);
  AppendLines(tmp.path() / "fig5.jsonl",
              {StepsLine("fig5/box/0", false, start, {start}, nullptr),
               StepsLine("fig5/box/1", false, start, {Pose(0.02, 0, 0)}, Pose(0.02, 0, 0)),
               StepsLine("fig5/box/2", false, start, {start}, Pose(0.0, 0.003, 2.0)),
               StepsLine("fig5/box/3", false, start, {start}, Pose(0.0, -0.005, -4.0)),
               StepsLine("fig5/box/4", true, start, {start}, Pose(0.0, 0.001, 0.0))});
  const std::vector<std::filesystem::path> folders = {tmp.path()};
  const ResultSet results = ReadResultFolders(folders);
  const std::vector<FailureRow> rows = SummarizeFailures(results, SuiteKind::kFig5);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].trials, 5);
  EXPECT_EQ(rows[0].action_limit, 1);
  EXPECT_EQ(rows[0].object_moved, 1);
  EXPECT_EQ(rows[0].missed_grasp, 2);
  const std::string markdown = RenderMarkdown(results, {}, "");
  EXPECT_NE(markdown.find("| box | RRG-Info D=2 | 4/5 | 1 | 1 | 2 | 0.0 mm, 4.0 mm, 3.0° |"),
            std::string::npos)
      << markdown;
}

// An episode line whose searched steps predicted `predicted` and then had the filter's risk
// `realized`, one step each, ending with a final grasp at `final_risk` (none when negative).
json PredictionLine(const std::string& id, int index, bool success,
                    const std::vector<std::pair<double, double>>& steps, double final_risk) {
  json line = EpisodeLine("fig5", id, index, "box", "rrg-info", 1, success, 3, 1.0, "high");
  json list = json::array();
  for (const auto& [predicted, realized] : steps) {
    list.push_back({{"wrt", "end_touch"},
                    {"final_grasp", false},
                    {"risk", realized},
                    {"predicted_risk", predicted}});
  }
  // A step the termination rule chose: no prediction, and not counted.
  list.push_back(
      {{"wrt", "grasp"}, {"final_grasp", false}, {"risk", 0.5}, {"predicted_risk", nullptr}});
  if (final_risk >= 0.0) {
    list.push_back({{"wrt", "grasp"}, {"final_grasp", true}, {"risk", final_risk}});
  }
  line["steps"] = list;
  return line;
}

TEST(ReportTest, RiskBinsAreTenthsOfTheRiskScaleWithTheLastClosed) {
  EXPECT_EQ(RiskBin(0.0), 0);
  EXPECT_EQ(RiskBin(0.0999), 0);
  EXPECT_EQ(RiskBin(0.1), 1);
  // floor(10 · 0.7) is 7 and floor(10 · 0.3) is 3 here, but the bins compare with k/10.0.
  EXPECT_EQ(RiskBin(0.3), 3);
  EXPECT_EQ(RiskBin(std::nextafter(0.3, 0.0)), 2);
  EXPECT_EQ(RiskBin(0.7), 7);
  EXPECT_EQ(RiskBin(0.95), 9);
  EXPECT_EQ(RiskBin(1.0), 9) << "1 is in the last bin, not an eleventh";
  EXPECT_EQ(RiskBinLabel(0), "[0.0, 0.1)");
  EXPECT_EQ(RiskBinLabel(9), "[0.9, 1.0]");
}

TEST(ReportTest, PredictionsAreBinnedByThePredictedRiskAndComparedWithTheFilters) {
  TempFolder tmp;
  // Bin 0: (0.05, 0.10). Bin 1: (0.10, 0.30) and (0.15, 0.10), in two episodes. Bin 9:
  // (0.99, 0.90) and (1.00, 0.80). Binned by the realized risk, or by floor(10 p) without
  // the clamp, the counts and means below would differ.
  AppendLines(tmp.path() / "fig5.jsonl",
              {PredictionLine("fig5/box/0", 0, true, {{0.05, 0.10}, {0.10, 0.30}}, 0.05),
               PredictionLine("fig5/box/1", 1, false, {{0.15, 0.10}, {0.99, 0.90}}, 0.15),
               PredictionLine("fig5/box/2", 2, false, {{1.00, 0.80}}, 0.12),
               PredictionLine("fig5/box/3", 3, true, {}, 0.11)});
  const std::vector<std::filesystem::path> folders = {tmp.path()};
  const ResultSet results = ReadResultFolders(folders);
  const PredictionCalibration p = SummarizePredictions(results);
  EXPECT_EQ(p.steps, 5);
  EXPECT_EQ(p.episodes, 3);
  ASSERT_EQ(p.bins.size(), 3u);
  EXPECT_EQ(p.bins[0].bin, 0);
  EXPECT_EQ(p.bins[0].steps, 1);
  EXPECT_EQ(p.bins[1].bin, 1);
  EXPECT_EQ(p.bins[1].steps, 2);
  EXPECT_NEAR(p.bins[1].mean_predicted, 0.125, 1e-12);
  EXPECT_NEAR(p.bins[1].mean_realized, 0.2, 1e-12);
  EXPECT_NEAR(p.bins[1].mean_error(), -0.075, 1e-12);
  EXPECT_EQ(p.bins[2].bin, 9);
  EXPECT_EQ(p.bins[2].steps, 2);
  EXPECT_NEAR(p.bins[2].mean_predicted, 0.995, 1e-12);
  EXPECT_NEAR(p.bins[2].mean_realized, 0.85, 1e-12);
  ASSERT_TRUE(p.signed_error.has_value());
  // (−0.05 − 0.2 + 0.05 + 0.09 + 0.2) / 5.
  EXPECT_NEAR(p.signed_error->mean, 0.018, 1e-12);
  EXPECT_NEAR(p.mean_absolute_error, 0.118, 1e-12);

  // Final grasps at 0.05 (succeeded), 0.15, 0.12 (failed), 0.11 (succeeded).
  const GraspRiskCalibration g = SummarizeGraspRisk(results);
  EXPECT_EQ(g.grasps, 4);
  EXPECT_EQ(g.failures, 2);
  ASSERT_EQ(g.bins.size(), 2u);
  EXPECT_EQ(g.bins[0].bin, 0);
  EXPECT_EQ(g.bins[0].failures.trials, 1);
  EXPECT_EQ(g.bins[0].failures.successes, 0);
  EXPECT_EQ(g.bins[1].bin, 1);
  EXPECT_EQ(g.bins[1].failures.trials, 3);
  EXPECT_EQ(g.bins[1].failures.successes, 2);
  EXPECT_NEAR(g.bins[1].mean_risk, (0.15 + 0.12 + 0.11) / 3, 1e-12);
  const ProportionInterval expected = ClopperPearson(2, 3);
  EXPECT_EQ(g.bins[1].failures.lower, expected.lower);
  EXPECT_EQ(g.bins[1].failures.upper, expected.upper);

  const std::string markdown = RenderMarkdown(results, {}, "");
  EXPECT_NE(markdown.find("## Risk calibration"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("| [0.1, 0.2) | 2 | 0.125 | 0.200 | -0.075 |"), std::string::npos)
      << markdown;
  EXPECT_NE(markdown.find("| [0.9, 1.0] | 2 | 0.995 | 0.850 | +0.145 |"), std::string::npos)
      << markdown;
  EXPECT_NE(markdown.find("Over 5 steps of 3 episodes: mean signed error (predicted − realized) "
                          "+0.0180"),
            std::string::npos)
      << markdown;
  char interval[64];
  std::snprintf(interval, sizeof(interval), "%.1f%% – %.1f%%", 100 * expected.lower,
                100 * expected.upper);
  EXPECT_NE(markdown.find("| [0.1, 0.2) | 3 | 0.127 | 2 | 66.7% | " + std::string(interval) + " |"),
            std::string::npos)
      << markdown;
}

TEST(ReportTest, WithoutPredictionsTheRiskCalibrationSaysSoInOneLine) {
  TempFolder tmp;
  // Lines written before "predicted_risk" existed, and one without a final grasp.
  AppendLines(tmp.path() / "fig4.jsonl", Fig4Lines());
  const std::vector<std::filesystem::path> folders = {tmp.path()};
  const ResultSet results = ReadResultFolders(folders);
  EXPECT_EQ(SummarizePredictions(results).steps, 0);
  EXPECT_FALSE(SummarizePredictions(results).signed_error.has_value());
  const std::string markdown = RenderMarkdown(results, {}, "");
  EXPECT_NE(markdown.find("\nNo steps with a prediction.\n"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("\nNo final grasps with a risk.\n"), std::string::npos) << markdown;
  EXPECT_EQ(markdown.find("| predicted risk |"), std::string::npos) << "no empty table";
}

TEST(ReportTest, APredictedRiskOutsideZeroToOneIsAnErrorNamingTheStep) {
  json line = PredictionLine("fig5/box/0", 0, true, {{0.05, 0.10}}, 0.05);
  line["steps"][0]["predicted_risk"] = 1.5;
  EXPECT_THROWS_MESSAGE(Parsed(line), Error,
                        "f.jsonl:1: steps[0].predicted_risk must be a number in [0, 1], got 1.5");
  line["steps"][0]["predicted_risk"] = 0.5;
  line["steps"][0].erase("risk");
  EXPECT_THROWS_MESSAGE(Parsed(line), Error,
                        "f.jsonl:1: steps[0].risk must be a number in [0, 1], got nothing");
}

// Three missed grasps and one push of the box, and one missed grasp of the can, in fig5.
ResultSet FailuresToView(TempFolder& tmp) {
  const json start = Pose(0.0, 0.0, 0.0);
  std::vector<json> lines;
  for (int i = 0; i < 3; ++i) {
    lines.push_back(StepsLine("fig5/box/rrg-info-d2/t0.90/" + std::to_string(i), false, start,
                              {start}, Pose(0.0, 0.003, 2.0)));
  }
  lines.push_back(StepsLine("fig5/box/rrg-info-d2/t0.90/3", false, start, {Pose(0.02, 0, 0)},
                            Pose(0.02, 0, 0)));
  json can = StepsLine("fig5/can/rrg-info-d2/t0.90/0", false, start, {start}, Pose(0.0, 0.01, 0));
  can["trial"]["object"] = "can";
  lines.push_back(can);
  lines.push_back(StepsLine("fig5/box/rrg-info-d2/t0.90/4", true, start, {start}, start));
  AppendLines(tmp.path() / "results.jsonl", lines);
  const std::vector<std::filesystem::path> folders = {tmp.path()};
  return ReadResultFolders(folders);
}

std::vector<std::string> Ids(const std::vector<const TrialRecord*>& records) {
  std::vector<std::string> ids;
  for (const TrialRecord* record : records) ids.push_back(record->id);
  return ids;
}

TEST(ReportTest, TheViewSampleIsTheFirstFailuresOfEachGroupAndCause) {
  TempFolder tmp;
  const ResultSet results = FailuresToView(tmp);
  EXPECT_EQ(
      Ids(SampleFailedEpisodes(results, 2)),
      (std::vector<std::string>{"fig5/box/rrg-info-d2/t0.90/0", "fig5/box/rrg-info-d2/t0.90/1",
                                "fig5/box/rrg-info-d2/t0.90/3", "fig5/can/rrg-info-d2/t0.90/0"}));
  EXPECT_EQ(SampleFailedEpisodes(results, 1).size(), 3u);
  EXPECT_TRUE(SampleFailedEpisodes(results, 0).empty());
  EXPECT_THROWS_MESSAGE(SampleFailedEpisodes(results, -1), Error, "--views must be >= 0, got -1");

  // Failures whose lines lack the steps are of no kind with pages: the report says nothing
  // of pages.
  TempFolder bare;
  AppendLines(bare.path() / "fig4.jsonl", Fig4Lines());
  const std::vector<std::filesystem::path> folders = {bare.path()};
  const ResultSet unknown = ReadResultFolders(folders);
  EXPECT_TRUE(SampleFailedEpisodes(unknown, 2).empty());
  EXPECT_EQ(RenderMarkdown(unknown, {}, "", FailureViews{.per_cause = 2}).find("Viewer pages"),
            std::string::npos);
}

TEST(ReportTest, AViewFileNameKeepsOnlySafeCharactersOfTheTrialId) {
  EXPECT_EQ(ViewFileName("fig5/box/rrg-goal/t0.90/3"), "views/fig5_box_rrg-goal_t0.90_3.html");
  EXPECT_EQ(ViewFileName("a b/../<x>"), "views/a_b_..__x_.html");
}

TEST(ReportTest, ARerunThatMatchesItsLineHasNoDifferences) {
  const json line =
      StepsLine("fig5/box/0", false, Pose(0, 0, 0), {Pose(0, 0, 0)}, Pose(0.0, 0.003, 2.0));
  json rerun = line;
  rerun["steps"].back()["at"]["x"] = 1e-13;  // Read back from JSON: equal within 1e-9.
  rerun["view"] = json::object();            // More keys are fine.
  EXPECT_TRUE(EpisodeDifferences(line, rerun).empty());
}

TEST(ReportTest, ARerunThatDiffersSaysInWhat) {
  const json line =
      StepsLine("fig5/box/0", false, Pose(0, 0, 0), {Pose(0, 0, 0)}, Pose(0.0, 0.003, 2.0));
  json rerun = line;
  rerun["outcome"]["actions"] = 4;
  rerun["steps"][0]["wrt"] = "sweep";
  rerun["steps"].back()["at"]["y"] = 0.004;
  const std::vector<std::string> differences = EpisodeDifferences(line, rerun);
  ASSERT_EQ(differences.size(), 3u);
  EXPECT_EQ(differences[0], "steps[0].wrt \"end_touch\", re-run \"sweep\"");
  EXPECT_EQ(differences[1], "outcome.actions 3, re-run 4");
  EXPECT_EQ(differences[2].substr(0, 15), "last step's at ");

  json shorter = line;
  shorter["steps"].erase(0);
  shorter["true_pose"]["x"] = 0.01;
  const std::vector<std::string> more = EpisodeDifferences(line, shorter);
  ASSERT_GE(more.size(), 2u);
  EXPECT_EQ(more[0],
            "true_pose {\"theta_deg\":0.0,\"x\":0.0,\"y\":0.0}, re-run "
            "{\"theta_deg\":0.0,\"x\":0.01,\"y\":0.0}");
  EXPECT_EQ(more[1], "steps 2, re-run 1");
}

TEST(ReportTest, WhyEpisodesFailedLinksEachCausesViewsAndMarksARerunThatDiffers) {
  TempFolder tmp;
  const ResultSet results = FailuresToView(tmp);
  FailureViews views;
  views.per_cause = 2;
  const auto link = [&](const std::string& id, RerunStatus status, const std::string& detail) {
    views.links[{SuiteKind::kFig5, id}] = {
        status, status == RerunStatus::kNotRerun ? "" : ViewFileName(id), detail};
  };
  link("fig5/box/rrg-info-d2/t0.90/0", RerunStatus::kReproduced, "");
  link("fig5/box/rrg-info-d2/t0.90/1", RerunStatus::kDiffers, "outcome.actions 3, re-run 4");
  link("fig5/box/rrg-info-d2/t0.90/3", RerunStatus::kReproduced, "");
  link("fig5/can/rrg-info-d2/t0.90/0", RerunStatus::kNotRerun, "unknown object 'can'");
  const std::string markdown = RenderMarkdown(results, {}, "", views);
  EXPECT_NE(markdown.find("| box | RRG-Info D=2 | 4/5 | 1 ([#3](views/fig5_box_rrg-info-d2_t0.90_3."
                          "html)) | 0 | 3 ([#0](views/fig5_box_rrg-info-d2_t0.90_0.html), [#1 "
                          "re-run differs](views/fig5_box_rrg-info-d2_t0.90_1.html)) |"),
            std::string::npos)
      << markdown;
  EXPECT_NE(markdown.find("| can | RRG-Info D=2 | 1/1 | 0 | 0 | 1 (#0 not re-run) |"),
            std::string::npos)
      << markdown;
  EXPECT_NE(markdown.find("Viewer pages of 4 failed episodes (up to 2 per cell"),
            std::string::npos);
  EXPECT_NE(markdown.find(": 2 reproduced their results line, 1 re-run differs, 1 not re-run."),
            std::string::npos)
      << markdown;
  EXPECT_NE(markdown.find("- `fig5/box/rrg-info-d2/t0.90/1`: re-run differs: outcome.actions 3, "
                          "re-run 4\n"),
            std::string::npos);
  EXPECT_NE(markdown.find("- `fig5/can/rrg-info-d2/t0.90/0`: not re-run: unknown object 'can'\n"),
            std::string::npos);

  // Without views, the table is as it was.
  const std::string plain = RenderMarkdown(results, {}, "");
  EXPECT_NE(plain.find("| box | RRG-Info D=2 | 4/5 | 1 | 0 | 3 |"), std::string::npos) << plain;
  EXPECT_EQ(plain.find("Viewer pages"), std::string::npos);
}

}  // namespace
}  // namespace tactex::experiment::report
