#include "tactex/planning/lookahead.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "tactex/common/error.h"
#include "tactex/planning/risk.h"
#include "testing/compiled_shipped.h"
#include "testing/execution_context.h"
#include "testing/expect_throws_message.h"

namespace tactex::planning {
namespace {

using belief::Belief;
using belief::PoseGrid;
using geometry::DegToRad;

// The shipped long box (0.30 m along x) compiled for the high-uncertainty prior on a coarser
// grid than the default (17 × 17 × 13 cells: 1.8 cm, 1.8 cm, 13.8°), so that the test
// compiles it in a few seconds.
using Box = testing::CompiledShippedScene;

const Box& LongBox() { return testing::CompiledShipped("box", {17, 17, 13}); }

const estimation::Filter& BoxFilter() { return LongBox().filter; }

// The shipped box with the 5 cm length tolerance it had before its region was calibrated
// (7 cm now), so that the length still matters at σ 5 cm, as the searches below assume.
// Only the goal region differs; the filter and the tables do not read it.
const model::ObjectModel& XBox() {
  static const model::ObjectModel* box = [] {
    auto* copy = new model::ObjectModel(LongBox().object);
    copy->goal_region.x_m = 0.05;
    return copy;
  }();
  return *box;
}

Belief BoxBelief(double sigma_x_m, double sigma_y_m = 0.003, double sigma_theta_rad = DegToRad(1)) {
  return Belief::FromGaussian({0, 0, 0}, sigma_x_m, sigma_y_m, sigma_theta_rad, LongBox().grid);
}

// The default workspace: the simulator's arm (world::MujocoWorldOptions).
LookaheadSearch BoxSearch(LookaheadObjective objective = {}, LookaheadConfig config = {},
                          const model::Workspace& workspace = {}) {
  return LookaheadSearch(XBox(), BoxFilter(), LongBox().compiled, objective, workspace,
                         testing::SharedContext(), config);
}

SearchResult SearchBox(const Belief& belief, LookaheadObjective objective = {},
                       LookaheadConfig config = {}, const model::Workspace& workspace = {}) {
  return BoxSearch(objective, config, workspace).Search(belief);
}

const CandidateValue& Candidate(const SearchResult& result, const std::string& name) {
  for (const CandidateValue& candidate : result.candidates) {
    if (candidate.wrt->name == name) return candidate;
  }
  throw std::runtime_error("no candidate " + name);
}

TEST(LookaheadTest, OnTheLongBoxDepthOnePrefersTheEndTouchWhileTheLengthIsUncertain) {
  const Belief wide = BoxBelief(0.05);
  ASSERT_GT(Risk(wide, XBox()), 0.3) << "x is the risk: 4 cm of tolerance, 5 cm of σ";
  const SearchResult result = SearchBox(wide);
  ASSERT_NE(result.best, nullptr);
  EXPECT_EQ(result.best->name, "end_touch");
  EXPECT_EQ(result.best->kind, model::WrtKind::kInfo);
  // The grasp cannot tell where along its length the box is: its outcome keeps the risk.
  EXPECT_GT(Candidate(result, "grasp").value, Candidate(result, "end_touch").value + 0.1);
  EXPECT_GT(Candidate(result, "grasp").value, 1.0 + 0.2);
  EXPECT_EQ(result.candidates.size(), XBox().wrts.size());
  EXPECT_EQ(result.nodes_expanded, 1);
  EXPECT_GT(result.belief_updates, 2);
}

// The root's sub-sampling (LookaheadConfig::root_branch_mass): the root's value and prediction
// average the most likely outcomes up to that share of the kept mass, and with 1 every kept
// outcome; a candidate's branches then carry all of its kept mass.
TEST(LookaheadTest, TheRootBranchesOnAsMuchOfTheKeptMassAsItIsAsked) {
  const Belief wide = BoxBelief(0.05);
  LookaheadConfig all;
  all.exact_root_values = true;
  all.root_branch_mass = 1.0;
  all.root_max_branches = 1000;
  LookaheadConfig half = all;
  half.root_branch_mass = 0.5;
  const SearchResult every = SearchBox(wide, {}, all);
  const SearchResult most_likely = SearchBox(wide, {}, half);
  int more = 0;
  for (size_t j = 0; j < every.candidates.size(); ++j) {
    const CandidateValue& a = every.candidates[j];
    const CandidateValue& b = most_likely.candidates[j];
    if (!a.feasible || a.branches == 0 || a.kept_mass == 0.0) continue;
    EXPECT_NEAR(a.branch_mass, a.kept_mass, 1e-9) << a.wrt->name;
    EXPECT_GE(b.branch_mass, 0.5 * b.kept_mass - 1e-12) << b.wrt->name;
    EXPECT_LE(b.branches, a.branches) << b.wrt->name;
    more += a.branches > b.branches;
  }
  EXPECT_GT(more, 0) << "some WRT has outcomes beyond the likeliest half of its mass";
}

TEST(LookaheadTest, OnTheLongBoxDepthOneChoosesTheGoalGraspOnceTheLengthIsKnown) {
  const SearchResult result = SearchBox(BoxBelief(0.003));
  ASSERT_NE(result.best, nullptr);
  EXPECT_EQ(result.best->name, "grasp");
  // The grasp is expected to end the episode: U = ρ0 < δ, far below an action's cost.
  EXPECT_LT(result.best_value, 0.1);
  EXPECT_GT(Candidate(result, "end_touch").value, 1.0);
}

TEST(LookaheadTest, CompiledUpdatesAgreeWithTheFilter) {
  const Box& box = LongBox();
  const Belief wide = BoxBelief(0.05);
  LookaheadConfig compiled_config;
  compiled_config.transition = true;  // the filter always applies the transition model
  compiled_config.nominal_noise_ratio = 0.0;  // the filter's own likelihood, not averaged
  LookaheadConfig filter_config;
  filter_config.update = BeliefUpdate::kFilter;
  const LookaheadSearch compiled = BoxSearch({}, compiled_config);
  const LookaheadSearch exact = BoxSearch({}, filter_config);
  int compared = 0;
  for (const char* name : {"grasp", "end_touch"}) {
    const model::Wrt& wrt = XBox().FindWrt(name);
    const std::vector<double> p = compiled.ClusterProbabilities(wide, wrt);
    const CompiledWrt& table = box.compiled.Find(name);
    for (int c : SelectMostLikely(p, 0.9, 6)) {
      if (!table.clusters[c].stats.kept) continue;
      const Belief a = compiled.Posterior(wide, wrt, c);
      const Belief b = exact.Posterior(wide, wrt, c);
      EXPECT_NEAR(Risk(a, XBox()), Risk(b, XBox()), 0.05) << name << " cluster " << c;
      const auto va = a.Variance();
      const auto vb = b.Variance();
      for (int axis = 0; axis < 3; ++axis) {
        EXPECT_NEAR(
            std::sqrt(va[axis]), std::sqrt(vb[axis]),
            0.25 * std::sqrt(vb[axis]) + 0.5 * box.grid.cell_size(static_cast<belief::Axis>(axis)))
            << name << " cluster " << c << " axis " << axis;
      }
      ++compared;
    }
  }
  EXPECT_GE(compared, 3);
}

// LookaheadConfig::nominal_noise_ratio: a predicted posterior weighs the compiled −log L
// divided by 1 + ratio, so its log-odds against the prior are those of the noise-free
// posterior divided by 1 + ratio, cell for cell, and it is wider.
TEST(LookaheadTest, TheNominalObservationsNoiseTempersThePredictedLikelihood) {
  const Box& box = LongBox();
  const Belief wide = BoxBelief(0.05);
  LookaheadConfig noise_free;
  noise_free.nominal_noise_ratio = 0.0;
  LookaheadConfig noisy;
  noisy.nominal_noise_ratio = 1.0;
  const LookaheadSearch sharp = BoxSearch({}, noise_free);
  const LookaheadSearch tempered = BoxSearch({}, noisy);
  int compared = 0;
  for (const model::Wrt& wrt : XBox().wrts) {
    const std::vector<double> p = sharp.ClusterProbabilities(wide, wrt);
    EXPECT_EQ(p, tempered.ClusterProbabilities(wide, wrt)) << "outcome probabilities keep";
    const CompiledWrt& table = box.compiled.Find(wrt.name);
    for (int c : SelectMostLikely(p, 0.9, 4)) {
      if (!table.clusters[c].stats.kept) continue;
      const Belief a = sharp.Posterior(wide, wrt, c);
      const Belief b = tempered.Posterior(wide, wrt, c);
      // log(a/prior) = 2 log(b/prior) + a constant, over the cells both keep.
      std::optional<double> offset;
      int cells = 0;
      for (int s = 0; s < wide.num_cells(); ++s) {
        if (!(a.probability(s) > 1e-9 && b.probability(s) > 1e-9)) continue;
        const double prior = std::log(wide.probability(s));
        const double d =
            (std::log(a.probability(s)) - prior) - 2.0 * (std::log(b.probability(s)) - prior);
        if (!offset) offset = d;
        EXPECT_NEAR(d, *offset, 1e-6) << wrt.name << " cluster " << c << " cell " << s;
        ++cells;
      }
      if (cells < 2) continue;
      const auto va = a.Variance();
      const auto vb = b.Variance();
      // Spread in m², θ counted at 0.1 m per radian (the paper's d_p: 1 cm ~ 0.1 rad).
      EXPECT_GE(vb[0] + vb[1] + vb[2] * 1e-2, va[0] + va[1] + va[2] * 1e-2)
          << wrt.name << " cluster " << c;
      ++compared;
    }
  }
  EXPECT_GE(compared, 3);
}

TEST(LookaheadTest, ClusterProbabilitiesAreTheBeliefsMassOverTheNominalObservations) {
  const Box& box = LongBox();
  const LookaheadSearch search = BoxSearch();
  const Belief wide = BoxBelief(0.05, 0.05, DegToRad(30));
  for (const model::Wrt& wrt : XBox().wrts) {
    const std::vector<double> p = search.ClusterProbabilities(wide, wrt);
    EXPECT_EQ(p.size(), box.compiled.Find(wrt.name).clusters.size());
    double sum = 0.0;
    for (double q : p) sum += q;
    EXPECT_NEAR(sum, 1.0, 1e-9) << wrt.name;
  }
}

TEST(LookaheadTest, SearchIsDeterministicForAnyThreadCount) {
  const Belief belief = BoxBelief(0.03, 0.01, DegToRad(10));
  LookaheadConfig one;
  one.num_threads = 1;
  LookaheadConfig two = one;
  two.num_threads = 2;
  const LookaheadObjective depth2{.depth = 2};
  const SearchResult a = SearchBox(belief, depth2, two);
  const SearchResult b = SearchBox(belief, depth2, two);
  const SearchResult c = SearchBox(belief, depth2, one);
  for (const SearchResult* other : {&b, &c}) {
    EXPECT_EQ(a.best, other->best);
    EXPECT_EQ(a.best_value, other->best_value);
    EXPECT_EQ(a.nodes_expanded, other->nodes_expanded);
    EXPECT_EQ(a.belief_updates, other->belief_updates);
    ASSERT_EQ(a.candidates.size(), other->candidates.size());
    for (size_t j = 0; j < a.candidates.size(); ++j) {
      EXPECT_EQ(a.candidates[j].value, other->candidates[j].value);
      EXPECT_EQ(a.candidates[j].branches, other->candidates[j].branches);
    }
  }
  EXPECT_GT(a.nodes_expanded, 1) << "depth 2 expands the root's children";
}

TEST(LookaheadTest, DeeperSearchAddsALayerOfActions) {
  const Belief belief = BoxBelief(0.05);
  const SearchResult depth1 = SearchBox(belief, {.depth = 1});
  const SearchResult depth2 = SearchBox(belief, {.depth = 2});
  EXPECT_GT(depth2.nodes_expanded, depth1.nodes_expanded);
  EXPECT_GT(depth2.belief_updates, depth1.belief_updates);
  // After the end touch, the grasp ends the episode: end touch then grasp costs about 1.
  EXPECT_EQ(depth2.best->name, "end_touch");
  EXPECT_LT(Candidate(depth2, "end_touch").value, 1.2);
  // Grasping first is worth at least an action more than grasping second.
  EXPECT_GT(Candidate(depth2, "grasp").value, Candidate(depth2, "end_touch").value);
}

TEST(LookaheadTest, WrtsOutsideTheWorkspaceAreNotCandidates) {
  model::Workspace workspace;
  workspace.reach_radius_m = 0.05;
  const SearchResult result = SearchBox(BoxBelief(0.05), {}, {}, workspace);
  EXPECT_EQ(result.best, nullptr);
  for (const CandidateValue& candidate : result.candidates) {
    EXPECT_FALSE(candidate.feasible);
    EXPECT_NE(candidate.infeasible_reason.find("reach"), std::string::npos);
    EXPECT_TRUE(std::isinf(candidate.value));
  }
  // Only the end touch out of reach: the others are still compared.
  workspace = {};
  workspace.max_approach_angle_rad = DegToRad(170);
  const SearchResult all = SearchBox(BoxBelief(0.05), {}, {}, workspace);
  EXPECT_NE(all.best, nullptr);
}

TEST(LookaheadTest, TheSearchsRiskIsPlanningRiskExactly) {
  const Box& box = LongBox();
  const LookaheadSearch search = BoxSearch();
  for (const Belief& belief :
       {BoxBelief(0.05), BoxBelief(0.01, 0.02, DegToRad(8)), BoxBelief(0.05, 0.05, DegToRad(30)),
        Belief::FromGaussian({0.013, -0.021, 0.37}, 0.02, 0.015, 0.1, box.grid)}) {
    EXPECT_EQ(search.Risk(belief), Risk(belief, XBox()));
  }
}

// The calibration the episode records (issue 14): the search's one-step prediction is the
// branches' mean of planning::Risk of their posteriors, each at its own aim, whatever the
// search then does with those posteriors.
TEST(LookaheadTest, ThePredictedRiskIsTheBranchMeanOfEachPosteriorsPlanningRisk) {
  LookaheadConfig config;
  config.exact_root_values = true;  // every candidate searched
  const LookaheadSearch search = BoxSearch({}, config);
  const Belief wide = BoxBelief(0.05, 0.01, DegToRad(5));
  const SearchResult result = search.Search(wide);
  ASSERT_NE(result.best, nullptr);
  ASSERT_TRUE(result.predicted_risk.has_value());
  int compared = 0;
  for (const CandidateValue& candidate : result.candidates) {
    SCOPED_TRACE(candidate.wrt->name);
    ASSERT_TRUE(candidate.predicted_risk.has_value());
    ASSERT_EQ(static_cast<int>(candidate.predicted_branches.size()), candidate.branches);
    double sum = 0.0;
    double mean = 0.0;
    double last_probability = 1.0;
    for (const BranchPrediction& branch : candidate.predicted_branches) {
      EXPECT_LE(branch.probability, last_probability) << "most likely first";
      last_probability = branch.probability;
      sum += branch.probability;
      mean += branch.probability * branch.risk;
      if (branch.cluster < 0) continue;
      const Belief posterior = search.Posterior(wide, *candidate.wrt, branch.cluster);
      // (Posterior's Belief renormalizes the search's node: equal up to rounding.)
      EXPECT_NEAR(branch.risk, Risk(posterior, XBox()), 1e-12) << "cluster " << branch.cluster;
      ++compared;
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
    EXPECT_NEAR(*candidate.predicted_risk, mean, 1e-12);
    // At depth 1 with risk leaves a non-goal WRT's value is its prediction plus its cost.
    if (candidate.wrt != &XBox().goal()) {
      EXPECT_NEAR(candidate.value, *candidate.predicted_risk + candidate.wrt->cost, 1e-12);
    }
    if (candidate.wrt == result.best) {
      EXPECT_EQ(candidate.predicted_risk, result.predicted_risk);
    }
  }
  EXPECT_GE(compared, 3);
  // The end touch settles the length: it must predict less risk than the prior has.
  EXPECT_LT(*Candidate(result, "end_touch").predicted_risk, Risk(wide, XBox()) - 0.1);
}

TEST(LookaheadTest, ThePredictedRiskIsOneStepAtAnyDepthAndAbsentWhereNothingWasSearched) {
  const Belief wide = BoxBelief(0.05);
  const SearchResult depth1 = SearchBox(wide);
  const SearchResult depth2 = SearchBox(wide, {.depth = 2});
  for (const SearchResult* result : {&depth1, &depth2}) {
    ASSERT_NE(result->best, nullptr);
    ASSERT_TRUE(result->predicted_risk.has_value());
    EXPECT_GE(*result->predicted_risk, 0.0);
    EXPECT_LE(*result->predicted_risk, 1.0);
  }
  // At depth 2 the end touch's value looks a step further; its prediction is one step, the
  // mean of its branches' risks.
  const CandidateValue& deep = Candidate(depth2, "end_touch");
  ASSERT_TRUE(deep.predicted_risk.has_value());
  double mean = 0.0;
  for (const BranchPrediction& branch : deep.predicted_branches) {
    mean += branch.probability * branch.risk;
  }
  EXPECT_NEAR(*deep.predicted_risk, mean, 1e-12);
  // The sweep (cost 1.5) cannot beat the end touch here and is pruned: no prediction.
  const CandidateValue& sweep = Candidate(depth1, "sweep");
  ASSERT_TRUE(sweep.pruned);
  EXPECT_FALSE(sweep.predicted_risk.has_value());
  EXPECT_TRUE(sweep.predicted_branches.empty());
}

// The search must compare WRTs where the policy will execute them (Aim): for a symmetric
// object at θ = 0, not at the MAP's θ, or it may choose a WRT that the arm cannot reach there.
TEST(LookaheadTest, ASymmetricObjectsWrtsAreComparedWhereThePolicyAimsThem) {
  model::ObjectModel symmetric = XBox();
  symmetric.symmetric = true;
  // A short arm: at θ = 0 the sweep's far end (y = +0.20) is out of reach, at the MAP's θ
  // (~83°) the end touch (0.145 m along the box's x, now toward +y) is.
  model::Workspace workspace;
  workspace.reach_radius_m = 0.72;
  const LookaheadSearch search(symmetric, BoxFilter(), LongBox().compiled, {}, workspace,
                               testing::SharedContext());
  const Belief belief =
      Belief::FromGaussian({0.0, 0.0, DegToRad(80)}, 0.05, 0.003, DegToRad(1), LongBox().grid);
  const geometry::TablePose at = Aim(symmetric, belief);
  ASSERT_EQ(at.theta_rad, 0.0);
  const SearchResult result = search.Search(belief);
  bool aim_and_map_differ = false;
  for (size_t j = 0; j < symmetric.wrts.size(); ++j) {
    const model::Wrt& wrt = symmetric.wrts[j];
    const bool at_aim = !workspace.CheckPath(wrt.Instantiate(at)).has_value();
    const bool at_map = !workspace.CheckPath(wrt.Instantiate(belief.Map())).has_value();
    EXPECT_EQ(result.candidates[j].feasible, at_aim) << wrt.name;
    aim_and_map_differ |= at_aim != at_map;
  }
  EXPECT_TRUE(aim_and_map_differ) << "the case must tell the aim from the MAP";
  EXPECT_EQ(search.Risk(belief), Risk(belief, symmetric));
}

TEST(LookaheadTest, BadConfigsAreRejected) {
  EXPECT_THROWS_MESSAGE(ValidateLookaheadObjective({.depth = 0}), Error,
                        "LookaheadObjective: depth must be >= 1, got 0");
  EXPECT_THROWS_MESSAGE(ValidateLookaheadObjective({.risk_threshold = 1.0}), Error,
                        "LookaheadObjective: risk_threshold must be in (0, 1), got 1");
  EXPECT_THROWS_MESSAGE(SearchBox(BoxBelief(0.05), {.depth = 0}), Error,
                        "LookaheadObjective: depth must be >= 1, got 0");
  LookaheadConfig config;
  std::string error;
  EXPECT_TRUE(config.IsValid(&error)) << error;
  config.root_clustering_min_depth = 0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_EQ(error, "root_clustering_min_depth must be >= 1, got 0");
  config = {};
  config.reduction.max_branches = 0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_EQ(error, "reduction.max_branches must be >= 1, got 0");
  config = {};
  config.root_branch_mass = 0.0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_EQ(error, "root_branch_mass must be in (0, 1], got 0");
  config = {};
  config.root_max_branches = 0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_EQ(error, "root_max_branches must be >= 1, got 0");
  config = {};
  config.nominal_noise_ratio = -0.5;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_EQ(error, "nominal_noise_ratio must be finite and >= 0, got -0.5");
  config = {};
  config.num_threads = 0;
  EXPECT_THROWS_MESSAGE(SearchBox(BoxBelief(0.05), {}, config), Error,
                        testing::Exactly("LookaheadConfig: num_threads must be >= 1, got 0"))
      << "a search with 0 threads ran";
}

// A model built to separate the two leaf values: the goal WRT is a perfect sensor of y
// (which matters: 1.5 cm of tolerance) and the information WRT a perfect sensor of x (which
// is wider: 2.8 nats of entropy against y's 2.1, but 4 cm of tolerance). Risk leaves choose
// the goal; entropy leaves the x sensor.
struct SensorCase {
  model::ObjectModel object;
  CompiledModel compiled;
  PoseGrid grid{{0, 0, 0}, {21, 21, 1}, {0.105, 0.105, 0.05}};
};

const SensorCase& Sensors() {
  static const SensorCase* made = [] {
    auto* c = new SensorCase;
    c->object = XBox();
    model::Wrt goal = c->object.goal();
    goal.name = "y_sensor";
    model::Wrt info = c->object.FindWrt("end_touch");
    info.name = "x_sensor";
    info.cost = 1.0;
    c->object.wrts = {goal, info};
    c->object.goal_wrt = "y_sensor";
    c->object.goal_region = {0.04, 0.015, DegToRad(5)};
    c->compiled.object = c->object.name;
    c->compiled.relative_grid = RelativeGridFor(c->grid);
    const PoseGrid& relative = c->compiled.relative_grid;
    for (int axis : {1, 0}) {
      CompiledWrt wrt;
      wrt.name = axis == 1 ? "y_sensor" : "x_sensor";
      wrt.kind = axis == 1 ? model::WrtKind::kGoal : model::WrtKind::kInfo;
      const int n = relative.count(static_cast<belief::Axis>(axis));
      for (int r = 0; r < relative.num_cells(); ++r) {
        const belief::CellIndex cell = relative.Cell(r);
        wrt.assignment.push_back(axis == 1 ? cell.j : cell.i);
      }
      for (int k = 0; k < n; ++k) {
        CompiledCluster cluster;
        cluster.stats.kept = true;
        cluster.representative.contacts.push_back({1, 0, {0, 0, 0.05}, {1, 0, 0}, true});
        for (int r = 0; r < relative.num_cells(); ++r) {
          cluster.log_likelihood_steps.push_back(
              wrt.assignment[r] == k ? 0 : CompiledCluster::kRuledOut);
        }
        wrt.clusters.push_back(std::move(cluster));
      }
      wrt.num_kept = n;
      c->compiled.wrts.push_back(std::move(wrt));
    }
    return c;
  }();
  return *made;
}

TEST(LookaheadTest, EntropyLeavesAndRiskLeavesChooseDifferentlyWhenTheyDisagree) {
  const SensorCase& c = Sensors();
  const estimation::Filter filter(LongBox().hand, c.object, LongBox().sdf,
                                  testing::SharedContext());
  const Belief belief = Belief::FromGaussian({0, 0, 0}, 0.04, 0.02, 0.01, c.grid);
  ASSERT_GT(Risk(belief, c.object), 0.5);
  const LookaheadSearch risk_search(c.object, filter, c.compiled, {.leaf = LeafValue::kRisk},
                                    model::Workspace{}, testing::SharedContext());
  const LookaheadSearch entropy_search(c.object, filter, c.compiled, {.leaf = LeafValue::kEntropy},
                                       model::Workspace{}, testing::SharedContext());
  const SearchResult by_risk = risk_search.Search(belief);
  const SearchResult by_entropy = entropy_search.Search(belief);
  ASSERT_NE(by_risk.best, nullptr);
  ASSERT_NE(by_entropy.best, nullptr);
  EXPECT_EQ(by_risk.best->name, "y_sensor");
  EXPECT_EQ(by_entropy.best->name, "x_sensor");
  // The values are what the construction says: 1 + the other axis's risk or entropy.
  EXPECT_NEAR(Candidate(by_risk, "y_sensor").value, 1.0 + 0.26, 0.05);
  EXPECT_NEAR(Candidate(by_risk, "x_sensor").value, 1.0 + 0.45, 0.06);
  EXPECT_NEAR(Candidate(by_entropy, "y_sensor").value, 1.0 + 2.80, 0.1);
  EXPECT_NEAR(Candidate(by_entropy, "x_sensor").value, 1.0 + 2.11, 0.1);
}

}  // namespace
}  // namespace tactex::planning
