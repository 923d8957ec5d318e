#include "tactex/planning/policy.h"

#include <cstdio>

#include "tactex/common/error.h"
#include "tactex/planning/risk.h"

namespace tactex::planning {
namespace {

constexpr std::string_view kStrategyNames[] = {"open-loop", "rrg-goal", "rrg-info",
                                               "rrg-info-entropy"};

std::string RiskReason(double risk, double threshold) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "risk %.3f %s %.3f", risk,
                risk < threshold ? "<" : ">=", threshold);
  return buffer;
}

// Where to aim the goal WRT: the MAP pose, except that a rotationally symmetric object's
// θ means nothing, so the WRT is aimed at its designed orientation (θ = 0).
geometry::TablePose Aim(const model::ObjectModel& object, const belief::Belief& belief) {
  geometry::TablePose at = belief.Map();
  if (object.symmetric) at.theta_rad = 0.0;
  return at;
}

}  // namespace

std::string_view StrategyName(Strategy strategy) {
  return kStrategyNames[static_cast<int>(strategy)];
}

Strategy ParseStrategy(std::string_view name) {
  for (int i = 0; i < 4; ++i) {
    if (kStrategyNames[i] == name) return static_cast<Strategy>(i);
  }
  TACTEX_THROW("unknown strategy '" << name
                                    << "'; valid: open-loop, rrg-goal, rrg-info, rrg-info-entropy");
}

OpenLoopPolicy::OpenLoopPolicy(const model::ObjectModel& object) : object_(object) {}

Decision OpenLoopPolicy::Decide(const belief::Belief& belief, int /*actions_taken*/,
                                const Decision* /*last*/) const {
  return {.wrt = &object_.goal(),
          .at = Aim(object_, belief),
          .final_grasp = true,
          .reason = "open loop"};
}

RrgGoalPolicy::RrgGoalPolicy(const model::ObjectModel& object, TerminationRule rule)
    : object_(object), rule_(rule) {
  if (!(rule.risk_threshold > 0.0 && rule.risk_threshold < 1.0)) {
    TACTEX_THROW("risk threshold must be in (0, 1), got " << rule.risk_threshold);
  }
  if (rule.max_actions < 1) TACTEX_THROW("max actions must be >= 1, got " << rule.max_actions);
}

Decision RrgGoalPolicy::Decide(const belief::Belief& belief, int actions_taken,
                               const Decision* last) const {
  const model::Wrt& goal = object_.goal();
  const geometry::TablePose map = Aim(object_, belief);
  if (actions_taken >= rule_.max_actions - 1) {
    return {.wrt = &goal, .at = map, .final_grasp = true, .reason = "action limit"};
  }
  // Terminate only after a goal WRT has been executed (the paper, step 4).
  if (last != nullptr && last->wrt == &goal) {
    const double risk = RiskAt(belief, object_.goal_region, object_.symmetric, map);
    if (risk < rule_.risk_threshold)
      return {.wrt = &goal,
              .at = map,
              .final_grasp = true,
              .reason = RiskReason(risk, rule_.risk_threshold)};
    return {.wrt = &goal,
            .at = map,
            .final_grasp = false,
            .reason = RiskReason(risk, rule_.risk_threshold)};
  }
  return {.wrt = &goal, .at = map, .final_grasp = false, .reason = "first touch"};
}

}  // namespace tactex::planning
