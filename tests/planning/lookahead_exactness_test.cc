// The library's lookahead search against the search as it was before its speed-up
// (tests/planning/reference/, main at 0494a89): on fixed beliefs of the long box, at depths 1
// to 3 and under every config that changes the search's path, the two return the same
// choice, values, predictions, branches and counts, bit for bit. (The drill at the
// benchmark's prior is compared across builds by tactex_lookahead_fingerprint; see
// docs/performance.md, "First-action selection".)
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "planning/reference/lookahead.h"
#include "tactex/planning/lookahead.h"
#include "testing/compiled_shipped.h"
#include "testing/execution_context.h"

namespace tactex::planning {
namespace {

using belief::Belief;
using geometry::DegToRad;

const testing::CompiledShippedScene& Box() { return testing::CompiledShipped("box", {17, 17, 13}); }

// Gaussians of several means and spreads, and the prior times seeded noise with a fifth of
// its cells emptied and some mass excluded: beliefs whose supports and MAPs differ.
std::vector<std::pair<std::string, Belief>> Beliefs() {
  const belief::PoseGrid& grid = Box().grid;
  const auto& sigma = Box().compiled.config.prior_sigma;
  std::vector<std::pair<std::string, Belief>> beliefs;
  beliefs.emplace_back("prior",
                       Belief::FromGaussian({0, 0, 0}, sigma[0], sigma[1], sigma[2], grid));
  beliefs.emplace_back(
      "offset", Belief::FromGaussian({0.01, -0.015, 0.2}, sigma[0], sigma[1], sigma[2], grid));
  beliefs.emplace_back("narrower", Belief::FromGaussian({0, 0, 0}, 0.02, 0.02, DegToRad(10), grid));
  beliefs.emplace_back("length_known",
                       Belief::FromGaussian({0, 0, 0}, 0.003, 0.003, DegToRad(1), grid));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Belief& prior = beliefs.front().second;
  std::vector<double> weights(prior.probabilities().begin(), prior.probabilities().end());
  for (double& w : weights) {
    const double u = unit(rng);
    w = u < 0.2 ? 0.0 : w * u;
  }
  Belief noisy(grid, std::move(weights));
  noisy.set_excluded_mass(0.05);
  beliefs.emplace_back("noisy", std::move(noisy));
  return beliefs;
}

struct Case {
  std::string name;
  LookaheadObjective objective;
  LookaheadConfig config;
};

std::vector<Case> Cases() {
  std::vector<Case> cases;
  for (int depth = 1; depth <= 3; ++depth) {
    cases.push_back({"default d" + std::to_string(depth), {.depth = depth}, {}});
  }
  LookaheadConfig exact;
  exact.exact_root_values = true;
  cases.push_back({"exact_root_values d2", {.depth = 2}, exact});
  cases.push_back({"entropy d2", {.depth = 2, .leaf = LeafValue::kEntropy}, {}});
  LookaheadConfig transition;
  transition.transition = true;
  cases.push_back({"transition d2", {.depth = 2}, transition});
  LookaheadConfig noise;
  noise.nominal_noise_ratio = 1.0;
  cases.push_back({"nominal_noise 1 d2", {.depth = 2}, noise});
  LookaheadConfig wide;
  wide.root_branch_mass = 0.95;
  wide.exact_root_values = true;
  cases.push_back({"root_branch_mass 0.95 d2", {.depth = 2}, wide});
  LookaheadConfig flat;
  flat.root_clustering = false;
  flat.num_threads = 1;
  cases.push_back({"no root clustering, one thread d2", {.depth = 2}, flat});
  cases.push_back({"threshold 0.3 d3", {.depth = 3, .risk_threshold = 0.3}, {}});
  return cases;
}

void ExpectSame(const SearchResult& fast, const SearchResult& slow) {
  EXPECT_EQ(fast.best, slow.best);
  EXPECT_EQ(fast.best_value, slow.best_value);
  EXPECT_EQ(fast.predicted_risk, slow.predicted_risk);
  EXPECT_EQ(fast.nodes_expanded, slow.nodes_expanded);
  EXPECT_EQ(fast.belief_updates, slow.belief_updates);
  ASSERT_EQ(fast.candidates.size(), slow.candidates.size());
  for (size_t j = 0; j < fast.candidates.size(); ++j) {
    const CandidateValue& a = fast.candidates[j];
    const CandidateValue& b = slow.candidates[j];
    SCOPED_TRACE(b.wrt->name);
    EXPECT_EQ(a.wrt, b.wrt);
    EXPECT_EQ(a.feasible, b.feasible);
    EXPECT_EQ(a.infeasible_reason, b.infeasible_reason);
    EXPECT_EQ(a.value, b.value);
    EXPECT_EQ(a.pruned, b.pruned);
    EXPECT_EQ(a.branches, b.branches);
    EXPECT_EQ(a.branch_mass, b.branch_mass);
    EXPECT_EQ(a.kept_mass, b.kept_mass);
    EXPECT_EQ(a.predicted_risk, b.predicted_risk);
    ASSERT_EQ(a.predicted_branches.size(), b.predicted_branches.size());
    for (size_t k = 0; k < a.predicted_branches.size(); ++k) {
      EXPECT_EQ(a.predicted_branches[k].cluster, b.predicted_branches[k].cluster);
      EXPECT_EQ(a.predicted_branches[k].probability, b.predicted_branches[k].probability);
      EXPECT_EQ(a.predicted_branches[k].risk, b.predicted_branches[k].risk);
    }
  }
}

TEST(LookaheadExactnessTest, TheSearchReturnsWhatTheReferenceReturnsBitForBit) {
  const testing::CompiledShippedScene& box = Box();
  int searched = 0;
  for (const auto& [belief_name, belief] : Beliefs()) {
    for (const Case& c : Cases()) {
      SCOPED_TRACE(belief_name + ", " + c.name);
      const LookaheadSearch fast(box.object, box.filter, box.compiled, c.objective,
                                 model::Workspace{}, testing::SharedContext(), c.config);
      const reference::LookaheadSearch slow(box.object, box.filter, box.compiled, c.objective,
                                            model::Workspace{}, testing::SharedContext(), c.config);
      ExpectSame(fast.Search(belief), slow.Search(belief));
      ++searched;
    }
  }
  EXPECT_EQ(searched, 50);
}

// The public helpers that share the search's internals: cluster probabilities, posteriors
// and ρ0.
TEST(LookaheadExactnessTest, PosteriorsProbabilitiesAndRiskAreTheReferencesBitForBit) {
  const testing::CompiledShippedScene& box = Box();
  const LookaheadSearch fast(box.object, box.filter, box.compiled, {}, model::Workspace{},
                             testing::SharedContext());
  const reference::LookaheadSearch slow(box.object, box.filter, box.compiled, {},
                                        model::Workspace{}, testing::SharedContext());
  int compared = 0;
  for (const auto& [belief_name, belief] : Beliefs()) {
    SCOPED_TRACE(belief_name);
    EXPECT_EQ(fast.Risk(belief), slow.Risk(belief));
    for (const model::Wrt& wrt : box.object.wrts) {
      const std::vector<double> p = fast.ClusterProbabilities(belief, wrt);
      EXPECT_EQ(p, slow.ClusterProbabilities(belief, wrt));
      const CompiledWrt& table = box.compiled.Find(wrt.name);
      for (int c : SelectMostLikely(p, 0.9, 4)) {
        if (!table.clusters[c].stats.kept) continue;
        const Belief a = fast.Posterior(belief, wrt, c);
        const Belief b = slow.Posterior(belief, wrt, c);
        EXPECT_TRUE(a.grid() == b.grid());
        EXPECT_EQ(a.excluded_mass(), b.excluded_mass());
        EXPECT_TRUE(std::equal(a.probabilities().begin(), a.probabilities().end(),
                               b.probabilities().begin(), b.probabilities().end()))
            << wrt.name << " cluster " << c;
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 20);
}

}  // namespace
}  // namespace tactex::planning
