#include "tactex/planning/info_policy.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>

#include "tactex/common/error.h"
#include "tactex/planning/risk.h"

namespace tactex::planning {
namespace {

using belief::Belief;
using belief::PoseGrid;
using geometry::DegToRad;

// The long box compiled on a coarse grid (see lookahead_test.cc).
struct Box {
  model::HandModel hand;
  model::ObjectModel object;
  geometry::SignedDistanceField sdf;
  CompiledModel compiled;
  PoseGrid grid{{0, 0, 0}, {1, 1, 1}, {1, 1, 1}};
  std::unique_ptr<estimation::Filter> filter;
};

const Box& LongBox() {
  static const Box* box = [] {
    auto* made =
        new Box{model::HandModel::LoadDefault(),
                model::LoadObject(std::filesystem::path(TACTEX_DATA_DIR) / "objects" / "box"),
                {},
                {},
                {{0, 0, 0}, {1, 1, 1}, {1, 1, 1}},
                nullptr};
    made->sdf = geometry::SignedDistanceField::Build(made->object.mesh);
    belief::BeliefConfig belief;
    belief.counts = {17, 17, 13};
    const CompiledModelConfig config =
        CompiledModelConfigFor({0.05, 0.05, DegToRad(30)}, belief, estimation::FilterConfig{});
    made->compiled = CompileModel(made->hand, made->object, made->sdf, config);
    made->grid = PoseGrid::ForPrior({0, 0, 0}, 0.05, 0.05, DegToRad(30), belief);
    made->filter = std::make_unique<estimation::Filter>(made->hand, made->object, made->sdf);
    return made;
  }();
  return *box;
}

Belief BoxBelief(double sigma_x_m) {
  return Belief::FromGaussian({0, 0, 0}, sigma_x_m, 0.003, DegToRad(1), LongBox().grid);
}

RrgInfoPolicy InfoPolicy(int depth = 1) {
  return RrgInfoPolicy(LongBox().object, *LongBox().filter, LongBox().compiled, {0.1, 10}, depth);
}

TEST(InfoPolicyTest, RrgInfoTouchesTheEndThenGraspsAndStopsOnlyAfterTheGrasp) {
  const RrgInfoPolicy policy = InfoPolicy();
  const Belief wide = BoxBelief(0.05);
  SearchResult report;
  const Decision first = policy.Decide(wide, 0, nullptr, &report);
  ASSERT_NE(first.wrt, nullptr);
  EXPECT_EQ(first.wrt->name, "end_touch");
  EXPECT_FALSE(first.final_grasp);
  EXPECT_EQ(first.at.x_m, wide.Map().x_m);
  EXPECT_EQ(report.best, first.wrt);
  EXPECT_EQ(report.candidates.size(), 3u);
  EXPECT_NE(first.reason.find("lookahead d=1: end_touch"), std::string::npos) << first.reason;

  // The length is known now, but the last action was not the goal WRT: grasp first.
  const Belief narrow = BoxBelief(0.003);
  ASSERT_LT(Risk(narrow, LongBox().object), 0.1);
  const Decision second = policy.Decide(narrow, 1, &first);
  EXPECT_FALSE(second.final_grasp);
  EXPECT_EQ(second.wrt, &LongBox().object.goal());

  const Decision done = policy.Decide(narrow, 2, &second, &report);
  EXPECT_TRUE(done.final_grasp);
  EXPECT_EQ(done.wrt, &LongBox().object.goal());
  EXPECT_NE(done.reason.find("risk"), std::string::npos);
}

TEST(InfoPolicyTest, AfterAGoalWrtWithHighRiskItSearchesAgain) {
  const RrgInfoPolicy policy = InfoPolicy();
  const Decision grasp{&LongBox().object.goal(), {0, 0, 0}, false, ""};
  const Decision next = policy.Decide(BoxBelief(0.05), 1, &grasp);
  EXPECT_FALSE(next.final_grasp);
  EXPECT_EQ(next.wrt->name, "end_touch");
  EXPECT_EQ(next.reason.rfind("risk ", 0), 0u) << next.reason;
}

TEST(InfoPolicyTest, RrgInfoGraspsAfterTheNinthActionWhateverTheRisk) {
  const RrgInfoPolicy policy = InfoPolicy();
  const Belief wide = BoxBelief(0.05);
  EXPECT_FALSE(policy.Decide(wide, 8, nullptr).final_grasp);
  const Decision last = policy.Decide(wide, 9, nullptr);
  EXPECT_TRUE(last.final_grasp);
  EXPECT_EQ(last.reason, "action limit");
  EXPECT_EQ(last.wrt, &LongBox().object.goal());
}

TEST(InfoPolicyTest, PoliciesSearchAsTheirStrategiesSay) {
  const RrgInfoPolicy deep = InfoPolicy(3);
  EXPECT_EQ(deep.strategy(), Strategy::kRrgInfo);
  EXPECT_EQ(deep.depth(), 3);
  EXPECT_EQ(deep.search().config().leaf, LeafValue::kRisk);
  EXPECT_EQ(deep.search().config().risk_threshold, 0.1);
  const RrgInfoEntropyPolicy entropy(LongBox().object, *LongBox().filter, LongBox().compiled,
                                     {0.2, 10});
  EXPECT_EQ(entropy.strategy(), Strategy::kRrgInfoEntropy);
  EXPECT_EQ(entropy.search().config().depth, 1);
  EXPECT_EQ(entropy.search().config().leaf, LeafValue::kEntropy);
  EXPECT_EQ(entropy.search().config().risk_threshold, 0.2);
  const Decision decision = entropy.Decide(BoxBelief(0.05), 0, nullptr);
  EXPECT_NE(decision.wrt, nullptr);
  EXPECT_FALSE(decision.final_grasp);
}

TEST(InfoPolicyTest, BadRulesAndDepthsAreRejected) {
  const Box& box = LongBox();
  EXPECT_THROW(RrgInfoPolicy(box.object, *box.filter, box.compiled, {0.0, 10}, 1), Error);
  EXPECT_THROW(RrgInfoPolicy(box.object, *box.filter, box.compiled, {0.1, 0}, 1), Error);
  EXPECT_THROW(RrgInfoPolicy(box.object, *box.filter, box.compiled, {0.1, 10}, 0), Error);
  EXPECT_THROW(RrgInfoEntropyPolicy(box.object, *box.filter, box.compiled, {1.0, 10}), Error);
}

TEST(InfoPolicyTest, TheCompiledConfigFollowsThePriorAndTheFilter) {
  belief::BeliefConfig belief;
  belief.counts = {11, 13, 9};
  estimation::FilterConfig filter;
  filter.observation.inflate_for_cell_size = false;
  const CompiledModelConfig config = CompiledModelConfigFor({0.01, 0.02, 0.05}, belief, filter);
  EXPECT_EQ(config.prior_sigma, (std::array<double, 3>{0.01, 0.02, 0.05}));
  EXPECT_EQ(config.belief.counts, belief.counts);
  EXPECT_FALSE(config.observation.inflate_for_cell_size);
}

}  // namespace
}  // namespace tactex::planning
