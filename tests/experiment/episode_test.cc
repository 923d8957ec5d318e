#include "tactex/experiment/episode.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "tactex/common/error.h"
#include "tactex/io/config_json.h"
#include "testing/execution_context.h"
#include "testing/expect_throws_message.h"
#include "testing/hands.h"
#include "testing/paths.h"
#include "testing/shipped.h"
#include "testing/temp_dir.h"

namespace tactex::experiment {
namespace {

using Models = testing::ShippedScene;

const Models& Can() { return testing::Shipped("can"); }

EpisodeConfig HighUncertainty(planning::Strategy strategy, uint64_t seed) {
  EpisodeConfig config;
  config.strategy = strategy;
  config.uncertainty = Uncertainty::High();
  config.seed = seed;
  return config;
}

TEST(EpisodeConfigTest, WorldOptionsAndTheWristChangeTheWorldsAloneNotTheEstimators) {
  EpisodeConfig config;
  const nlohmann::json estimator = io::ConfigToJson(config.filter);
  ApplyWorldOptions(
      {{"wrist", {{"force_threshold_n", 5.0}}}, {"fingertip_location_noise_m", 0.004}}, &config);
  EXPECT_EQ(config.world.wrist.force_threshold_n, 5.0);
  EXPECT_EQ(config.world.fingertip_location_noise_m, 0.004);
  // The physics of a mismatch experiment (docs/experiments.md, "Physics mismatch").
  ApplyWorldOptions({{"object_friction_scale", 0.5}, {"object_mass_scale", 2.0}}, &config);
  EXPECT_EQ(config.world.object_friction_scale, 0.5);
  EXPECT_EQ(config.world.object_mass_scale, 2.0);
  EXPECT_EQ(config.world.table_friction_scale, 1.0);
  EXPECT_EQ(config.world.wrist.force_threshold_n, 5.0);
  EXPECT_EQ(io::ConfigToJson(config.filter), estimator);
  // The geometric world's options are its own.
  config.world_kind = world::WorldKind::kGeometric;
  ApplyWorldOptions({{"simulator", {{"wrist_sensing", false}}}}, &config);
  EXPECT_FALSE(config.geometric_world.simulator.wrist_sensing);
  EXPECT_TRUE(config.world.wrist.enabled);
  EXPECT_THROWS_MESSAGE(ApplyWorldOptions({{"wrist", {{"enabled", false}}}}, &config), Error,
                        testing::Exactly("wrist is not a config field"));
  // The wrist, on or off, in both worlds at once.
  config.SetWristSensing(false);
  EXPECT_FALSE(config.world.wrist.enabled);
  EXPECT_FALSE(config.geometric_world.simulator.wrist_sensing);
  EXPECT_TRUE(EpisodeConfig::DefaultGeometricWorld().simulator.wrist_sensing);
}

TEST(EpisodeConfigTest, EstimatorAndPlannerOptionsChangeTheirConfigsAloneNotTheWorlds) {
  EpisodeConfig config;
  const nlohmann::json world = io::ConfigToJson(config.world);
  const nlohmann::json lookahead = io::ConfigToJson(config.lookahead);
  ApplyCheckedEstimatorOptions({{"observation", {{"sigma_pad_location_m", 0.003}}},
                                {"transition", {{"contact_motion", "push"}}}},
                               "--estimator-option", &config);
  EXPECT_EQ(config.filter.observation.sigma_pad_location_m, 0.003);
  EXPECT_EQ(config.filter.transition.contact_motion, estimation::ContactMotion::kPush);
  EXPECT_EQ(io::ConfigToJson(config.world), world);
  EXPECT_EQ(io::ConfigToJson(config.lookahead), lookahead);
  const nlohmann::json filter = io::ConfigToJson(config.filter);
  ApplyCheckedPlannerOptions({{"reduction", {{"max_branches", 8}}}}, "--planner-option", &config);
  EXPECT_EQ(config.lookahead.reduction.max_branches, 8);
  EXPECT_EQ(io::ConfigToJson(config.filter), filter);
  EXPECT_EQ(io::ConfigToJson(config.world), world);
  // A field that is not there, and a value out of range, named by their paths; the config
  // keeps what it had.
  EXPECT_THROWS_MESSAGE(
      ApplyCheckedEstimatorOptions({{"observation", {{"sigma_pad_m", 0.003}}}},
                                   "--estimator-option", &config),
      Error, testing::Exactly("--estimator-option: observation.sigma_pad_m is not a config field"));
  EXPECT_THROWS_MESSAGE(
      ApplyCheckedEstimatorOptions({{"observation", {{"sigma_pad_location_m", -1.0}}}},
                                   "--estimator-option", &config),
      Error, "--estimator-option: observation.sigma_pad_location_m");
  EXPECT_THROWS_MESSAGE(ApplyCheckedPlannerOptions({{"reduction", {{"max_branches", 0}}}},
                                                   "--planner-option", &config),
                        Error, "--planner-option: reduction.max_branches");
  EXPECT_EQ(config.filter.observation.sigma_pad_location_m, 0.003);
  EXPECT_EQ(config.lookahead.reduction.max_branches, 8);
}

TEST(EpisodeTest, RrgGoalOnTheCanAtHighUncertaintyBeatsOpenLoop) {
  const Models& can = Can();
  const EpisodeRunner runner(can.object, can.hand, can.sdf, tactex::testing::CacheDir(),
                             tactex::testing::SharedContext());
  constexpr int kEpisodes = 20;
  int rrg_successes = 0;
  int open_loop_successes = 0;
  for (uint64_t seed = 1; seed <= kEpisodes; ++seed) {
    const EpisodeResult rrg = runner.Run(HighUncertainty(planning::Strategy::kRrgGoal, seed));
    ASSERT_FALSE(rrg.steps.empty());
    EXPECT_LE(rrg.actions, 10);
    // Counted only when it grasped because ρ0 fell below δ, not because it ran out of actions.
    const bool converged = rrg.steps.size() >= 2 && rrg.steps[rrg.steps.size() - 2].risk < 0.1 &&
                           rrg.steps.back().reason != "action limit";
    if (!converged || !rrg.success) {
      std::printf("seed %llu: %s, %s\n", static_cast<unsigned long long>(seed),
                  converged ? "risk below threshold" : "risk stayed above threshold",
                  rrg.success ? "in the goal region" : "outside the goal region");
    }
    rrg_successes += converged && rrg.success;
    const EpisodeResult open = runner.Run(HighUncertainty(planning::Strategy::kOpenLoop, seed));
    EXPECT_EQ(open.actions, 1);
    EXPECT_EQ(open.true_pose.x_m, rrg.true_pose.x_m) << "the same seed draws the same pose";
    open_loop_successes += open.success;
  }
  std::printf("RRG-Goal %d/%d, open-loop %d/%d successes\n", rrg_successes, kEpisodes,
              open_loop_successes, kEpisodes);
  // The true poses are drawn from the prior itself (DrawTruePose). Measured on seeds 1-20:
  // 17 of 20, and 16 once the arm servo stopped ringing (MujocoWorldOptions); with the
  // poses drawn from within the grid, as before issue 14, 18 or more. Every change to the
  // physics moves this count, so the bar is a regression bound, not the last sample: at a
  // true rate of 80%, 20 episodes give fewer than 13 successes with probability 3%.
  EXPECT_GE(rrg_successes, 13);
  EXPECT_LE(open_loop_successes, rrg_successes - 8);
}

TEST(EpisodeTest, RunsInTheGeometricWorldWhereTouchesNeverMoveTheObject) {
  const Models& can = Can();
  const EpisodeRunner runner(can.object, can.hand, can.sdf, tactex::testing::CacheDir(),
                             tactex::testing::SharedContext());
  EpisodeConfig config = HighUncertainty(planning::Strategy::kRrgGoal, 4);
  config.world_kind = world::WorldKind::kGeometric;
  const EpisodeResult result = runner.Run(config);
  ASSERT_FALSE(result.steps.empty());
  int contacts = 0;
  for (const EpisodeStep& step : result.steps) {
    EXPECT_EQ(step.object_after.x_m, result.true_pose.x_m);
    EXPECT_EQ(step.object_after.y_m, result.true_pose.y_m);
    EXPECT_EQ(step.object_after.theta_rad, result.true_pose.theta_rad);
    contacts += step.num_contacts;
  }
  EXPECT_GT(contacts, 0) << "the grasp touches the can";
  EXPECT_EQ(ToJson(result)["world"], "geometric");
  // The same seed gives the same episode in this world too.
  nlohmann::json again = ToJson(runner.Run(config));
  nlohmann::json first = ToJson(result);
  for (nlohmann::json* json : {&first, &again}) {
    json->erase("wall_ms");
    json->erase("compile_ms");
    for (nlohmann::json& step : (*json)["steps"]) {
      for (const char* key : {"select_ms", "update_ms", "simulate_ms"}) step.erase(key);
    }
  }
  EXPECT_EQ(first, again);
}

// The can's goal region is ±4 mm along x: the fixed grid's 9.7 mm cells cannot aim that
// finely, the adaptive belief's fine lattice can. In the geometric world, where touches never
// move the object, the final grasp's aim error along x is the estimator's alone. Measured on
// seeds 1-8: median 2.03 mm on the fixed grid, 1.05 mm adaptive.
TEST(EpisodeTest, TheAdaptiveBeliefAimsTheCansFinalGraspCloserThanTheFixedGrid) {
  const Models& can = Can();
  const EpisodeRunner runner(can.object, can.hand, can.sdf, tactex::testing::CacheDir(),
                             tactex::testing::SharedContext());
  const auto median_error = [&](bool adaptive) {
    std::vector<double> errors;
    for (uint64_t seed = 1; seed <= 8; ++seed) {
      EpisodeConfig config = HighUncertainty(planning::Strategy::kRrgGoal, seed);
      config.world_kind = world::WorldKind::kGeometric;
      config.filter.adaptive_grid.enabled = adaptive;
      const EpisodeResult result = runner.Run(config);
      errors.push_back(std::abs(result.steps.back().at.x_m - result.true_pose.x_m));
      if (adaptive) {
        // The final decision was made on the fine lattice.
        EXPECT_LT(result.steps.back().grid_cells[0], 0.005) << "seed " << seed;
      }
    }
    std::sort(errors.begin(), errors.end());
    return 0.5 * (errors[3] + errors[4]);
  };
  const double fixed = median_error(false);
  const double adaptive = median_error(true);
  std::printf("median |x error| of the final grasp: fixed grid %.2f mm, adaptive %.2f mm\n",
              1e3 * fixed, 1e3 * adaptive);
  EXPECT_LT(adaptive, fixed);
  EXPECT_LE(adaptive, 0.0015);
}

TEST(EpisodeTest, MakeWorldRefusesAGeometricWorldWithoutADistanceField) {
  const Models& can = Can();
  EpisodeConfig config;
  config.world_kind = world::WorldKind::kGeometric;
  EXPECT_THROWS_MESSAGE(MakeWorld(config, can.object, can.hand, nullptr, {0.0, 0.0, 0.0}, 1), Error,
                        testing::Exactly("the geometric world needs the object's distance field"));
}

TEST(EpisodeTest, SameSeedGivesTheSameEpisode) {
  const Models& can = Can();
  const EpisodeRunner runner(can.object, can.hand, can.sdf, tactex::testing::CacheDir(),
                             tactex::testing::SharedContext());
  const EpisodeResult a = runner.Run(HighUncertainty(planning::Strategy::kRrgGoal, 5));
  const EpisodeResult b = runner.Run(HighUncertainty(planning::Strategy::kRrgGoal, 5));
  nlohmann::json ja = ToJson(a);
  nlohmann::json jb = ToJson(b);
  // Timings aside, byte for byte.
  for (nlohmann::json* j : {&ja, &jb}) {
    j->erase("wall_ms");
    j->erase("compile_ms");
    for (auto& step : j->at("steps")) {
      for (const char* key : {"select_ms", "update_ms", "simulate_ms"}) step.erase(key);
    }
  }
  EXPECT_EQ(ja.dump(), jb.dump());
}

TEST(EpisodeTest, TheSearchDepthIsTheConfigsForRrgInfoOneForEntropyLeavesAndNoneOtherwise) {
  EpisodeConfig config;
  config.depth = 3;
  config.strategy = planning::Strategy::kRrgInfo;
  EXPECT_EQ(SearchDepth(config), 3);
  config.strategy = planning::Strategy::kRrgInfoEntropy;
  EXPECT_EQ(SearchDepth(config), 1);
  config.strategy = planning::Strategy::kRrgGoal;
  EXPECT_EQ(SearchDepth(config), std::nullopt);
  config.strategy = planning::Strategy::kOpenLoop;
  EXPECT_EQ(SearchDepth(config), std::nullopt);
}

TEST(EpisodeTest, EpisodeJsonHasTheDocumentedKeys) {
  const Models& can = Can();
  const EpisodeRunner runner(can.object, can.hand, can.sdf, tactex::testing::CacheDir(),
                             tactex::testing::SharedContext());
  const nlohmann::json json = ToJson(runner.Run(HighUncertainty(planning::Strategy::kRrgGoal, 2)));
  for (const char* key : {"object", "strategy", "depth", "seed", "target_success", "true_pose",
                          "prior", "steps", "outcome"}) {
    EXPECT_TRUE(json.contains(key)) << key;
  }
  for (const char* key : {"in_goal", "lifted", "success", "actions"}) {
    EXPECT_TRUE(json["outcome"].contains(key)) << key;
  }
  EXPECT_TRUE(json["depth"].is_null()) << "RRG-Goal does not search: " << json["depth"];
  ASSERT_FALSE(json["steps"].empty());
  for (const char* key :
       {"wrt", "at", "num_contacts", "map", "risk", "entropy", "select_ms", "update_ms"}) {
    EXPECT_TRUE(json["steps"][0].contains(key)) << key;
  }
  EXPECT_TRUE(json["prior"].contains("mean"));
  EXPECT_TRUE(json["prior"].contains("sigma"));
  // The reason is the policy's message, reason_kind its DecisionReason.
  EXPECT_EQ(json["steps"][0]["reason"], "first touch");
  EXPECT_EQ(json["steps"][0]["reason_kind"], "first_touch");
  // RRG-Goal never searches: nothing was predicted.
  EXPECT_TRUE(json["steps"][0]["predicted_risk"].is_null());
  const nlohmann::json& last = json["steps"].back();
  EXPECT_TRUE(last["final_grasp"].get<bool>());
  if (last["reason_kind"] == "action_limit") {
    EXPECT_EQ(last["reason"], "action limit");
  } else {
    EXPECT_EQ(last["reason_kind"], "risk_below_threshold");
    EXPECT_EQ(last["reason"].get<std::string>().rfind("risk ", 0), 0u) << last["reason"];
  }
}

// Each step holds the filter's risk after it and, when a search chose the action, what the
// search predicted that risk would be (docs/experiments.md).
TEST(EpisodeTest, SearchedStepsRecordThePredictedRiskAndOtherStepsNull) {
  const Models& box = testing::LongBox();
  const EpisodeRunner runner(box.object, box.hand, box.sdf, tactex::testing::CacheDir(),
                             tactex::testing::SharedContext());
  EpisodeConfig config = HighUncertainty(planning::Strategy::kRrgInfo, 7);
  config.depth = 1;
  config.belief.counts = {17, 17, 13};  // the planning tests' coarse grid: compiles in seconds
  const nlohmann::json json = ToJson(runner.Run(config));
  int searched = 0;
  for (const nlohmann::json& step : json["steps"]) {
    ASSERT_TRUE(step.contains("predicted_risk")) << step;
    ASSERT_TRUE(step.contains("predicted_outcomes")) << step;
    if (step["reason_kind"] != "search") {
      EXPECT_TRUE(step["predicted_risk"].is_null()) << step;
      EXPECT_TRUE(step["predicted_outcomes"].empty()) << step;
      continue;
    }
    ++searched;
    const double predicted = step["predicted_risk"].get<double>();
    EXPECT_GE(predicted, 0.0);
    EXPECT_LE(predicted, 1.0);
    double sum = 0.0;
    double mean = 0.0;
    for (const nlohmann::json& outcome : step["predicted_outcomes"]) {
      sum += outcome["probability"].get<double>();
      mean += outcome["probability"].get<double>() * outcome["risk"].get<double>();
    }
    EXPECT_NEAR(sum, 1.0, 1e-9) << step;
    EXPECT_NEAR(mean, predicted, 1e-9) << step;
    // The chosen WRT's candidate carries the same prediction.
    bool found = false;
    for (const nlohmann::json& candidate : step["candidates"]) {
      if (candidate["wrt"] == step["wrt"]) {
        found = true;
        EXPECT_EQ(candidate["predicted_risk"], step["predicted_risk"]);
      }
    }
    EXPECT_TRUE(found) << step;
  }
  EXPECT_GT(searched, 0) << json["steps"];
  EXPECT_TRUE(json["steps"].back()["final_grasp"].get<bool>());
  EXPECT_TRUE(json["steps"].back()["predicted_risk"].is_null());
}

TEST(EpisodeTest, ADivergedSimulationEndsTheEpisodeAsAFailureThatSaysWhy) {
  const testing::QuietMujocoWarnings quiet;
  // The can with a hand whose finger gains make MuJoCo diverge at the first closing.
  const Models& can = Can();
  testing::TempDir dir;
  const model::HandModel hand = testing::DivergingHand(dir.path());
  const EpisodeRunner runner(can.object, hand, can.sdf, tactex::testing::CacheDir(),
                             tactex::testing::SharedContext());
  const EpisodeResult result = runner.Run(HighUncertainty(planning::Strategy::kRrgGoal, 2));
  EXPECT_EQ(result.diverged.rfind("the simulation of WRT 'grasp' at ", 0), 0u) << result.diverged;
  EXPECT_FALSE(result.success);
  EXPECT_FALSE(result.in_goal);
  EXPECT_FALSE(result.lifted);
  EXPECT_TRUE(result.steps.empty());  // It diverged in the first action, which left no step.
  const nlohmann::json json = ToJson(result);
  EXPECT_EQ(json["outcome"]["diverged"], result.diverged);
  EXPECT_FALSE(json["outcome"]["success"].get<bool>());
  // An episode that did not diverge has no such key (its line is as it always was).
  EXPECT_FALSE(ToJson(EpisodeResult{})["outcome"].contains("diverged"));
}

TEST(EpisodeTest, BadConfigurationIsRejected) {
  const Models& can = Can();
  const EpisodeRunner runner(can.object, can.hand, can.sdf, tactex::testing::CacheDir(),
                             tactex::testing::SharedContext());
  EpisodeConfig config = HighUncertainty(planning::Strategy::kRrgGoal, 1);
  config.target_success = 1.0;
  EXPECT_THROWS_MESSAGE(runner.Run(config), Error, "target_success must be in (0, 1), got 1");
  EXPECT_THROWS_MESSAGE(
      Uncertainty::Parse("medium"), Error,
      "--uncertainty: expected low, high or SX_CM,SY_CM,STHETA_DEG, got 'medium'");
  EXPECT_THROWS_MESSAGE(
      Uncertainty::Parse("1,nan,3"), Error,
      "--uncertainty: expected low, high or SX_CM,SY_CM,STHETA_DEG, got '1,nan,3'");
  EXPECT_THROWS_MESSAGE(Uncertainty::Parse("0,1,3"), Error,
                        "--uncertainty: standard deviations must be > 0, got '0,1,3'");
  // Finite but absurd: 1e-300 cm crashed an episode, 1e300 cm never ended.
  for (const char* text : {"1e-300,1,1", "1,1e300,1", "1,1,1e-8", "1,1,181", "100.5,1,1"}) {
    EXPECT_THROWS_MESSAGE(Uncertainty::Parse(text), Error,
                          "--uncertainty: SX_CM and SY_CM must be in [0.01, 100] cm and STHETA_DEG "
                          "in [0.01, 180] deg",
                          "got '" + std::string(text) + "'")
        << text;
  }
  const Uncertainty widest = Uncertainty::Parse("100,0.01,180");
  EXPECT_DOUBLE_EQ(widest.sigma_x_m, 1.0);
  EXPECT_DOUBLE_EQ(widest.sigma_y_m, 0.0001);
  const Uncertainty custom = Uncertainty::Parse("2,3,10");
  EXPECT_DOUBLE_EQ(custom.sigma_x_m, 0.02);
  EXPECT_DOUBLE_EQ(custom.sigma_y_m, 0.03);
  EXPECT_THROWS_MESSAGE(
      planning::ParseStrategy("greedy"), Error,
      "unknown strategy 'greedy'; valid: open-loop, rrg-goal, rrg-info, rrg-info-entropy");
}

TEST(EpisodeConfigTest, ValidationNamesTheFieldByItsPathInTheEpisodeConfig) {
  EpisodeConfig config;
  std::string error;
  EXPECT_TRUE(config.IsValid(&error)) << error;
  config.filter.observation.sigma_penetration_m = -1.0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_EQ(error, "filter.observation.sigma_penetration_m must be finite and > 0, got -1");
  config = {};
  config.lookahead.reduction.branch_mass = 0.0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_EQ(error, "lookahead.reduction.branch_mass must be in (0, 1], got 0");
  config = {};
  config.uncertainty.sigma_y_m = 0.0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_EQ(error, "uncertainty.sigma_y_m must be in [0.0001, 1], got 0");
  config = {};
  config.target_success = 1.0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_EQ(error, "target_success must be in (0, 1), got 1");
  // Both worlds' options, whichever world runs.
  config = {};
  config.world.timestep_s = 0.0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_EQ(error, "world.timestep_s must be finite and > 0, got 0");
  config = {};
  config.world.lifted_threshold_m = 0.2;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_EQ(error, "world.lifted_threshold_m must be below lift_height_m, got 0.2");
  config = {};
  config.world.workspace.reach_radius_m = -1.0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_EQ(error, "world.workspace.reach_radius_m must be finite and > 0, got -1");
  config = {};
  config.geometric_world.simulator.motion.path_sample_spacing_m = 0.0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_EQ(error,
            "geometric_world.simulator.motion.path_sample_spacing_m must be finite and > 0, got 0");
  // What Run throws for it, before any work.
  const testing::ShippedScene& box = testing::LongBox();
  const EpisodeRunner runner(box.object, box.hand, box.sdf, tactex::testing::CacheDir(),
                             tactex::testing::SharedContext());
  config = {};
  config.depth = 4;
  EXPECT_THROWS_MESSAGE(runner.Run(config), Error, testing::Exactly("depth must be 1 to 3, got 4"))
      << "ran at depth 4";
}

TEST(EpisodeConfigTest, TheEpisodeJsonRecordsTheWholeConfigWithoutThreadCounts) {
  EpisodeResult result;
  result.object = "box";
  result.config.filter.observation.oriented_bounds = false;
  result.config.lookahead.num_threads = 1;
  const nlohmann::json json = ToJson(result);
  EXPECT_EQ(json.at("config"), io::ConfigToJson(result.config, io::ConfigFields::kResults));
  EXPECT_EQ(json.at("config").at("filter").at("observation").at("oriented_bounds"), false);
  EXPECT_FALSE(json.at("config").at("lookahead").contains("num_threads"));
  // The stable keys (docs/architecture.md) stay.
  for (const char* key : {"object", "strategy", "depth", "seed", "target_success", "true_pose",
                          "prior", "steps", "outcome"}) {
    EXPECT_TRUE(json.contains(key)) << key;
  }
}

}  // namespace
}  // namespace tactex::experiment
