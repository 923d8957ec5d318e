#include "tactex/planning/lookahead.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>

#include "estimation/parallel_for.h"
#include "tactex/common/error.h"
#include "tactex/planning/nominal_observations.h"

namespace tactex::planning {

using belief::Axis;
using belief::Belief;
using belief::PoseGrid;
using geometry::TablePose;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// A belief as the search holds it: dense probabilities (normalized, 0 outside the support)
// and the cells that carry mass, increasing.
struct LookaheadSearch::Node {
  PoseGrid grid{{0.0, 0.0, 0.0}, {1, 1, 1}, {1.0, 1.0, 1.0}};
  std::vector<double> p;
  std::vector<int> support;
  int map = 0;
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

// Normalizes `weights` over `cells` (increasing), drops cells at or below `threshold` after
// normalizing, and fills the node's support and MAP. False when the weights sum to 0.
bool Finalize(std::vector<double> weights, const std::vector<int>& cells, double threshold,
              std::vector<double>* p, std::vector<int>* support, int* map) {
  double sum = 0.0;
  for (int s : cells) sum += weights[s];
  if (!(sum > 0.0)) return false;
  support->clear();
  double kept = 0.0;
  for (int s : cells) {
    const double q = weights[s] / sum;
    if (q > threshold) {
      support->push_back(s);
      kept += weights[s];
    } else {
      weights[s] = 0.0;
    }
  }
  if (support->empty()) {
    // Everything is tiny but not zero: keep the largest.
    int best = cells.front();
    for (int s : cells) {
      if (weights[s] > weights[best]) best = s;
    }
    support->push_back(best);
    kept = weights[best];
  }
  for (int s : *support) weights[s] /= kept;
  *map = support->front();
  for (int s : *support) {
    if (weights[s] > weights[*map]) *map = s;
  }
  *p = std::move(weights);
  return true;
}

}  // namespace

void ValidateLookaheadConfig(const LookaheadConfig& c) {
  if (c.depth < 1) TACTEX_THROW("LookaheadConfig: depth must be >= 1, got " << c.depth);
  if (!(c.risk_threshold > 0.0 && c.risk_threshold < 1.0)) {
    TACTEX_THROW("LookaheadConfig: risk_threshold must be in (0, 1), got " << c.risk_threshold);
  }
  if (c.root_clustering_min_depth < 1) {
    TACTEX_THROW("LookaheadConfig: root_clustering_min_depth must be >= 1, got "
                 << c.root_clustering_min_depth);
  }
  if (!(c.min_kept_mass >= 0.0 && c.min_kept_mass < 1.0)) {
    TACTEX_THROW("LookaheadConfig: min_kept_mass must be in [0, 1), got " << c.min_kept_mass);
  }
  if (!(c.support_threshold >= 0.0 && c.support_threshold < 1.0)) {
    TACTEX_THROW("LookaheadConfig: support_threshold must be in [0, 1), got "
                 << c.support_threshold);
  }
  if (c.num_threads < 1) {
    TACTEX_THROW("LookaheadConfig: num_threads must be >= 1, got " << c.num_threads);
  }
  ValidateReductionConfig(c.reduction);
}

LookaheadSearch::LookaheadSearch(const model::ObjectModel& object,
                                 const estimation::Filter& filter, const CompiledModel& compiled,
                                 LookaheadConfig config)
    : object_(object), filter_(filter), compiled_(compiled), config_(config) {
  ValidateLookaheadConfig(config_);
  if (object.wrts.empty()) TACTEX_THROW("object '" << object.name << "' has no WRTs");
  for (size_t j = 0; j < object.wrts.size(); ++j) {
    compiled_wrts_.push_back(&compiled.Find(object.wrts[j].name));
    if (&object.wrts[j] == &object.goal()) goal_ = static_cast<int>(j);
  }
  for (int k = 0; k < CompiledCluster::kRuledOut; ++k) {
    step_weight_.push_back(std::exp(-compiled.config.likelihood_step_nats * k));
  }
}

LookaheadSearch::Node LookaheadSearch::MakeNode(const Belief& belief) const {
  Node node{belief.grid(), {}, {}, 0};
  std::vector<int> cells;
  cells.reserve(belief.num_cells());
  for (int s = 0; s < belief.num_cells(); ++s) {
    if (belief.probability(s) > 0.0) cells.push_back(s);
  }
  std::vector<double> weights(belief.probabilities().begin(), belief.probabilities().end());
  TACTEX_CHECK(Finalize(std::move(weights), cells, config_.support_threshold, &node.p,
                        &node.support, &node.map));
  return node;
}

Belief LookaheadSearch::ToBelief(const Node& node) const { return Belief(node.grid, node.p); }

LookaheadSearch::NodeContext LookaheadSearch::Context(const Node& node) const {
  const TablePose at = node.grid.CanonicalPose(node.map);
  NodeContext context{at, RelativeIndexer(compiled_.relative_grid, node.grid, at), {}, {}, {}};
  context.relative.reserve(node.support.size());
  for (int s : node.support) context.relative.push_back(context.indexer(s));
  for (const model::Wrt& wrt : object_.wrts) {
    const std::vector<Eigen::Isometry3d> waypoints = wrt.Instantiate(at);
    const auto reason = config_.workspace.CheckPath(waypoints);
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
    probabilities[compiled.assignment[context.relative[i]]] += node.p[node.support[i]];
  }
  return probabilities;
}

LookaheadSearch::Node LookaheadSearch::Update(const Node& node, const NodeContext& context,
                                              int wrt, int cluster, Stats* stats) const {
  ++stats->updates;
  const model::Wrt& action = object_.wrts[wrt];
  const CompiledCluster& compiled = compiled_wrts_[wrt]->clusters.at(cluster);
  const estimation::Observation observation = ToObservation(compiled.representative, context.at);
  if (config_.update == BeliefUpdate::kFilter) {
    return MakeNode(filter_.Update(ToBelief(node), action, context.at, observation).belief);
  }
  if (compiled.log_likelihood_steps.empty()) {
    TACTEX_THROW("cluster " << cluster << " of WRT '" << action.name
                            << "' was pruned and has no likelihood table");
  }
  const bool reorient = action.kind == model::WrtKind::kReorient;
  const bool touched = !compiled.representative.contacts.empty();
  // Goal and information WRTs: the transition (when configured) comes first, as in the filter.
  std::optional<Node> moved;
  const Node* source = &node;
  if (!reorient && config_.transition && touched) {
    moved = MakeNode(
        filter_.transition_model().Apply(ToBelief(node), action, context.at, observation).belief);
    source = &*moved;
  }
  std::vector<double> weights(source->p.size(), 0.0);
  const std::vector<uint8_t>& table = compiled.log_likelihood_steps;
  for (size_t i = 0; i < source->support.size(); ++i) {
    const int s = source->support[i];
    const int r = source == &node ? context.relative[i] : context.indexer(s);
    const uint8_t step = table[r];
    if (step == CompiledCluster::kRuledOut) continue;
    weights[s] = source->p[s] * step_weight_[step];
  }
  Node posterior{source->grid, {}, {}, 0};
  if (!Finalize(std::move(weights), source->support, config_.support_threshold, &posterior.p,
                &posterior.support, &posterior.map)) {
    // No cell with mass explains the representative: it teaches nothing here.
    posterior = *source;
  }
  if (reorient && touched) {
    return MakeNode(filter_.transition_model()
                        .Apply(ToBelief(posterior), action, context.at, observation)
                        .belief);
  }
  return posterior;
}

double LookaheadSearch::NodeRisk(const Node& node) const {
  // planning::Risk's arithmetic (GoalRegion::Contains through TablePose::Inverse and
  // Compose), with the trigonometry hoisted per θ slice: equal to it bit for bit.
  const PoseGrid& grid = node.grid;
  const TablePose at = grid.CanonicalPose(node.map);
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
    slice.theta_inside = std::abs(geometry::WrapAngle(inverse_theta + at.theta_rad)) <= region.theta_rad;
  }
  const double ca = std::cos(at.theta_rad);
  const double sa = std::sin(at.theta_rad);
  double outside = 0.0;
  for (int s : node.support) {
    const int i = s % nx;
    const int j = (s / nx) % ny;
    const int k = s / (nx * ny);
    const double x = xs[i];
    const double y = ys[j];
    bool inside;
    if (object_.symmetric) {
      const double dx = at.x_m - x;
      const double dy = at.y_m - y;
      inside = std::abs(ca * dx + sa * dy) <= region.x_m && std::abs(-sa * dx + ca * dy) <= region.y_m;
    } else {
      const Slice& slice = slices[k];
      const double ix = -(slice.c * x + slice.s * y);
      const double iy = slice.s * x - slice.c * y;
      const double ex = ix + slice.c2 * at.x_m - slice.s2 * at.y_m;
      const double ey = iy + slice.s2 * at.x_m + slice.c2 * at.y_m;
      inside = std::abs(ex) <= region.x_m && std::abs(ey) <= region.y_m && slice.theta_inside;
    }
    if (!inside) outside += node.p[s];
  }
  return std::clamp(outside, 0.0, 1.0);
}

