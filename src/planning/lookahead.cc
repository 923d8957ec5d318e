#include "tactex/planning/lookahead.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>

#include "tactex/common/config_check.h"
#include "tactex/common/error.h"
#include "tactex/common/parallel_for.h"
#include "tactex/planning/nominal_observations.h"
#include "tactex/planning/risk.h"

namespace tactex::planning {

using belief::Axis;
using belief::Belief;
using belief::PoseGrid;
using geometry::TablePose;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// A belief as the search holds it, sparse: the cells that carry mass (increasing) and
// their probabilities (normalized).
struct LookaheadSearch::Node {
  PoseGrid grid{{0.0, 0.0, 0.0}, {1, 1, 1}, {1.0, 1.0, 1.0}};
  std::vector<int> support;
  std::vector<double> p;  // parallel to support
  int map = 0;            // the MAP cell (lowest index on ties)
  double excluded = 0.0;  // Belief::excluded_mass: counted as outside the goal region
};

struct LookaheadSearch::Stats {
  int nodes = 0;
  int updates = 0;
  void Add(const Stats& other) {
    nodes += other.nodes;
    updates += other.updates;
  }
};

// What every action at a node shares: ŵ, the relative cell of each support cell, and which
// WRTs are feasible there.
struct LookaheadSearch::NodeContext {
  TablePose at;
  RelativeIndexer indexer;
  std::vector<int> relative;  // parallel to Node::support
  std::vector<char> feasible;
  std::vector<std::string> infeasible_reasons;
};

namespace {

// Makes `node` the normalized distribution of `weights` over `cells` (increasing, parallel),
// dropping cells at or below `threshold` after normalizing. False when the weights sum to 0.
bool Finalize(const std::vector<int>& cells, const std::vector<double>& weights, double threshold,
              LookaheadSearch::Node* node);

}  // namespace

namespace {

bool Finalize(const std::vector<int>& cells, const std::vector<double>& weights, double threshold,
              LookaheadSearch::Node* node) {
  double sum = 0.0;
  for (double w : weights) sum += w;
  if (!(sum > 0.0)) return false;
  node->support.clear();
  node->p.clear();
  double kept = 0.0;
  for (size_t i = 0; i < cells.size(); ++i) {
    if (weights[i] / sum > threshold) {
      node->support.push_back(cells[i]);
      node->p.push_back(weights[i]);
      kept += weights[i];
    }
  }
  if (node->support.empty()) {
    // Everything is tiny but not zero: keep the largest.
    const size_t best = std::max_element(weights.begin(), weights.end()) - weights.begin();
    node->support.push_back(cells[best]);
    node->p.push_back(weights[best]);
    kept = weights[best];
  }
  size_t map = 0;
  for (size_t i = 0; i < node->p.size(); ++i) {
    node->p[i] /= kept;
    if (node->p[i] > node->p[map]) map = i;
  }
  node->map = node->support[map];
  return true;
}

}  // namespace

void ValidateLookaheadObjective(const LookaheadObjective& o) {
  if (o.depth < 1) TACTEX_THROW("LookaheadObjective: depth must be >= 1, got " << o.depth);
  if (!(o.risk_threshold > 0.0 && o.risk_threshold < 1.0)) {
    TACTEX_THROW("LookaheadObjective: risk_threshold must be in (0, 1), got " << o.risk_threshold);
  }
}

bool LookaheadConfig::IsValid(std::string* error) const {
  return CheckAtLeast(root_clustering_min_depth, 1, "root_clustering_min_depth", error) &&
         Require(min_kept_mass >= 0.0 && min_kept_mass < 1.0, "min_kept_mass", "in [0, 1)",
                 min_kept_mass, error) &&
         Require(support_threshold >= 0.0 && support_threshold < 1.0, "support_threshold",
                 "in [0, 1)", support_threshold, error) &&
         Require(root_branch_mass > 0.0 && root_branch_mass <= 1.0, "root_branch_mass", "in (0, 1]",
                 root_branch_mass, error) &&
         CheckAtLeast(root_max_branches, 1, "root_max_branches", error) &&
         CheckNonNegative(nominal_noise_ratio, "nominal_noise_ratio", error) &&
         CheckAtLeast(num_threads, 1, "num_threads", error) &&
         CheckNested(reduction, "reduction", error);
}

LookaheadSearch::LookaheadSearch(const model::ObjectModel& object, const estimation::Filter& filter,
                                 const CompiledModel& compiled, LookaheadObjective objective,
                                 const model::Workspace& workspace, ExecutionContext& context,
                                 LookaheadConfig config)
    : object_(object),
      filter_(filter),
      compiled_(compiled),
      context_(context),
      objective_(objective),
      workspace_(workspace),
      config_(config) {
  ValidateLookaheadObjective(objective_);
  ThrowIfInvalid(config_, "LookaheadConfig");
  if (object.wrts.empty()) TACTEX_THROW("object '" << object.name << "' has no WRTs");
  for (size_t j = 0; j < object.wrts.size(); ++j) {
    compiled_wrts_.push_back(&compiled.Find(object.wrts[j].name));
    if (&object.wrts[j] == &object.goal()) goal_ = static_cast<int>(j);
  }
  for (size_t j = 0; j < object.wrts.size(); ++j) action_order_.push_back(static_cast<int>(j));
  std::stable_sort(action_order_.begin(), action_order_.end(), [&](int a, int b) {
    if ((a == goal_) != (b == goal_)) return a == goal_;
    return object.wrts[a].cost < object.wrts[b].cost;
  });
  const double nats_per_step =
      compiled.config.likelihood_step_nats / (1.0 + config_.nominal_noise_ratio);
  for (int k = 0; k < CompiledCluster::kRuledOut; ++k) {
    step_weight_.push_back(std::exp(-nats_per_step * k));
  }
}

LookaheadSearch::Node LookaheadSearch::MakeNode(const Belief& belief) const {
  Node node{belief.grid(), {}, {}, 0};
  std::vector<int> cells;
  std::vector<double> weights;
  for (int s = 0; s < belief.num_cells(); ++s) {
    if (belief.probability(s) > 0.0) {
      cells.push_back(s);
      weights.push_back(belief.probability(s));
    }
  }
  TACTEX_CHECK(Finalize(cells, weights, config_.support_threshold, &node));
  node.excluded = belief.excluded_mass();
  return node;
}

Belief LookaheadSearch::ToBelief(const Node& node) const {
  std::vector<double> dense(node.grid.num_cells(), 0.0);
  for (size_t i = 0; i < node.support.size(); ++i) dense[node.support[i]] = node.p[i];
  Belief belief(node.grid, std::move(dense));
  belief.set_excluded_mass(node.excluded);
  return belief;
}

LookaheadSearch::NodeContext LookaheadSearch::Context(const Node& node) const {
  // The WRTs are compared where the policy would execute them.
  const TablePose at = Aim(object_, node.grid.CanonicalPose(node.map));
  NodeContext context{at, RelativeIndexer(compiled_.relative_grid, node.grid, at), {}, {}, {}};
  context.relative.reserve(node.support.size());
  for (int s : node.support) context.relative.push_back(context.indexer(s));
  for (const model::Wrt& wrt : object_.wrts) {
    const std::vector<Eigen::Isometry3d> waypoints = wrt.Instantiate(at);
    const auto reason = workspace_.CheckPath(waypoints);
    context.feasible.push_back(!reason.has_value());
    context.infeasible_reasons.push_back(reason.value_or(""));
  }
  return context;
}

std::vector<double> LookaheadSearch::Probabilities(const Node& node, const NodeContext& context,
                                                   int wrt) const {
  const CompiledWrt& compiled = *compiled_wrts_[wrt];
  std::vector<double> probabilities(compiled.clusters.size(), 0.0);
  for (size_t i = 0; i < node.support.size(); ++i) {
    probabilities[compiled.assignment[context.relative[i]]] += node.p[i];
  }
  return probabilities;
}

LookaheadSearch::Node LookaheadSearch::Update(const Node& node, const NodeContext& context, int wrt,
                                              int cluster, Stats* stats) const {
  ++stats->updates;
  const model::Wrt& action = object_.wrts[wrt];
  const CompiledCluster& compiled = compiled_wrts_[wrt]->clusters.at(cluster);
  const estimation::Observation observation = ToObservation(compiled.representative, context.at);
  // A posterior leaves out what its prior did (the filter's and the transition's beliefs do
  // not carry Belief::excluded_mass).
  const auto inherit = [&node](Node posterior) {
    posterior.excluded = node.excluded;
    return posterior;
  };
  if (config_.update == BeliefUpdate::kFilter) {
    return inherit(
        MakeNode(filter_.Update(ToBelief(node), action, context.at, observation).belief));
  }
  if (compiled.log_likelihood_steps.empty()) {
    TACTEX_THROW("cluster " << cluster << " of WRT '" << action.name
                            << "' was pruned and has no likelihood table");
  }
  const bool reorient = action.kind == model::WrtKind::kReorient;
  const bool touched = !compiled.representative.contacts.empty() ||
                       compiled.representative.felt_stop.has_value();
  // Goal and information WRTs: the transition (when configured) comes first, as in the filter.
  std::optional<Node> moved;
  const Node* source = &node;
  if (!reorient && config_.transition && touched) {
    moved = inherit(MakeNode(
        filter_.transition_model().Apply(ToBelief(node), action, context.at, observation).belief));
    source = &*moved;
  }
  std::vector<int> cells;
  std::vector<double> weights;
  cells.reserve(source->support.size());
  weights.reserve(source->support.size());
  const std::vector<uint8_t>& table = compiled.log_likelihood_steps;
  for (size_t i = 0; i < source->support.size(); ++i) {
    const int s = source->support[i];
    const int r = source == &node ? context.relative[i] : context.indexer(s);
    const uint8_t step = table[r];
    if (step == CompiledCluster::kRuledOut) continue;
    cells.push_back(s);
    weights.push_back(source->p[i] * step_weight_[step]);
  }
  Node posterior{source->grid, {}, {}, 0, node.excluded};
  if (!Finalize(cells, weights, config_.support_threshold, &posterior)) {
    // No cell with mass explains the representative: it teaches nothing here.
    posterior = *source;
  }
  if (reorient && touched) {
    return inherit(MakeNode(filter_.transition_model()
                                .Apply(ToBelief(posterior), action, context.at, observation)
                                .belief));
  }
  return posterior;
}

double LookaheadSearch::NodeRisk(const Node& node) const {
  // planning::Risk's arithmetic (GoalRegion::Contains through TablePose::Inverse and
  // Compose, the excluded mass counted outside), with the trigonometry hoisted per θ slice:
  // equal to it bit for bit.
  const PoseGrid& grid = node.grid;
  const TablePose at = Aim(object_, grid.CanonicalPose(node.map));
  const model::GoalRegion& region = object_.goal_region;
  const int nx = grid.count(Axis::kX);
  const int ny = grid.count(Axis::kY);
  const int nt = grid.count(Axis::kTheta);
  std::vector<double> xs(nx), ys(ny);
  for (int i = 0; i < nx; ++i) xs[i] = grid.AxisValue(Axis::kX, i);
  for (int j = 0; j < ny; ++j) ys[j] = grid.AxisValue(Axis::kY, j);
  struct Slice {
    double c, s, c2, s2;
    bool theta_inside;
  };
  std::vector<Slice> slices(nt);
  for (int k = 0; k < nt; ++k) {
    const double theta = grid.AxisValue(Axis::kTheta, k);
    Slice& slice = slices[k];
    slice.c = std::cos(theta);
    slice.s = std::sin(theta);
    const double inverse_theta = geometry::WrapAngle(-theta);
    slice.c2 = std::cos(inverse_theta);
    slice.s2 = std::sin(inverse_theta);
    slice.theta_inside =
        std::abs(geometry::WrapAngle(inverse_theta + at.theta_rad)) <= region.theta_rad;
  }
  const double ca = std::cos(at.theta_rad);
  const double sa = std::sin(at.theta_rad);
  double outside = 0.0;
  for (size_t n = 0; n < node.support.size(); ++n) {
    const int s = node.support[n];
    const int i = s % nx;
    const int j = (s / nx) % ny;
    const int k = s / (nx * ny);
    const double x = xs[i];
    const double y = ys[j];
    bool inside;
    if (object_.symmetric) {
      const double dx = at.x_m - x;
      const double dy = at.y_m - y;
      inside =
          std::abs(ca * dx + sa * dy) <= region.x_m && std::abs(-sa * dx + ca * dy) <= region.y_m;
    } else {
      const Slice& slice = slices[k];
      const double ix = -(slice.c * x + slice.s * y);
      const double iy = slice.s * x - slice.c * y;
      const double ex = ix + slice.c2 * at.x_m - slice.s2 * at.y_m;
      const double ey = iy + slice.s2 * at.x_m + slice.c2 * at.y_m;
      inside = std::abs(ex) <= region.x_m && std::abs(ey) <= region.y_m && slice.theta_inside;
    }
    if (!inside) outside += node.p[n];
  }
  return std::clamp(node.excluded + (1.0 - node.excluded) * outside, 0.0, 1.0);
}

std::array<double, 3> LookaheadSearch::NodeVariance(const Node& node) const {
  // ToBelief(node).Variance() without the dense belief: the Belief constructor's
  // normalization (the sum in index order, then times its inverse) and the marginals' sums in
  // index order, over the cells with mass only. The zeros between them change no sum, so the
  // variances are the same bit for bit.
  double sum = 0.0;
  for (double q : node.p) sum += q;
  const double inverse = 1.0 / sum;
  const PoseGrid& grid = node.grid;
  const int nx = grid.count(Axis::kX);
  const int ny = grid.count(Axis::kY);
  belief::Marginals marginals = {std::vector<double>(nx, 0.0), std::vector<double>(ny, 0.0),
                                 std::vector<double>(grid.count(Axis::kTheta), 0.0)};
  for (size_t n = 0; n < node.support.size(); ++n) {
    const int s = node.support[n];
    const double q = node.p[n] * inverse;
    marginals[0][s % nx] += q;
    marginals[1][(s / nx) % ny] += q;
    marginals[2][s / (nx * ny)] += q;
  }
  return belief::VarianceOfMarginals(grid, marginals);
}

double LookaheadSearch::Leaf(const Node& node) const {
  if (objective_.leaf == LeafValue::kRisk) return NodeRisk(node);
  double entropy = 0.0;
  for (double q : node.p) {
    if (q > 0.0) entropy -= q * std::log(q);
  }
  return entropy;
}

double LookaheadSearch::U(const Node& posterior, int wrt, int n, Stats* stats,
                          std::optional<double> risk) const {
  // ρ0 of the posterior, once: the termination branch and a risk leaf are the same number.
  if (!risk.has_value() && (wrt == goal_ || (n == 1 && objective_.leaf == LeafValue::kRisk))) {
    risk = NodeRisk(posterior);
  }
  if (wrt == goal_ && *risk < objective_.risk_threshold) return *risk;
  const double next =
      n == 1 && objective_.leaf == LeafValue::kRisk ? *risk : Value(posterior, n - 1, stats);
  return next + object_.wrts[wrt].cost;
}

double LookaheadSearch::ActionValue(const Node& node, const NodeContext& context, int wrt, int n,
                                    Stats* stats) const {
  const std::vector<double> probabilities = Probabilities(node, context, wrt);
  const CompiledWrt& compiled = *compiled_wrts_[wrt];
  std::vector<double> kept(probabilities.size(), 0.0);
  double kept_mass = 0.0;
  for (size_t c = 0; c < probabilities.size(); ++c) {
    if (compiled.clusters[c].stats.kept) {
      kept[c] = probabilities[c];
      kept_mass += probabilities[c];
    }
  }
  if (kept_mass < config_.min_kept_mass || kept_mass <= 0.0) return U(node, wrt, n, stats);
  const std::vector<int> chosen =
      SelectMostLikely(kept, config_.reduction.branch_mass, config_.reduction.max_branches);
  // Each branch's subtree on its own, on whichever of the threads is free (the root's
  // branches are few, and often one WRT's subtree is most of the work), then summed in
  // order: the same sum for any thread count.
  std::vector<double> values(chosen.size(), 0.0);
  std::vector<Stats> branch_stats(chosen.size());
  ParallelFor(context_, static_cast<int>(chosen.size()), config_.num_threads, 1,
              [&](int begin, int end, int /*worker*/) {
                for (int b = begin; b < end; ++b) {
                  values[b] = U(Update(node, context, wrt, chosen[b], &branch_stats[b]), wrt, n,
                                &branch_stats[b]);
                }
              });
  double value = 0.0;
  double mass = 0.0;
  for (size_t b = 0; b < chosen.size(); ++b) {
    value += kept[chosen[b]] * values[b];
    mass += kept[chosen[b]];
    stats->Add(branch_stats[b]);
  }
  return value / mass;
}

double LookaheadSearch::Value(const Node& node, int n, Stats* stats) const {
  if (n == 0) return Leaf(node);
  ++stats->nodes;
  const NodeContext context = Context(node);
  // The goal first, then by cost: a non-goal action is worth at least its cost (every V is
  // ≥ 0), so once some action is worth less it need not be searched. The minimum, and so
  // the result, is the same as searching every action.
  double best = kInfinity;
  for (int j : action_order_) {
    if (!context.feasible[j]) continue;
    if (j != goal_ && object_.wrts[j].cost >= best) continue;
    best = std::min(best, ActionValue(node, context, j, n, stats));
  }
  return best == kInfinity ? Leaf(node) : best;
}

// A root branch: an observation outcome of one WRT, with its probability and (once
// computed) its posterior.
struct LookaheadSearch::Branch {
  int wrt = 0;
  int cluster = -1;  // -1: the action is uninformative, the outcome is the root itself
  double probability = 0.0;
  int posterior = -1;  // index into Root::posteriors
};

// The search at the root: its node and what its actions share, each WRT's branches, the
// posteriors computed for root clustering, and what the search has found so far.
struct LookaheadSearch::Root {
  Node node;
  NodeContext context;
  std::vector<std::vector<Branch>> branches;  // per WRT, in the object's order
  std::vector<Node> posteriors;
  SearchResult result;
  Stats stats;
};

// The root, and for each feasible WRT its branches: its kept clusters with mass, or one
// uninformative branch (the root itself) when they carry less than min_kept_mass.
LookaheadSearch::Root LookaheadSearch::MakeRoot(const Belief& belief) const {
  Node node = MakeNode(belief);
  NodeContext context = Context(node);
  Root root{std::move(node), std::move(context), {}, {}, {}, {}};
  root.stats.nodes = 1;
  const int num_wrts = static_cast<int>(object_.wrts.size());
  root.branches.resize(num_wrts);
  for (int j = 0; j < num_wrts; ++j) {
    CandidateValue candidate;
    candidate.wrt = &object_.wrts[j];
    candidate.feasible = root.context.feasible[j];
    candidate.infeasible_reason = root.context.infeasible_reasons[j];
    root.result.candidates.push_back(candidate);
    if (!candidate.feasible) continue;
    const std::vector<double> probabilities = Probabilities(root.node, root.context, j);
    const CompiledWrt& compiled = *compiled_wrts_[j];
    for (size_t c = 0; c < probabilities.size(); ++c) {
      if (compiled.clusters[c].stats.kept && probabilities[c] > 0.0) {
        root.branches[j].push_back({j, static_cast<int>(c), probabilities[c], -1});
        root.result.candidates[j].kept_mass += probabilities[c];
      }
    }
    if (root.result.candidates[j].kept_mass < config_.min_kept_mass) {
      root.branches[j] = {{j, -1, 1.0, -1}};
    }
  }
  return root;
}

// The feasible WRTs in tiers of equal cost, the goal's first (action_order_).
std::vector<std::vector<int>> LookaheadSearch::CostTiers(const NodeContext& context) const {
  std::vector<std::vector<int>> tiers;
  for (int j : action_order_) {
    if (!context.feasible[j]) continue;
    const bool same_tier = !tiers.empty() && tiers.back().front() != goal_ &&
                           object_.wrts[tiers.back().front()].cost == object_.wrts[j].cost;
    if (same_tier || (!tiers.empty() && tiers.back().front() == goal_ &&
                      object_.wrts[j].cost == object_.wrts[goal_].cost)) {
      tiers.back().push_back(j);
    } else {
      tiers.push_back({j});
    }
  }
  return tiers;
}

// A non-goal candidate is worth at least its cost, so a tier that costs as much as the best
// value found so far cannot win (and is only bounded, unless exact values are asked for).
bool LookaheadSearch::CannotWin(const std::vector<int>& tier, const SearchResult& result) const {
  return !config_.exact_root_values && tier.front() != goal_ &&
         object_.wrts[tier.front()].cost >= result.best_value;
}

// Belief-dependent clustering: posteriors of the likeliest clusters of each WRT of the
// tier, computed in parallel, then grouped per WRT by the spread of their posteriors (each
// group one branch, with the group's mass and its likeliest member's cluster).
void LookaheadSearch::ClusterRootBranches(const std::vector<int>& tier, Root* root) const {
  std::vector<Branch*> to_update;
  for (int j : tier) {
    std::vector<Branch>& list = root->branches[j];
    if (list.empty() || list.front().cluster < 0) continue;
    std::stable_sort(list.begin(), list.end(), [](const Branch& x, const Branch& y) {
      return x.probability > y.probability;
    });
    double covered = 0.0;
    size_t keep = 0;
    while (keep < list.size() && keep < static_cast<size_t>(config_.reduction.max_root_clusters) &&
           covered <
               config_.reduction.root_clustering_mass * root->result.candidates[j].kept_mass) {
      covered += list[keep++].probability;
    }
    list.resize(keep);
    for (Branch& branch : list) to_update.push_back(&branch);
  }

  const size_t first = root->posteriors.size();
  root->posteriors.resize(first + to_update.size());
  std::vector<Stats> update_stats(to_update.size());
  ParallelFor(context_, static_cast<int>(to_update.size()), config_.num_threads, 1,
              [&](int begin, int end, int /*worker*/) {
                for (int t = begin; t < end; ++t) {
                  root->posteriors[first + t] = Update(root->node, root->context, to_update[t]->wrt,
                                                       to_update[t]->cluster, &update_stats[t]);
                }
              });
  for (size_t t = 0; t < to_update.size(); ++t) {
    to_update[t]->posterior = static_cast<int>(first + t);
    root->stats.Add(update_stats[t]);
  }

  const PoseGrid& grid = root->node.grid;
  const std::array<double, 3> floor = {0.1 * grid.cell_size(Axis::kX),
                                       0.1 * grid.cell_size(Axis::kY),
                                       0.1 * grid.cell_size(Axis::kTheta)};
  for (int j : tier) {
    std::vector<Branch>& list = root->branches[j];
    if (list.empty() || list.front().cluster < 0) continue;
    std::vector<PosteriorSummary> summaries;
    for (const Branch& branch : list) {
      summaries.push_back({branch.probability, NodeVariance(root->posteriors[branch.posterior])});
    }
    const std::vector<int> group =
        GroupByPosteriorSpread(summaries, floor, config_.reduction.posterior_std_ratio);
    const int num_groups = *std::max_element(group.begin(), group.end()) + 1;
    std::vector<Branch> grouped(num_groups);
    std::vector<double> best(num_groups, -1.0);
    for (size_t b = 0; b < list.size(); ++b) {
      Branch& g = grouped[group[b]];
      if (list[b].probability > best[group[b]]) {
        best[group[b]] = list[b].probability;
        g.wrt = j;
        g.cluster = list[b].cluster;
        g.posterior = list[b].posterior;
      }
      g.probability += list[b].probability;
    }
    list = std::move(grouped);
  }
}

// Belief-dependent sub-sampling of each WRT's branches, then each chosen branch's U in
// parallel; each candidate's value is the probability-weighted mean over its branches.
void LookaheadSearch::ValueTier(const std::vector<int>& tier, Root* root) const {
  std::vector<Branch> tasks;
  for (int j : tier) {
    std::vector<double> probabilities;
    for (const Branch& branch : root->branches[j]) probabilities.push_back(branch.probability);
    for (int b :
         SelectMostLikely(probabilities, config_.root_branch_mass, config_.root_max_branches)) {
      tasks.push_back(root->branches[j][b]);
    }
  }
  const int depth = objective_.depth;
  std::vector<double> values(tasks.size(), 0.0);
  std::vector<double> risks(tasks.size(), 0.0);  // ρ0 of each branch's posterior
  std::vector<Stats> task_stats(tasks.size());
  ParallelFor(context_, static_cast<int>(tasks.size()), config_.num_threads, 1,
              [&](int begin, int end, int /*worker*/) {
                for (int t = begin; t < end; ++t) {
                  const Branch& branch = tasks[t];
                  std::optional<Node> updated;
                  const Node* posterior = &root->node;
                  if (branch.posterior >= 0) {
                    posterior = &root->posteriors[branch.posterior];
                  } else if (branch.cluster >= 0) {
                    updated = Update(root->node, root->context, branch.wrt, branch.cluster,
                                     &task_stats[t]);
                    posterior = &*updated;
                  }
                  // The one-step prediction the filter's ρ0 will be held to, whatever the
                  // leaves: the posterior's own aim, as planning::Risk measures it.
                  risks[t] = NodeRisk(*posterior);
                  values[t] = U(*posterior, branch.wrt, depth, &task_stats[t], risks[t]);
                }
              });

  std::vector<CandidateValue>& candidates = root->result.candidates;
  std::vector<double> weighted(object_.wrts.size(), 0.0);
  std::vector<double> weighted_risk(object_.wrts.size(), 0.0);
  for (size_t t = 0; t < tasks.size(); ++t) {
    const int j = tasks[t].wrt;
    weighted[j] += tasks[t].probability * values[t];
    weighted_risk[j] += tasks[t].probability * risks[t];
    candidates[j].branch_mass += tasks[t].probability;
    ++candidates[j].branches;
    candidates[j].predicted_branches.push_back({tasks[t].cluster, tasks[t].probability, risks[t]});
    root->stats.Add(task_stats[t]);
  }
  for (int j : tier) {
    CandidateValue& candidate = candidates[j];
    if (candidate.branches == 0) continue;
    candidate.value = weighted[j] / candidate.branch_mass;
    candidate.predicted_risk = std::clamp(weighted_risk[j] / candidate.branch_mass, 0.0, 1.0);
    for (BranchPrediction& branch : candidate.predicted_branches) {
      branch.probability /= candidate.branch_mass;
    }
    const std::vector<Branch>& branches = root->branches[j];
    if (branches.size() == 1 && branches.front().cluster < 0) candidate.branch_mass = 0.0;
  }
}

// The best candidate valued so far, ties to the object's order.
void LookaheadSearch::PickBest(SearchResult* result) const {
  for (size_t j = 0; j < result->candidates.size(); ++j) {
    const CandidateValue& candidate = result->candidates[j];
    if (!candidate.feasible || candidate.pruned || candidate.branches == 0) continue;
    if (candidate.value < result->best_value ||
        (candidate.value == result->best_value && result->best != nullptr &&
         static_cast<ptrdiff_t>(j) < result->best - object_.wrts.data())) {
      result->best_value = candidate.value;
      result->best = candidate.wrt;
      result->predicted_risk = candidate.predicted_risk;
    }
  }
}

SearchResult LookaheadSearch::Search(const Belief& belief) const {
  const auto start = std::chrono::steady_clock::now();
  Root root = MakeRoot(belief);
  const bool cluster_root =
      config_.root_clustering && objective_.depth >= config_.root_clustering_min_depth;
  for (const std::vector<int>& tier : CostTiers(root.context)) {
    if (CannotWin(tier, root.result)) {
      for (int j : tier) {
        root.result.candidates[j].pruned = true;
        root.result.candidates[j].value = object_.wrts[j].cost;
      }
      continue;
    }
    if (cluster_root) ClusterRootBranches(tier, &root);
    ValueTier(tier, &root);
    PickBest(&root.result);
  }
  SearchResult result = std::move(root.result);
  result.nodes_expanded = root.stats.nodes;
  result.belief_updates = root.stats.updates;
  result.elapsed_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

std::vector<double> LookaheadSearch::ClusterProbabilities(const Belief& belief,
                                                          const model::Wrt& wrt) const {
  const Node node = MakeNode(belief);
  const NodeContext context = Context(node);
  for (size_t j = 0; j < object_.wrts.size(); ++j) {
    if (&object_.wrts[j] == &wrt || object_.wrts[j].name == wrt.name) {
      return Probabilities(node, context, static_cast<int>(j));
    }
  }
  TACTEX_THROW("WRT '" << wrt.name << "' is not one of object '" << object_.name << "'s");
}

Belief LookaheadSearch::Posterior(const Belief& belief, const model::Wrt& wrt, int cluster) const {
  const Node node = MakeNode(belief);
  const NodeContext context = Context(node);
  for (size_t j = 0; j < object_.wrts.size(); ++j) {
    if (&object_.wrts[j] == &wrt || object_.wrts[j].name == wrt.name) {
      if (cluster < 0 || cluster >= static_cast<int>(compiled_wrts_[j]->clusters.size())) {
        TACTEX_THROW("WRT '" << wrt.name << "' has no cluster " << cluster);
      }
      Stats stats;
      return ToBelief(Update(node, context, static_cast<int>(j), cluster, &stats));
    }
  }
  TACTEX_THROW("WRT '" << wrt.name << "' is not one of object '" << object_.name << "'s");
}

double LookaheadSearch::Risk(const Belief& belief) const {
  Node node{belief.grid(), {}, {}, belief.MapIndex()};
  for (int s = 0; s < belief.num_cells(); ++s) {
    if (belief.probability(s) > 0.0) {
      node.support.push_back(s);
      node.p.push_back(belief.probability(s));
    }
  }
  return NodeRisk(node);
}

}  // namespace tactex::planning
