// RRG-Info against RRG-Goal on the power drill at high uncertainty, in MuJoCo: the drill's
// goal grasp alone cannot narrow θ and x enough (docs/planning.md, "Diagnostics"), so the
// lookahead's information WRTs must make the difference. The first run compiles the
// drill's planner tables into the on-disk cache (about a minute on 2 cores).

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "tactex/experiment/episode.h"
#include "testing/execution_context.h"
#include "testing/paths.h"

namespace tactex::experiment {
namespace {

EpisodeConfig HighUncertainty(planning::Strategy strategy, int depth, uint64_t seed) {
  EpisodeConfig config;
  config.strategy = strategy;
  config.depth = depth;
  config.uncertainty = Uncertainty::High();
  config.seed = seed;
  return config;
}

TEST(InfoEpisodeTest, RrgInfoDepthTwoOnTheDrillEndsInTheGoalRegionFarMoreOftenThanRrgGoal) {
  const model::ObjectModel drill =
      model::LoadObject(std::filesystem::path(TACTEX_DATA_DIR) / "objects" / "power_drill");
  const model::HandModel hand = model::HandModel::LoadDefault();
  const geometry::SignedDistanceField sdf = LoadObjectSdf(drill, tactex::testing::CacheDir());
  const EpisodeRunner runner(drill, hand, sdf, tactex::testing::CacheDir(),
                             tactex::testing::SharedContext());
  constexpr int kEpisodes = 20;
  int info_in_goal = 0;
  int goal_in_goal = 0;
  for (uint64_t seed = 1; seed <= kEpisodes; ++seed) {
    const EpisodeResult info = runner.Run(HighUncertainty(planning::Strategy::kRrgInfo, 2, seed));
    const EpisodeResult goal = runner.Run(HighUncertainty(planning::Strategy::kRrgGoal, 1, seed));
    ASSERT_EQ(info.true_pose.x_m, goal.true_pose.x_m) << "the same seed draws the same pose";
    EXPECT_LE(info.actions, 10);
    ASSERT_FALSE(info.steps.empty());
    // The search's values are reported for every searched step.
    EXPECT_FALSE(info.steps.front().candidates.empty());
    EXPECT_GT(info.steps.front().nodes_expanded, 0);
    std::printf("seed %2llu: rrg-info %s in %d actions, rrg-goal %s in %d\n",
                static_cast<unsigned long long>(seed), info.in_goal ? "inside " : "outside",
                info.actions, goal.in_goal ? "inside " : "outside", goal.actions);
    info_in_goal += info.in_goal;
    goal_in_goal += goal.in_goal;
  }
  std::printf("in the goal region: RRG-Info depth 2 %d/%d, RRG-Goal %d/%d\n", info_in_goal,
              kEpisodes, goal_in_goal, kEpisodes);
  // The true poses are drawn from the prior itself (DrawTruePose). Measured on seeds 1-20:
  // 15 of 20 against RRG-Goal's 4; with the poses drawn from within the grid, as before
  // issue 14, the same seeds drew other poses and gave 19 and 7. Together 34 of 40 (85%).
  // With the contact factor fitted to MuJoCo's readings (docs/estimation.md) the same seeds
  // gave 14 and 3, while the paired fig5 run on the drill (suite seed 5, 25 trials) gave 22
  // of 25 under both models: one episode in 20 is within what 20 episodes resolve, so the
  // bound sits one below the lower of the two measurements here, not at either.
  EXPECT_GE(info_in_goal, 13);
  EXPECT_LE(goal_in_goal, info_in_goal - 5);
}

}  // namespace
}  // namespace tactex::experiment
