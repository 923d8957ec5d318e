#include "tactex/experiment/results.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "tactex/common/error.h"
#include "tactex/io/config_json.h"
#include "testing/expect_throws_message.h"
#include "testing/temp_dir.h"

namespace tactex::experiment {
namespace {

namespace fs = std::filesystem;

// Each test writes under a fresh folder of its own (root_), removed at the end.
class ResultsFolderTest : public ::testing::Test {
 protected:

  static Manifest ManifestOf(const std::string& suite_name, uint64_t seed = 1,
                             Shard shard = {0, 1}) {
    const Suite suite = MakeSuite(
        {.name = suite_name, .objects = {"can"}, .trials = 2, .seed = seed}, PaperObjects());
    return Manifest::For(suite, shard);
  }

  static nlohmann::json Line(const std::string& id, int value) {
    return {{"suite", "fig5"}, {"trial", {{"id", id}}}, {"value", value}, {"note", "a\nb"}};
  }

  static std::string Slurp(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream buffer;
    buffer << in.rdbuf();
    return buffer.str();
  }

  tactex::testing::TempDir temp_;
  const fs::path& root_ = temp_.path();
};

TEST_F(ResultsFolderTest, ManifestRoundTripsAndNamesItsDifferences) {
  const Manifest a = ManifestOf("fig5");
  EXPECT_EQ(a.suite_trials, 2 * 3);
  EXPECT_EQ(a.shard_trials, 6);
  EXPECT_EQ(a.version, std::string(TactexVersion()));
  EXPECT_FALSE(Manifest::FromJson(a.ToJson()).Difference(a));
  const std::optional<std::string> other_suite = a.Difference(ManifestOf("fig4"));
  ASSERT_TRUE(other_suite);
  EXPECT_NE(other_suite->find("suite fig5"), std::string::npos) << *other_suite;
  EXPECT_NE(other_suite->find("suite fig4"), std::string::npos) << *other_suite;
  EXPECT_TRUE(a.Difference(ManifestOf("fig5", 2)));
  EXPECT_TRUE(a.Difference(ManifestOf("fig5", 1, {1, 2})));
  Manifest newer = a;
  newer.version = "9.9.9";
  EXPECT_TRUE(a.Difference(newer));
  EXPECT_THROWS_MESSAGE(Manifest::FromJson({{"suite", "fig5"}}), Error,
                        "manifest.json: ", "key 'seed' not found");
}

TEST_F(ResultsFolderTest, AppendsCompleteLinesAndResumesThem) {
  const fs::path dir = root_ / "run";
  const Manifest manifest = ManifestOf("fig5");
  {
    auto folder = ResultsFolder::Open(dir, manifest, /*resume=*/false);
    folder->Append(Line("fig5/can/open-loop/t0.90/0", 1));
    folder->Append(Line("fig5/can/open-loop/t0.90/1", 2));
  }
  EXPECT_TRUE(fs::exists(dir / ResultsFolder::kManifestFile));
  EXPECT_FALSE(fs::exists(dir / "manifest.json.tmp"));
  const ResultsContents read = ReadResults(dir / ResultsFolder::kResultsFile);
  ASSERT_EQ(read.lines.size(), 2u);
  EXPECT_EQ(read.lines[1]["value"], 2);
  EXPECT_EQ(read.lines[1]["note"], "a\nb") << "a newline inside a string stays inside its line";
  EXPECT_EQ(read.ignored_lines, 0);
  EXPECT_FALSE(read.ends_mid_line);

  auto resumed = ResultsFolder::Open(dir, manifest, /*resume=*/true);
  EXPECT_EQ(resumed->existing().lines.size(), 2u);
  resumed->Append(Line("fig5/can/open-loop/t0.90/2", 3));
  EXPECT_EQ(ReadResults(dir / ResultsFolder::kResultsFile).lines.size(), 3u);
}

TEST_F(ResultsFolderTest, OpenCheckedOpensAsOpenDoesWithTheResultsItIsGiven) {
  const Manifest manifest = ManifestOf("fig5");
  // A new folder: created, with its manifest.
  const fs::path fresh = root_ / "fresh";
  ResultsFolder::OpenChecked(fresh, manifest, ResultsFolder::Check(fresh, manifest, false))
      ->Append(Line("fig5/can/open-loop/t0.90/0", 1));
  EXPECT_EQ(ResultsFolder::Check(fresh, manifest, /*resume=*/true).lines.size(), 1u);
  // After a torn last line, as ReadResults reports it, the append starts a new line.
  const fs::path file = fresh / ResultsFolder::kResultsFile;
  std::ofstream(file, std::ios::binary | std::ios::app) << R"({"suite": "fig5", "tri)";
  auto folder = ResultsFolder::OpenChecked(fresh, manifest, ReadResults(file, true));
  EXPECT_TRUE(folder->existing().ends_mid_line);
  folder->Append(Line("fig5/can/open-loop/t0.90/1", 2));
  const ResultsContents read = ReadResults(file);
  ASSERT_EQ(read.lines.size(), 2u);
  EXPECT_EQ(read.lines[1]["value"], 2);
  EXPECT_EQ(read.ignored_lines, 1);
}

TEST_F(ResultsFolderTest, ATornLastLineIsIgnoredAndTheNextAppendStartsANewLine) {
  const fs::path dir = root_ / "run";
  const Manifest manifest = ManifestOf("fig5");
  ResultsFolder::Open(dir, manifest, false)->Append(Line("fig5/can/open-loop/t0.90/0", 1));
  const fs::path file = dir / ResultsFolder::kResultsFile;
  {
    // What a run killed in the middle of a write would leave (were write() not atomic).
    std::ofstream out(file, std::ios::binary | std::ios::app);
    out << R"({"suite": "fig5", "trial": {"id": "fig5/can/open-)";
  }
  const std::string before = Slurp(file);
  const ResultsContents torn = ReadResults(file);
  EXPECT_EQ(torn.lines.size(), 1u);
  EXPECT_EQ(torn.ignored_lines, 1);
  EXPECT_TRUE(torn.ends_mid_line);

