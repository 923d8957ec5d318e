#include "tactex/planning/policy.h"

#include <gtest/gtest.h>

#include "tactex/common/error.h"

namespace tactex::planning {
namespace {

model::ObjectModel Object() {
  model::ObjectModel object;
  object.name = "thing";
  model::Wrt goal;
  goal.name = "grasp";
  goal.kind = model::WrtKind::kGoal;
  object.wrts = {goal};
  object.goal_wrt = "grasp";
  object.goal_region = {0.01, 0.01, geometry::DegToRad(10)};
  return object;
}

belief::Belief Peaked(double spread_m) {
  const belief::PoseGrid grid = belief::PoseGrid::ForPrior({0, 0, 0}, 0.05, 0.05, 0.5);
  return belief::Belief::FromGaussian({0.01, -0.02, 0.1}, spread_m, spread_m, 0.01, grid);
}

TEST(PolicyTest, OpenLoopGraspsAtThePriorsMapAtOnce) {
  const model::ObjectModel object = Object();
  const OpenLoopPolicy policy(object);
  const belief::Belief belief = Peaked(0.05);
  const Decision decision = policy.Decide(belief, 0, nullptr);
  EXPECT_TRUE(decision.final_grasp);
  EXPECT_EQ(decision.wrt->name, "grasp");
  EXPECT_EQ(decision.at.x_m, belief.Map().x_m);
}

TEST(PolicyTest, RrgGoalTouchesFirstThenGraspsOnlyOnceTheRiskIsLow) {
  const model::ObjectModel object = Object();
  const RrgGoalPolicy policy(object, {0.1, 10});
  const belief::Belief wide = Peaked(0.05);
  const Decision first = policy.Decide(wide, 0, nullptr);
  EXPECT_FALSE(first.final_grasp);
  const Decision again = policy.Decide(wide, 1, &first);
  EXPECT_FALSE(again.final_grasp) << again.reason;
  const belief::Belief narrow = Peaked(0.001);
  const Decision done = policy.Decide(narrow, 2, &again);
  EXPECT_TRUE(done.final_grasp) << done.reason;
  EXPECT_EQ(done.at.x_m, narrow.Map().x_m);
}

TEST(PolicyTest, RrgGoalGraspsAfterTheNinthActionWhateverTheRisk) {
  const model::ObjectModel object = Object();
  const RrgGoalPolicy policy(object, {0.1, 10});
  const belief::Belief wide = Peaked(0.05);
  const Decision previous = policy.Decide(wide, 0, nullptr);
  EXPECT_FALSE(policy.Decide(wide, 8, &previous).final_grasp);
  const Decision last = policy.Decide(wide, 9, &previous);
  EXPECT_TRUE(last.final_grasp);
  EXPECT_EQ(last.reason, "action limit");
}

TEST(PolicyTest, BadThresholdsAreRejected) {
  const model::ObjectModel object = Object();
  EXPECT_THROW(RrgGoalPolicy(object, {0.0, 10}), Error);
  EXPECT_THROW(RrgGoalPolicy(object, {1.0, 10}), Error);
  EXPECT_THROW(RrgGoalPolicy(object, {0.1, 0}), Error);
}

TEST(PolicyTest, StrategyNamesRoundTrip) {
  for (const char* name : {"open-loop", "rrg-goal", "rrg-info", "rrg-info-entropy"}) {
    EXPECT_EQ(StrategyName(ParseStrategy(name)), name);
  }
}

}  // namespace
}  // namespace tactex::planning
