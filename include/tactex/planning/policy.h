#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tactex/belief/belief.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/object_model.h"

namespace tactex::planning {

/// The decision procedures of the paper's experiments (section V-A).
enum class Strategy { kOpenLoop, kRrgGoal, kRrgInfo, kRrgInfoEntropy };

/// "open-loop", "rrg-goal", "rrg-info", "rrg-info-entropy".
std::string_view StrategyName(Strategy strategy);
/// @throws tactex::Error listing the valid names.
Strategy ParseStrategy(std::string_view name);

/// A WRT's value in the search behind a decision (the RRG-Info strategies).
struct CandidateScore {
  std::string wrt;
  double value = 0.0;  ///< Expected cost to go; a lower bound when `pruned`.
  bool feasible = true;
  bool pruned = false;
};

/// What a policy decided for the current belief: execute `wrt` at `at` and update, or make
/// the final grasp (the goal WRT at `at`, then lift).
struct Decision {
  const model::Wrt* wrt = nullptr;
  geometry::TablePose at;
  bool final_grasp = false;
  std::string reason;  ///< Why, in a few words ("risk 0.04 < 0.10", "action limit").
  /// The search's values, in the object's WRT order; empty when no search was made.
  std::vector<CandidateScore> candidates;
  int nodes_expanded = 0;  ///< Belief nodes the search expanded (0 without a search).
};

/// When the episode must end, shared by every policy (the paper, section V): at most
/// `max_actions` actions, the last of which is the final grasp.
struct TerminationRule {
  double risk_threshold = 0.1;  ///< δ = 1 − target success.
  int max_actions = 10;
};

/// A decision procedure: given the belief after `actions_taken` actions (the last of which,
/// if any, was `last`), chooses the next action. Policies keep no state between calls.
class Policy {
 public:
  virtual ~Policy() = default;
  virtual Decision Decide(const belief::Belief& belief, int actions_taken,
                          const Decision* last) const = 0;
  virtual Strategy strategy() const = 0;
};

/// Open-loop: the goal WRT once, at the prior's MAP, as the final grasp.
class OpenLoopPolicy final : public Policy {
 public:
  explicit OpenLoopPolicy(const model::ObjectModel& object);
  Decision Decide(const belief::Belief& belief, int actions_taken,
                  const Decision* last) const override;
  Strategy strategy() const override { return Strategy::kOpenLoop; }

 private:
  const model::ObjectModel& object_;
};

/// RRG-Goal (the paper, section III-C.1): execute the goal WRT at the current MAP, update,
/// and repeat until ρ0(b) < δ; then make the final grasp at the MAP. When the MAP has not
/// moved since the last goal WRT, the final grasp is that same motion again (the paper does
/// not re-execute it; the simulator, which let go, must) and is not counted as a new action.
/// After max_actions − 1 actions the final grasp is made whatever the risk. A rotationally
/// symmetric object is aimed at θ = 0, its designed orientation, since the MAP's θ is
/// arbitrary there (and could turn the WRT out of the arm's reach).
class RrgGoalPolicy final : public Policy {
 public:
  RrgGoalPolicy(const model::ObjectModel& object, TerminationRule rule);
  Decision Decide(const belief::Belief& belief, int actions_taken,
                  const Decision* last) const override;
  Strategy strategy() const override { return Strategy::kRrgGoal; }

 private:
  const model::ObjectModel& object_;
  TerminationRule rule_;
};

}  // namespace tactex::planning