  auto folder = ResultsFolder::Open(dir, manifest, true);
  EXPECT_EQ(folder->existing().ignored_lines, 1);
  folder->Append(Line("fig5/can/open-loop/t0.90/1", 2));
  const std::string after = Slurp(file);
  ASSERT_GE(after.size(), before.size());
  EXPECT_EQ(after.substr(0, before.size()), before) << "nothing is truncated or rewritten";
  const ResultsContents read = ReadResults(file);
  ASSERT_EQ(read.lines.size(), 2u);
  EXPECT_EQ(read.lines[1]["trial"]["id"], "fig5/can/open-loop/t0.90/1");
  EXPECT_EQ(read.ignored_lines, 1);
  EXPECT_FALSE(read.ends_mid_line);
}

TEST_F(ResultsFolderTest, AFolderWithResultsNeedsResumeAndTheSameRun) {
  const fs::path dir = root_ / "run";
  ResultsFolder::Open(dir, ManifestOf("fig5"), false)->Append(Line("x", 1));
  const std::string manifest_before = Slurp(dir / ResultsFolder::kManifestFile);
  const std::string results_before = Slurp(dir / ResultsFolder::kResultsFile);
  EXPECT_THROWS_MESSAGE(ResultsFolder::Open(dir, ManifestOf("fig5"), false), Error,
                        "--out " + dir.string() + " already holds results", "pass --resume");
  EXPECT_THROWS_MESSAGE(ResultsFolder::Open(dir, ManifestOf("fig4"), true), Error,
                        "--out " + dir.string() + " cannot be resumed by this run",
                        "this run is suite fig4, seed 1, shard 0/1");
  EXPECT_THROWS_MESSAGE(ResultsFolder::Open(dir, ManifestOf("fig5", 7), true), Error,
                        "this run is suite fig5, seed 7, shard 0/1");
  EXPECT_THROWS_MESSAGE(ResultsFolder::Open(dir, ManifestOf("fig5", 1, {1, 3}), true), Error,
                        "this run is suite fig5, seed 1, shard 1/3");
  EXPECT_EQ(Slurp(dir / ResultsFolder::kManifestFile), manifest_before);
  EXPECT_EQ(Slurp(dir / ResultsFolder::kResultsFile), results_before);
}

TEST_F(ResultsFolderTest, OneWriterAtATime) {
  const fs::path dir = root_ / "run";
  auto first = ResultsFolder::Open(dir, ManifestOf("fig5"), false);
  EXPECT_THROWS_MESSAGE(
      ResultsFolder::Open(dir, ManifestOf("fig5"), true), Error,
      "--out " + dir.string() + " is being written by another tactex experiment right now");
  first.reset();
  EXPECT_NO_THROW(ResultsFolder::Open(dir, ManifestOf("fig5"), true));
}

