#pragma once

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "tactex/belief/belief.h"
#include "tactex/common/execution_context.h"
#include "tactex/common/serialize.h"
#include "tactex/estimation/filter.h"
#include "tactex/model/object_model.h"
#include "tactex/model/workspace.h"
#include "tactex/model/wrt.h"
#include "tactex/planning/compiled_model.h"
#include "tactex/planning/observation_clusters.h"

namespace tactex::planning {

/// What the leaves of the search are worth: V0(b).
enum class LeafValue {
  kRisk,     ///< ρ0(b), the paper's RRG-Info.
  kEntropy,  ///< H(b) in nats, RRG-Info-Entropy (the paper's [11]).
};

/// How the search computes SE(b, τ_j, o) for a cluster's representative observation o.
enum class BeliefUpdate {
  /// The compiled likelihood table of the representative (its contact factors under the
  /// filter's observation model, tabulated over relative poses at compile time) times b;
  /// the transition model as LookaheadConfig::transition says. Fast.
  kCompiled,
  /// estimation::Filter::Update with the representative placed at ŵ (contacts only, no
  /// swept paths): the exact estimator, the reference kCompiled is checked against.
  kFilter,
};

}  // namespace tactex::planning

template <>
struct tactex::EnumNames<tactex::planning::LeafValue> {
  static constexpr std::array<EnumEntry<planning::LeafValue>, 2> kEntries = {{
      {planning::LeafValue::kRisk, "risk"},
      {planning::LeafValue::kEntropy, "entropy"},
  }};
};
template <>
struct tactex::EnumNames<tactex::planning::BeliefUpdate> {
  static constexpr std::array<EnumEntry<planning::BeliefUpdate>, 2> kEntries = {{
      {planning::BeliefUpdate::kCompiled, "compiled"},
      {planning::BeliefUpdate::kFilter, "filter"},
  }};
};

namespace tactex::planning {

/// What the search optimizes: the policy's, not the search's tuning (LookaheadConfig). The
/// strategy fixes the depth and the leaves, the termination rule δ.
struct LookaheadObjective {
  int depth = 1;  ///< D ≥ 1: the tree has D layers of actions.
  LeafValue leaf = LeafValue::kRisk;
  /// δ: U_n(b, τ*) = ρ0(b) when ρ0(b) < δ (the episode may end there), in (0, 1).
  double risk_threshold = 0.1;
};

/// @throws tactex::Error naming the field when a parameter is out of range.
void ValidateLookaheadObjective(const LookaheadObjective& objective);

/// How the lookahead search computes its values (the paper, III-C.2 and IV-A.2): tuning
/// that leaves the objective (LookaheadObjective) and the workspace to the caller.
struct LookaheadConfig {
  BeliefUpdate update = BeliefUpdate::kCompiled;
  /// kCompiled only: whether goal and information WRTs move the belief through the
  /// transition model (bump mixture) before the likelihood, as the filter does. Off by
  /// default: it costs ~3 ms per update on a full grid and changes the values little (it
  /// blurs every contact outcome alike). Re-orientation WRTs always apply theirs.
  bool transition = false;
  /// Belief-dependent clustering at the root (IV-A.2), done when depth ≥ this (at depth 1
  /// it saves nothing: the leaves are the posteriors it would have to compute anyway).
  bool root_clustering = true;
  int root_clustering_min_depth = 2;
  /// An action whose kept clusters carry less than this of b's probability is treated as
  /// uninformative: its outcome is b itself.
  double min_kept_mass = 1e-3;
  /// Cells of a search belief at or below this probability are dropped (set to 0).
  double support_threshold = 1e-12;
  /// A non-goal WRT is worth at least its cost (every V is ≥ 0). When false, root
  /// candidates that cost at least the best value found among cheaper ones are not searched
  /// (CandidateValue::pruned, value = that bound); inner nodes always prune this way. The
  /// choice is the same either way; only the reported values of such candidates differ.
  bool exact_root_values = false;
  /// Belief-dependent sub-sampling at the root, as reduction.branch_mass and max_branches
  /// are at inner nodes: the root's value and its prediction (CandidateValue::
  /// predicted_risk) average the most likely outcomes until their probability exceeds this
  /// much of the kept mass, at most root_max_branches. More mass makes the prediction cover
  /// more of b at the cost of a subtree per extra branch (docs/planning.md, "Known limits").
  double root_branch_mass = 0.5;
  int root_max_branches = 12;
  /// kCompiled only: the search's nominal observations are noise-free and taken at cell
  /// centres, but an executed action's are not: the object lies anywhere in its cell, and
  /// the readings carry the sensors' noise. With a ratio > 0 each predicted posterior uses
  /// the likelihood averaged over that noise, taken as this ratio times the variance of the
  /// likelihood's own factors (σl and σn with the cell's spread): for a Gaussian factor that
  /// is the factor at 1 + ratio times its variance, so the search weighs each compiled
  /// −log L divided by 1 + ratio (a tempered likelihood). 0 (the default) is the paper's
  /// noise-free search; 1 takes the realized observation's spread as large as the
  /// likelihood's own. Measured: it calibrates the low predictions a little and loses
  /// success, so it stays off (docs/planning.md, "Calibration").
  double nominal_noise_ratio = 0.0;
  /// Threads over the root's branches (each branch's subtree runs on one thread).
  int num_threads = 2;
  /// Only the belief-dependent fields are used here (branch_mass, max_branches and the
  /// root clustering's); the rest were applied when compiling.
  ObservationReductionConfig reduction;

