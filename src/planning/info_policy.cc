#include "tactex/planning/info_policy.h"

#include <cstdio>
#include <sstream>

#include "tactex/common/error.h"
#include "tactex/planning/risk.h"

namespace tactex::planning {
namespace {

void ValidateRule(const TerminationRule& rule) {
  if (!(rule.risk_threshold > 0.0 && rule.risk_threshold < 1.0)) {
    TACTEX_THROW("risk threshold must be in (0, 1), got " << rule.risk_threshold);
  }
  if (rule.max_actions < 1) TACTEX_THROW("max actions must be >= 1, got " << rule.max_actions);
}

LookaheadConfig WithRule(LookaheadConfig config, const TerminationRule& rule, int depth,
                         LeafValue leaf) {
  ValidateRule(rule);
  if (depth < 1) TACTEX_THROW("lookahead depth must be >= 1, got " << depth);
  config.depth = depth;
  config.leaf = leaf;
  config.risk_threshold = rule.risk_threshold;
  return config;
}

std::string RiskReason(double risk, double threshold) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "risk %.3f %s %.3f", risk,
                risk < threshold ? "<" : ">=", threshold);
  return buffer;
}

// The termination rule of RrgGoalPolicy, then the search.
Decision DecideByLookahead(const model::ObjectModel& object, const TerminationRule& rule,
                           const LookaheadSearch& search, const belief::Belief& belief,
                           int actions_taken, const Decision* last, SearchResult* report) {
  const model::Wrt& goal = object.goal();
  const geometry::TablePose map = belief.Map();
  if (actions_taken >= rule.max_actions - 1) {
    return {.wrt = &goal, .at = map, .final_grasp = true, .reason = "action limit"};
  }
  std::string prefix;
  // Terminate only right after a goal WRT (the paper, III-C.2 step 4).
  if (last != nullptr && last->wrt == &goal) {
    const double risk = Risk(belief, object);
    if (risk < rule.risk_threshold) {
      return {.wrt = &goal,
              .at = map,
              .final_grasp = true,
              .reason = RiskReason(risk, rule.risk_threshold)};
    }
    prefix = RiskReason(risk, rule.risk_threshold) + "; ";
  }
  SearchResult result = search.Search(belief);
  Decision decision{
      .wrt = &goal, .at = map, .reason = prefix + "no WRT is feasible at the MAP; goal WRT"};
  if (result.best != nullptr) {
    decision.wrt = result.best;
    decision.reason = prefix + DescribeSearch(result, search.config().depth);
  }
  for (const CandidateValue& candidate : result.candidates) {
    decision.candidates.push_back(
        {candidate.wrt->name, candidate.value, candidate.feasible, candidate.pruned});
  }
  decision.nodes_expanded = result.nodes_expanded;
  if (report != nullptr) *report = std::move(result);
  return decision;
}

}  // namespace

CompiledModelConfig CompiledModelConfigFor(const std::array<double, 3>& prior_sigma,
                                           const belief::BeliefConfig& belief,
                                           const estimation::FilterConfig& filter) {
  CompiledModelConfig config;
  config.prior_sigma = prior_sigma;
  config.belief = belief;
  config.observation = filter.observation;
  return config;
}

std::string DescribeSearch(const SearchResult& result, int depth) {
  std::ostringstream out;
  char number[32];
  out << "lookahead d=" << depth << ": ";
  if (result.best == nullptr) {
    out << "no feasible WRT";
  } else {
    std::snprintf(number, sizeof(number), "%.3f", result.best_value);
    out << result.best->name << " " << number;
    std::string others;
    for (const CandidateValue& candidate : result.candidates) {
      if (candidate.wrt == result.best) continue;
      others += others.empty() ? "" : ", ";
      if (!candidate.feasible) {
        others += candidate.wrt->name + " infeasible";
      } else if (candidate.pruned) {
        std::snprintf(number, sizeof(number), ">= %.3f", candidate.value);
        others += candidate.wrt->name + " " + number;
      } else {
        std::snprintf(number, sizeof(number), "%.3f", candidate.value);
        others += candidate.wrt->name + " " + number;
      }
    }
    if (!others.empty()) out << " (" << others << ")";
  }
  // No time here: the reason is part of a reproducible result, and the search's time is
  // reported in its own field (the episode step's select_ms).
  out << ", " << result.nodes_expanded << " nodes";
  return out.str();
}

RrgInfoPolicy::RrgInfoPolicy(const model::ObjectModel& object, const estimation::Filter& filter,
                             const CompiledModel& compiled, TerminationRule rule, int depth,
                             LookaheadConfig config)
    : object_(object),
      rule_(rule),
      search_(object, filter, compiled, WithRule(config, rule, depth, LeafValue::kRisk)) {}

Decision RrgInfoPolicy::Decide(const belief::Belief& belief, int actions_taken,
                               const Decision* last) const {
  return Decide(belief, actions_taken, last, nullptr);
}

Decision RrgInfoPolicy::Decide(const belief::Belief& belief, int actions_taken,
                               const Decision* last, SearchResult* report) const {
  return DecideByLookahead(object_, rule_, search_, belief, actions_taken, last, report);
}

RrgInfoEntropyPolicy::RrgInfoEntropyPolicy(const model::ObjectModel& object,
                                           const estimation::Filter& filter,
                                           const CompiledModel& compiled, TerminationRule rule,
                                           LookaheadConfig config)
    : object_(object),
      rule_(rule),
      search_(object, filter, compiled, WithRule(config, rule, 1, LeafValue::kEntropy)) {}

Decision RrgInfoEntropyPolicy::Decide(const belief::Belief& belief, int actions_taken,
                                      const Decision* last) const {
  return Decide(belief, actions_taken, last, nullptr);
}

Decision RrgInfoEntropyPolicy::Decide(const belief::Belief& belief, int actions_taken,
                                      const Decision* last, SearchResult* report) const {
  return DecideByLookahead(object_, rule_, search_, belief, actions_taken, last, report);
}

}  // namespace tactex::planning