double LookaheadSearch::Leaf(const Node& node) const {
  if (config_.leaf == LeafValue::kRisk) return NodeRisk(node);
  double entropy = 0.0;
  for (int s : node.support) {
    const double q = node.p[s];
    if (q > 0.0) entropy -= q * std::log(q);
  }
  return entropy;
}

double LookaheadSearch::U(const Node& posterior, int wrt, int n, Stats* stats) const {
  if (wrt == goal_) {
    const double risk = NodeRisk(posterior);
    if (risk < config_.risk_threshold) return risk;
  }
  return Value(posterior, n - 1, stats) + object_.wrts[wrt].cost;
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
  double value = 0.0;
  double mass = 0.0;
  for (int c : chosen) {
    value += kept[c] * U(Update(node, context, wrt, c, stats), wrt, n, stats);
    mass += kept[c];
  }
  return value / mass;
}

double LookaheadSearch::Value(const Node& node, int n, Stats* stats) const {
  if (n == 0) return Leaf(node);
  ++stats->nodes;
  const NodeContext context = Context(node);
  double best = kInfinity;
  for (size_t j = 0; j < object_.wrts.size(); ++j) {
    if (!context.feasible[j]) continue;
    best = std::min(best, ActionValue(node, context, static_cast<int>(j), n, stats));
  }
  return best == kInfinity ? Leaf(node) : best;
}