  /// Every field but depth, leaf, risk_threshold and workspace, which the caller sets from
  /// its own (EpisodeConfig's depth, strategy, target success and world).
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(TACTEX_NVP(update));
    a->Visit(TACTEX_NVP(transition));
    a->Visit(TACTEX_NVP(root_clustering));
    a->Visit(TACTEX_NVP(root_clustering_min_depth));
    a->Visit(TACTEX_NVP(min_kept_mass));
    a->Visit(TACTEX_NVP(support_threshold));
    a->Visit(TACTEX_NVP(exact_root_values));
    a->Visit(TACTEX_NVP(root_branch_mass));
    a->Visit(TACTEX_NVP(root_max_branches));
    a->Visit(TACTEX_NVP(nominal_noise_ratio));
    a->Visit(TACTEX_NVP_PERFORMANCE(num_threads));
    a->Visit(TACTEX_NVP(reduction));
  }
  /// Whether every parameter is in range; otherwise false, with the first field that is not
  /// and why in `error` ("reduction.max_branches must be >= 1, got 0").
  bool IsValid(std::string* error) const;
};

/// One observation branch of a root action as the search valued it: the outcome the search
/// expects after one step.
struct BranchPrediction {
  int cluster = -1;  ///< The representative's cluster; -1 when the action is uninformative.
  /// Pr(o | b, τ(ŵ)) renormalized over the branches the search evaluated (they sum to 1).
  double probability = 0.0;
  /// ρ0(SE(b, τ, o)): the posterior's risk of the goal WRT aimed at that posterior's own
  /// Aim (its MAP), the quantity planning::Risk reports once the filter has updated.
  double risk = 0.0;
};

/// The search's verdict on one WRT at the root.
struct CandidateValue {
  const model::Wrt* wrt = nullptr;
  bool feasible = true;
  std::string infeasible_reason;
  /// Σ_o Pr(o | b, τ_j(ŵ)) U_D(SE(b, τ_j, o), τ_j) over the branched clusters (their
  /// probabilities renormalized); +inf when infeasible; a lower bound (its cost) when pruned.
  double value = std::numeric_limits<double>::infinity();
  /// Not searched: its cost alone was no better than the best value (see
  /// LookaheadConfig::exact_root_values).
  bool pruned = false;
  int branches = 0;          ///< Observation branches at the root.
  double branch_mass = 0.0;  ///< Their probability under b (before renormalizing).
  double kept_mass = 0.0;    ///< Probability of all kept clusters under b.
  /// The one-step predicted risk Σ_o Pr(o | b, τ_j(ŵ)) ρ0(SE(b, τ_j, o)) over the same
  /// branches as `value` (probabilities renormalized), whatever the depth and the leaves:
  /// what the filter's ρ0 should be, on average, after τ_j is executed. Absent when the
  /// candidate was not searched (infeasible or pruned).
  std::optional<double> predicted_risk;
  /// The branches behind predicted_risk, most likely first (empty when it is absent).
  std::vector<BranchPrediction> predicted_branches;
};

/// What a search found, and what it cost.
struct SearchResult {
  const model::Wrt* best = nullptr;  ///< Least expected value; nullptr when none is feasible.
  double best_value = std::numeric_limits<double>::infinity();
  /// The best candidate's CandidateValue::predicted_risk; absent when best is nullptr.
  std::optional<double> predicted_risk;
  std::vector<CandidateValue> candidates;  ///< In the object's WRT order.
  int nodes_expanded = 0;  ///< Belief nodes whose actions were evaluated (the root included).
  int belief_updates = 0;  ///< SE computations.
  double elapsed_ms = 0.0;
};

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
  std::array<double, 3> NodeVariance(const Node& node) const;
  /// `risk`, when given, is NodeRisk(posterior).
  double U(const Node& posterior, int wrt, int n, Stats* stats,
           std::optional<double> risk = std::nullopt) const;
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

}  // namespace tactex::planning