TEST_F(ResultsFolderTest, OnlyNewOrEmptyFoldersStartARun) {
  const fs::path empty = root_ / "empty";
  fs::create_directories(empty);
  EXPECT_NO_THROW(ResultsFolder::Open(empty, ManifestOf("fig5"), false));
  EXPECT_TRUE(fs::exists(empty / ResultsFolder::kManifestFile));

  // --resume of a folder that does not exist yet starts it (a requeued cluster job).
  EXPECT_NO_THROW(ResultsFolder::Open(root_ / "new", ManifestOf("fig5"), true));

  const fs::path other = root_ / "other";
  fs::create_directories(other);
  std::ofstream(other / "notes.txt") << "mine\n";
  EXPECT_THROWS_MESSAGE(ResultsFolder::Check(other, ManifestOf("fig5"), true), Error,
                        "--out " + other.string() + " is not empty and holds no manifest.json");
  EXPECT_FALSE(fs::exists(other / ResultsFolder::kManifestFile));
  std::ofstream(root_ / "file") << "x";
  EXPECT_THROWS_MESSAGE(ResultsFolder::Check(root_ / "file", ManifestOf("fig5"), false), Error,
                        "--out " + (root_ / "file").string() + " exists and is not a folder");
}

TEST_F(ResultsFolderTest, AFolderThatCannotBeMadeIsRefusedByTheCheckAndLeavesNothing) {
  std::ofstream(root_ / "file") << "x";
  EXPECT_THROWS_MESSAGE(ResultsFolder::Check(root_ / "file" / "results", ManifestOf("fig5"), false),
                        Error,
                        testing::Exactly("--out " + (root_ / "file" / "results").string() +
                                         ": cannot create: Not a directory"));
  // A folder that can be made passes, and the check leaves no trace of its probe.
  EXPECT_NO_THROW(ResultsFolder::Check(root_ / "a" / "b" / "c", ManifestOf("fig5"), false));
  EXPECT_FALSE(fs::exists(root_ / "a"));
  const fs::path empty = root_ / "empty";
  fs::create_directories(empty);
  EXPECT_NO_THROW(ResultsFolder::Check(empty, ManifestOf("fig5"), false));
  EXPECT_TRUE(fs::is_empty(empty));
}

TEST_F(ResultsFolderTest, TheManifestNamesTheWorldAndAnOldOneRanInMujoco) {
  Manifest geometric = ManifestOf("fig5");
  geometric.world = "geometric";
  const std::optional<std::string> difference = ManifestOf("fig5").Difference(geometric);
  ASSERT_TRUE(difference);
  EXPECT_NE(difference->find("world geometric"), std::string::npos) << *difference;
  nlohmann::json old = ManifestOf("fig5").ToJson();
  old.erase("world");
  EXPECT_EQ(Manifest::FromJson(old).world, "mujoco");
}

TEST_F(ResultsFolderTest, TheManifestNamesTheBeliefAndTheAimAndAnOldOneRanThePapers) {
  Suite suite =
      MakeSuite({.name = "fig5", .objects = {"can"}, .trials = 2, .seed = 1}, PaperObjects());
  suite.adaptive_belief = true;
  suite.aim = planning::AimRule::kGoalMass;
  const Manifest adaptive = Manifest::For(suite, {0, 1});
  EXPECT_EQ(adaptive.belief, "adaptive");
  EXPECT_EQ(adaptive.aim, "goal-mass");
  const std::optional<std::string> difference = ManifestOf("fig5").Difference(adaptive);
  ASSERT_TRUE(difference);
  EXPECT_NE(difference->find("belief adaptive, aim goal-mass"), std::string::npos) << *difference;
  nlohmann::json old = adaptive.ToJson();
  old.erase("belief");
  old.erase("aim");
  const Manifest read = Manifest::FromJson(old);
  EXPECT_EQ(read.belief, "fixed");
  EXPECT_EQ(read.aim, "map");
}

TEST_F(ResultsFolderTest, TheManifestNamesTheWristAndTheWorldOptionsAndAnOldOneHadNeither) {
  Suite suite =
      MakeSuite({.name = "fig5", .objects = {"can"}, .trials = 2, .seed = 1}, PaperObjects());
  suite.wrist_sensing = false;
  suite.world_options = {{"wrist", {{"force_threshold_n", 5.0}}}};
  const Manifest changed = Manifest::For(suite, {0, 1});
  EXPECT_EQ(changed.wrist, "off");
  EXPECT_EQ(changed.world_options["wrist"]["force_threshold_n"], 5.0);
  const std::optional<std::string> difference = ManifestOf("fig5").Difference(changed);
  ASSERT_TRUE(difference);
  EXPECT_NE(difference->find("wrist off, world options {\"wrist\":{\"force_threshold_n\":5.0}}"),
            std::string::npos)
      << *difference;
  EXPECT_EQ(ManifestOf("fig5").wrist, "on");
  nlohmann::json old = changed.ToJson();
  old.erase("wrist");
  old.erase("world_options");
  const Manifest read = Manifest::FromJson(old);
  EXPECT_EQ(read.wrist, "off");
  EXPECT_TRUE(read.world_options.empty());
}