SearchResult LookaheadSearch::Search(const Belief& belief) const {
  const auto start = std::chrono::steady_clock::now();
  const int depth = config_.depth;
  const int num_wrts = static_cast<int>(object_.wrts.size());
  const Node root = MakeNode(belief);
  const NodeContext context = Context(root);
  SearchResult result;
  Stats total;
  total.nodes = 1;

  // A root branch: an observation outcome of one WRT, with its probability and (once
  // computed) its posterior.
  struct Branch {
    int wrt = 0;
    int cluster = -1;  // -1: the action is uninformative, the outcome is the root itself
    double probability = 0.0;
    int posterior = -1;  // index into `posteriors`
  };
  std::vector<std::vector<Branch>> candidates(num_wrts);
  for (int j = 0; j < num_wrts; ++j) {
    CandidateValue candidate;
    candidate.wrt = &object_.wrts[j];
    candidate.feasible = context.feasible[j];
    candidate.infeasible_reason = context.infeasible_reasons[j];
    result.candidates.push_back(candidate);
    if (!candidate.feasible) continue;
    const std::vector<double> probabilities = Probabilities(root, context, j);
    const CompiledWrt& compiled = *compiled_wrts_[j];
    for (size_t c = 0; c < probabilities.size(); ++c) {
      if (compiled.clusters[c].stats.kept && probabilities[c] > 0.0) {
        candidates[j].push_back({j, static_cast<int>(c), probabilities[c], -1});
        result.candidates[j].kept_mass += probabilities[c];
      }
    }
    if (result.candidates[j].kept_mass < config_.min_kept_mass) candidates[j] = {{j, -1, 1.0, -1}};
  }

  // Belief-dependent clustering: posteriors of the likeliest clusters of every WRT, computed
  // in parallel, then grouped per WRT by the spread of their posteriors.
  std::vector<Node> posteriors;
  std::vector<Stats> task_stats;
  const bool cluster_root = config_.root_clustering && depth >= config_.root_clustering_min_depth;
  if (cluster_root) {
    std::vector<Branch*> to_update;
    for (int j = 0; j < num_wrts; ++j) {
      std::vector<Branch>& list = candidates[j];
      if (list.empty() || list.front().cluster < 0) continue;
      std::stable_sort(list.begin(), list.end(),
                       [](const Branch& a, const Branch& b) { return a.probability > b.probability; });
      double covered = 0.0;
      size_t keep = 0;
      while (keep < list.size() && keep < static_cast<size_t>(config_.reduction.max_root_clusters) &&
             covered < config_.reduction.root_clustering_mass * result.candidates[j].kept_mass) {
        covered += list[keep++].probability;
      }
      list.resize(keep);
      for (Branch& branch : list) to_update.push_back(&branch);
    }
    posteriors.resize(to_update.size());
    task_stats.assign(to_update.size(), Stats{});
    estimation::internal::ParallelFor(
        static_cast<int>(to_update.size()), config_.num_threads, 1,
        [&](int begin, int end, int /*worker*/) {
          for (int t = begin; t < end; ++t) {
            posteriors[t] = Update(root, context, to_update[t]->wrt, to_update[t]->cluster,
                                   &task_stats[t]);
          }
        });
    for (size_t t = 0; t < to_update.size(); ++t) {
      to_update[t]->posterior = static_cast<int>(t);
      total.Add(task_stats[t]);
    }
    const std::array<double, 3> floor = {0.1 * root.grid.cell_size(Axis::kX),
                                         0.1 * root.grid.cell_size(Axis::kY),
                                         0.1 * root.grid.cell_size(Axis::kTheta)};
    for (int j = 0; j < num_wrts; ++j) {
      std::vector<Branch>& list = candidates[j];
      if (list.empty() || list.front().cluster < 0) continue;
      std::vector<PosteriorSummary> summaries;
      for (const Branch& branch : list) {
        summaries.push_back({branch.probability, ToBelief(posteriors[branch.posterior]).Variance()});
      }
      const std::vector<int> group = GroupByPosteriorSpread(
          summaries, floor, config_.reduction.posterior_std_ratio);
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

  // Belief-dependent sub-sampling, then each chosen branch's U in parallel.
  std::vector<Branch> tasks;
  for (int j = 0; j < num_wrts; ++j) {
    std::vector<double> probabilities;
    for (const Branch& branch : candidates[j]) probabilities.push_back(branch.probability);
    for (int b : SelectMostLikely(probabilities, config_.reduction.branch_mass,
                                  config_.reduction.max_branches)) {
      tasks.push_back(candidates[j][b]);
    }
  }
  std::vector<double> values(tasks.size(), 0.0);
  task_stats.assign(tasks.size(), Stats{});
  estimation::internal::ParallelFor(
      static_cast<int>(tasks.size()), config_.num_threads, 1,
      [&](int begin, int end, int /*worker*/) {
        for (int t = begin; t < end; ++t) {
          const Branch& branch = tasks[t];
          if (branch.cluster < 0) {
            values[t] = U(root, branch.wrt, depth, &task_stats[t]);
          } else if (branch.posterior >= 0) {
            values[t] = U(posteriors[branch.posterior], branch.wrt, depth, &task_stats[t]);
          } else {
            values[t] = U(Update(root, context, branch.wrt, branch.cluster, &task_stats[t]),
                          branch.wrt, depth, &task_stats[t]);
          }
        }
      });
  std::vector<double> weighted(num_wrts, 0.0);
  for (size_t t = 0; t < tasks.size(); ++t) {
    const int j = tasks[t].wrt;
    weighted[j] += tasks[t].probability * values[t];
    result.candidates[j].branch_mass += tasks[t].probability;
    ++result.candidates[j].branches;
    total.Add(task_stats[t]);
  }
  for (int j = 0; j < num_wrts; ++j) {
    CandidateValue& candidate = result.candidates[j];
    if (!candidate.feasible || candidate.branches == 0) continue;
    candidate.value = weighted[j] / candidate.branch_mass;
    if (candidates[j].size() == 1 && candidates[j].front().cluster < 0) candidate.branch_mass = 0.0;
    if (candidate.value < result.best_value) {
      result.best_value = candidate.value;
      result.best = candidate.wrt;
    }
  }
  result.nodes_expanded = total.nodes;
  result.belief_updates = total.updates;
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
  Node node{belief.grid(), std::vector<double>(belief.probabilities().begin(),
                                               belief.probabilities().end()),
            {}, belief.MapIndex()};
  for (int s = 0; s < belief.num_cells(); ++s) {
    if (belief.probability(s) > 0.0) node.support.push_back(s);
  }
  return NodeRisk(node);
}

}  // namespace tactex::planning
