#pragma once

#include <array>
#include <string_view>

#include "tactex/belief/belief.h"
#include "tactex/common/serialize.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/object_model.h"

namespace tactex::planning {

/// Where the goal WRT is aimed when an episode ends or grasps: at the MAP (the paper), at
/// the pose that puts the most belief mass inside the goal region (GoalMassAim), or at the
/// belief's mean around its MAP (LocalMeanAim).
enum class AimRule { kMap, kGoalMass, kLocalMean };

}  // namespace tactex::planning

template <>
struct tactex::EnumNames<tactex::planning::AimRule> {
  static constexpr std::array<EnumEntry<planning::AimRule>, 3> kEntries = {{
      {planning::AimRule::kMap, "map"},
      {planning::AimRule::kGoalMass, "goal-mass"},
      {planning::AimRule::kLocalMean, "local-mean"},
  }};
};

namespace tactex::planning {

/// Where every policy aims every WRT it executes (TerminationRule::aim may aim the goal WRT
/// elsewhere), and where the lookahead search parameterizes the WRTs it compares and
/// measures ρ0: the MAP pose ŵ(b) = `map`, except
/// that a rotationally symmetric object's θ means nothing there, so it is aimed at its
/// designed orientation θ = 0 (which keeps its WRTs in the arm's reach and, with the prior
/// centred at θ = 0, on the cells of the compiled relative grid: RelativeGridFor).
geometry::TablePose Aim(const model::ObjectModel& object, const geometry::TablePose& map);
/// Aim(object, belief.Map()).
geometry::TablePose Aim(const model::ObjectModel& object, const belief::Belief& belief);

/// The risk of executing the goal WRT at `at`: the belief mass of the cells s whose
/// canonical pose is outside the goal set, i.e. for which
/// region.Contains(true_pose = s, at, symmetric) is false (the paper, section III-C.1,
/// with the 0-1 loss). A symmetric object ignores θ (model::GoalRegion). The belief's
/// excluded_mass e (a fine lattice's share of the whole outside it) counts as outside:
/// e + (1 − e) · the mass outside.
double RiskAt(const belief::Belief& belief, const model::GoalRegion& region, bool symmetric,
              const geometry::TablePose& at);

/// The aim, among the Aim of each of the `candidates` most probable cells of `belief`, that
/// puts the most mass inside the goal region (the least RiskAt; ties to the more probable
/// cell, so the MAP's Aim when it is as good). For a narrow, asymmetric region the MAP can sit
/// at the edge of its mass along the narrow axis; this aim centres the region on the mass.
geometry::TablePose GoalMassAim(const model::ObjectModel& object, const belief::Belief& belief,
                                int candidates = 32);
/// The probability-weighted mean pose of the MAP cell and its neighbours (the cells within
/// one cell of it along every axis, θ wrapping where the grid wraps), θ averaged as offsets
/// from the MAP's; then Aim (θ = 0 for a symmetric object). A cell's mass stands for the
/// poses inside it, and the likelihoods that set the masses of neighbouring cells vary
/// smoothly with the pose, so their mean falls between cell centres where the truth does:
/// an estimate finer than the cell, as a peak is located between the samples of a
/// sampled curve.
geometry::TablePose LocalMeanAim(const model::ObjectModel& object, const belief::Belief& belief);

/// "map", "goal-mass" or "local-mean" (the CLI's --aim, the Python module's aim=).
/// @throws tactex::Error for anything else, listing the valid names.
AimRule ParseAimRule(std::string_view text);

/// Aim(object, belief) for AimRule::kMap, GoalMassAim for kGoalMass, LocalMeanAim for
/// kLocalMean.
geometry::TablePose Aim(const model::ObjectModel& object, const belief::Belief& belief,
                        AimRule rule);

/// ρ0(b): the risk of the goal WRT executed at Aim(object, belief) (the MAP pose ŵ(b), at
/// θ = 0 for a symmetric object), with the object's goal region and symmetry.
double Risk(const belief::Belief& belief, const model::ObjectModel& object);

}  // namespace tactex::planning