TEST_F(ResultsFolderTest, TheManifestNamesTheEstimatorsAndThePlannersOptionsAndAnOldOneHadNone) {
  Suite suite =
      MakeSuite({.name = "fig5", .objects = {"can"}, .trials = 2, .seed = 1}, PaperObjects());
  suite.estimator_options = {{"observation", {{"sigma_pad_location_m", 0.003}}}};
  suite.planner_options = {{"reduction", {{"max_branches", 8}}}};
  const Manifest changed = Manifest::For(suite, {0, 1});
  const std::optional<std::string> difference = ManifestOf("fig5").Difference(changed);
  ASSERT_TRUE(difference);
  EXPECT_NE(
      difference->find("estimator options {\"observation\":{\"sigma_pad_location_m\":0.003}}, "
                       "planner options {\"reduction\":{\"max_branches\":8}}"),
      std::string::npos)
      << *difference;
  const Manifest read = Manifest::FromJson(changed.ToJson());
  EXPECT_EQ(read.estimator_options, suite.estimator_options);
  EXPECT_EQ(read.planner_options, suite.planner_options);
  nlohmann::json old = changed.ToJson();
  old.erase("estimator_options");
  old.erase("planner_options");
  const Manifest before = Manifest::FromJson(old);
  EXPECT_TRUE(before.estimator_options.empty());
  EXPECT_TRUE(before.planner_options.empty());
}

TEST_F(ResultsFolderTest, ReadingSkipsWhatIsNotAResultLine) {
  const fs::path file = root_ / "results.jsonl";
  std::ofstream(file) << "{\"trial\": {\"id\": \"a\"}}\n\n[1, 2]\n{\"trial\": 3}\nnot json\n"
                         "{\"trial\": {\"id\": \"b\"}}\n";
  const ResultsContents read = ReadResults(file);
  ASSERT_EQ(read.lines.size(), 2u);
  EXPECT_EQ(read.lines[1]["trial"]["id"], "b");
  EXPECT_EQ(read.ignored_lines, 3);
  EXPECT_TRUE(ReadResults(root_ / "absent.jsonl").lines.empty());
}

TEST_F(ResultsFolderTest, OutcomesKeepTheTrialAndHowItEnded) {
  const nlohmann::json line = {{"suite", "fig5"},
                               {"trial", {{"id", "fig5/can/rrg-goal/t0.90/0"}}},
                               {"outcome", {{"success", true}, {"actions", 3}}},
                               {"steps", nlohmann::json::array({{{"wrt", "grasp"}}})},
                               {"wall_ms", 12.0}};
  const nlohmann::json outcome = OutcomeOf(line);
  EXPECT_EQ(outcome["trial"], line["trial"]);
  EXPECT_EQ(outcome["outcome"], line["outcome"]);
  EXPECT_FALSE(outcome.contains("steps"));
  EXPECT_FALSE(outcome.contains("wall_ms"));
  const fs::path file = root_ / "results.jsonl";
  std::ofstream(file) << line.dump() << "\n";
  EXPECT_EQ(ReadResults(file, /*outcomes_only=*/true).lines.at(0), outcome);
  EXPECT_EQ(ReadResults(file).lines.at(0), line);
}

TEST_F(ResultsFolderTest, TheManifestRecordsTheTrialsConfigAndResumesOnlyTheSame) {
  const Manifest manifest = ManifestOf("fig5");
  EXPECT_EQ(manifest.config, io::ConfigToJson(BaseTrialConfig(), io::ConfigFields::kResults));
  const fs::path dir = root_ / "out";
  ResultsFolder::Open(dir, manifest, false)->Append(Line("fig5/can/open-loop/t0.90/0", 1));
  std::ifstream in(dir / ResultsFolder::kManifestFile);
  const nlohmann::json written = nlohmann::json::parse(in);
  EXPECT_EQ(written.at("config").at("filter").at("observation").at("leaf_radius_m"), 0.005);
  // The same command resumes its own folder (the config read back compares equal).
  EXPECT_NO_THROW(ResultsFolder::Open(dir, manifest, true));
  Manifest other = manifest;
  other.config["filter"]["explain_sigmas"] = 5.0;
  const std::optional<std::string> difference = Manifest::FromJson(written).Difference(other);
  ASSERT_TRUE(difference);
  EXPECT_EQ(*difference,
            "its trials ran with another config (config/filter/explain_sigmas is 4.0 there, 5.0 "
            "in this run)");
  nlohmann::json older = written;
  older.erase("config");
  EXPECT_EQ(Manifest::FromJson(older).Difference(manifest),
            "it records no trial config (an older tactex wrote it)");
}

}  // namespace
}  // namespace tactex::experiment
