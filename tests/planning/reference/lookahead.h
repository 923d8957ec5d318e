// The lookahead search as it was before its speed-up (main at 0494a89), kept unchanged but for
// its namespace (tactex::planning::reference) and include paths, as the reference that
// lookahead_exactness_test.cc compares the library's faster search against. It shares the
// library's config and result types (tactex/planning/lookahead.h). Not production code.
#pragma once

#include <vector>

#include "tactex/belief/belief.h"
#include "tactex/common/execution_context.h"
#include "tactex/estimation/filter.h"
#include "tactex/model/object_model.h"
#include "tactex/model/workspace.h"
#include "tactex/model/wrt.h"
#include "tactex/planning/compiled_model.h"
#include "tactex/planning/lookahead.h"

namespace tactex::planning::reference {

/// Finite-lookahead search over WRTs and clustered observations (the paper, III-C.2):
///   V_0(b) = ρ0(b) (or H(b)),
///   V_n(b) = min_j Σ_o Pr(o | b, τ_j(ŵ(b))) U_n(SE(b, τ_j, o), τ_j),
///   U_n(b', τ) = ρ0(b') if τ = τ* and ρ0(b') < δ, else V_{n−1}(b') + c_τ,
/// the actions at b being τ_j(ŵ(b)) for the WRTs feasible at ŵ(b) (Workspace::CheckPath),
/// ŵ(b) = Aim(object, b) as the policies aim what they execute, and ρ0 measured there.
/// Pr(o | b, τ(ŵ)) of a cluster is the belief mass of the cells whose nominal observation
/// (looked up at their pose relative to ŵ) falls in it; only clusters kept by sub-sampling
/// are branched on, the most likely of them until their summed probability exceeds
/// branch_mass (renormalized), after belief-dependent clustering at the root.
/// Deterministic: the same belief gives the same values for any thread count.
///
/// Holds references to the object, filter, compiled model and execution context, which must
/// outlive it. Immutable; Search may be called from several threads.
class LookaheadSearch {
 public:
  /// WRTs whose waypoints at ŵ leave `workspace` are not candidates. The root's branches
  /// run on config.num_threads threads of `context` (the filter's, typically: the branches'
  /// belief updates run their own loops on the filter's context).
  /// @throws tactex::Error when the objective or config is invalid or the compiled model
  /// lacks one of the object's WRTs.
  LookaheadSearch(const model::ObjectModel& object, const estimation::Filter& filter,
                  const CompiledModel& compiled, LookaheadObjective objective,
                  const model::Workspace& workspace, ExecutionContext& context,
                  LookaheadConfig config = {});

  /// The value of every WRT at `belief` and the best one.
  SearchResult Search(const belief::Belief& belief) const;

  /// Pr(o_c | b, τ(ŵ(b))) for every cluster c of `wrt` (pruned ones included).
  std::vector<double> ClusterProbabilities(const belief::Belief& belief,
                                           const model::Wrt& wrt) const;

  /// SE(b, τ(ŵ(b)), o_c) as the search computes it, for cluster `cluster` of `wrt` (kept or
  /// not under kFilter; kept only under kCompiled). @throws tactex::Error otherwise.
  belief::Belief Posterior(const belief::Belief& belief, const model::Wrt& wrt, int cluster) const;

  /// ρ0 over the search's representation (equal to planning::Risk for the same belief).
  double Risk(const belief::Belief& belief) const;

  const LookaheadObjective& objective() const { return objective_; }
  const model::Workspace& workspace() const { return workspace_; }
  const LookaheadConfig& config() const { return config_; }
  const CompiledModel& compiled() const { return compiled_; }

 public:
  struct Node;  ///< A search belief (sparse); defined in the source.

 private:
  struct Stats;
  struct NodeContext;
  Node MakeNode(const belief::Belief& belief) const;
  belief::Belief ToBelief(const Node& node) const;
  NodeContext Context(const Node& node) const;
  std::vector<double> Probabilities(const Node& node, const NodeContext& context, int wrt) const;
  Node Update(const Node& node, const NodeContext& context, int wrt, int cluster,
              Stats* stats) const;
  double Leaf(const Node& node) const;
  double NodeRisk(const Node& node) const;
  double U(const Node& posterior, int wrt, int n, Stats* stats) const;
  double Value(const Node& node, int n, Stats* stats) const;
  double ActionValue(const Node& node, const NodeContext& context, int wrt, int n,
                     Stats* stats) const;

  // The steps of Search (see the source).
  struct Branch;
  struct Root;
  Root MakeRoot(const belief::Belief& belief) const;
  std::vector<std::vector<int>> CostTiers(const NodeContext& context) const;
  bool CannotWin(const std::vector<int>& tier, const SearchResult& result) const;
  void ClusterRootBranches(const std::vector<int>& tier, Root* root) const;
  void ValueTier(const std::vector<int>& tier, Root* root) const;
  void PickBest(SearchResult* result) const;

  const model::ObjectModel& object_;
  const estimation::Filter& filter_;
  const CompiledModel& compiled_;
  ExecutionContext& context_;
  LookaheadObjective objective_;
  model::Workspace workspace_;
  LookaheadConfig config_;
  std::vector<const CompiledWrt*> compiled_wrts_;  ///< Parallel to object_.wrts.
  int goal_ = 0;                                   ///< Index of the goal WRT in object_.wrts.
  std::vector<int> action_order_;                  ///< The goal, then the others by cost.
  /// exp(−k · step / (1 + nominal_noise_ratio)) for each likelihood step k.
  std::vector<double> step_weight_;
};

}  // namespace tactex::planning::reference
