// Prints everything LookaheadSearch::Search returns, every double in hexadecimal (printf's
// %a), for a fixed set of beliefs, depths and configs: the power drill at the benchmark's
// high prior (the default 31 × 31 × 25 grid, tables from the user's cache as
// benchmarks/planning_benchmark.cc loads them) and the long box on the tests' 17 × 17 × 13
// grid. Two builds search identically when their outputs are equal byte for byte
// (docs/performance.md, "First-action selection"). A tool, not a test: the drill's searches
// at depth 3 take seconds, and its tables a minute to compile the first time.
//
// Usage: tactex_lookahead_fingerprint [drill|box]...   (both when none is named)
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "tactex/belief/belief.h"
#include "tactex/estimation/filter.h"
#include "tactex/planning/compiled_model.h"
#include "tactex/planning/lookahead.h"
#include "testing/compiled_shipped.h"
#include "testing/execution_context.h"
#include "testing/paths.h"
#include "testing/shipped.h"

namespace tactex::planning {
namespace {

using belief::Belief;
using belief::PoseGrid;
using geometry::DegToRad;

void Print(const SearchResult& result) {
  std::printf(" best %s value %a predicted %a nodes %d updates %d\n",
              result.best != nullptr ? result.best->name.c_str() : "-", result.best_value,
              result.predicted_risk.value_or(-1.0), result.nodes_expanded, result.belief_updates);
  for (const CandidateValue& c : result.candidates) {
    std::printf("  %s feasible %d pruned %d value %a branches %d branch_mass %a kept %a",
                c.wrt->name.c_str(), c.feasible ? 1 : 0, c.pruned ? 1 : 0, c.value, c.branches,
                c.branch_mass, c.kept_mass);
    if (c.predicted_risk.has_value()) std::printf(" predicted %a", *c.predicted_risk);
    std::printf(" %s\n", c.infeasible_reason.c_str());
    for (const BranchPrediction& b : c.predicted_branches) {
      std::printf("   cluster %d p %a risk %a\n", b.cluster, b.probability, b.risk);
    }
  }
}

// Gaussians about several means and spreads, and the prior times seeded noise with some
// cells emptied and excluded mass set, on `grid`.
std::vector<std::pair<std::string, Belief>> Beliefs(const PoseGrid& grid,
                                                    const std::array<double, 3>& sigma) {
  std::vector<std::pair<std::string, Belief>> beliefs;
  beliefs.emplace_back("prior",
                       Belief::FromGaussian({0, 0, 0}, sigma[0], sigma[1], sigma[2], grid));
  beliefs.emplace_back(
      "offset", Belief::FromGaussian({0.01, -0.015, 0.2}, sigma[0], sigma[1], sigma[2], grid));
  beliefs.emplace_back("narrower", Belief::FromGaussian({0, 0, 0}, 0.02, 0.02, DegToRad(10), grid));
  beliefs.emplace_back("skewed",
                       Belief::FromGaussian({0.02, 0.01, -0.3}, 0.01, 0.03, DegToRad(20), grid));
  beliefs.emplace_back("narrow",
                       Belief::FromGaussian({0.004, 0, 0}, 0.005, 0.005, DegToRad(3), grid));
  const Belief prior = beliefs.front().second;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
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

std::vector<Case> Cases(int max_depth) {
  std::vector<Case> cases;
  for (int depth = 1; depth <= max_depth; ++depth) {
    cases.push_back({"default d" + std::to_string(depth), {.depth = depth}, {}});
  }
  LookaheadConfig exact;
  exact.exact_root_values = true;
  cases.push_back({"exact_root_values d2", {.depth = 2}, exact});
  cases.push_back({"entropy d1", {.depth = 1, .leaf = LeafValue::kEntropy}, {}});
  cases.push_back({"entropy d2", {.depth = 2, .leaf = LeafValue::kEntropy}, {}});
  LookaheadConfig transition;
  transition.transition = true;
  cases.push_back({"transition d1", {.depth = 1}, transition});
  cases.push_back({"transition d2", {.depth = 2}, transition});
  LookaheadConfig noise;
  noise.nominal_noise_ratio = 1.0;
  cases.push_back({"nominal_noise 1 d2", {.depth = 2}, noise});
  LookaheadConfig wide;
  wide.root_branch_mass = 0.95;
  wide.exact_root_values = true;
  cases.push_back({"root_branch_mass 0.95 d2", {.depth = 2}, wide});
  LookaheadConfig one_thread;
  one_thread.num_threads = 1;
  cases.push_back({"one thread d2", {.depth = 2}, one_thread});
  LookaheadConfig no_root_clustering;
  no_root_clustering.root_clustering = false;
  cases.push_back({"no root clustering d2", {.depth = 2}, no_root_clustering});
  cases.push_back({"threshold 0.3 d2", {.depth = 2, .risk_threshold = 0.3}, {}});
  return cases;
}

void Run(const std::string& label, const model::ObjectModel& object,
         const estimation::Filter& filter, const CompiledModel& compiled, const PoseGrid& grid,
         int max_depth) {
  for (const auto& [belief_name, belief] : Beliefs(grid, compiled.config.prior_sigma)) {
    for (const Case& c : Cases(max_depth)) {
      const LookaheadSearch search(object, filter, compiled, c.objective, model::Workspace{},
                                   testing::SharedContext(), c.config);
      std::printf("%s %s %s\n", label.c_str(), belief_name.c_str(), c.name.c_str());
      Print(search.Search(belief));
      std::fflush(stdout);
    }
  }
}

void Drill() {
  const testing::ShippedScene& drill = testing::Shipped("power_drill");
  const CompiledModel compiled = LoadOrCompileModel(drill.hand, drill.object, drill.sdf,
                                                    CompiledModelConfig{}, testing::CacheDir());
  estimation::FilterConfig config;
  config.observation.num_threads = 1;
  const estimation::Filter filter(drill.hand, drill.object, drill.sdf, testing::SharedContext(),
                                  config);
  const auto& sigma = compiled.config.prior_sigma;
  Run("drill", drill.object, filter, compiled,
      PoseGrid::ForPrior({0, 0, 0}, sigma[0], sigma[1], sigma[2]), 3);
}

void Box() {
  const testing::CompiledShippedScene& box = testing::CompiledShipped("box", {17, 17, 13});
  Run("box", box.object, box.filter, box.compiled, box.grid, 3);
}

}  // namespace
}  // namespace tactex::planning

int main(int argc, char** argv) {
  std::vector<std::string> which(argv + 1, argv + argc);
  if (which.empty()) which = {"drill", "box"};
  for (const std::string& w : which) {
    if (w == "drill") {
      tactex::planning::Drill();
    } else if (w == "box") {
      tactex::planning::Box();
    } else {
      std::fprintf(stderr, "tactex_lookahead_fingerprint: unknown scene '%s' (drill, box)\n",
                   w.c_str());
      return 1;
    }
  }
  return 0;
}
