#pragma once

#include "tactex/belief/belief.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/object_model.h"

namespace tactex::planning {

/// Where every policy aims every WRT it executes, and where the lookahead search
/// parameterizes the WRTs it compares and measures ρ0: the MAP pose ŵ(b) = `map`, except
/// that a rotationally symmetric object's θ means nothing there, so it is aimed at its
/// designed orientation θ = 0 (which keeps its WRTs in the arm's reach and, with the prior
/// centred at θ = 0, on the cells of the compiled relative grid: RelativeGridFor).
geometry::TablePose Aim(const model::ObjectModel& object, const geometry::TablePose& map);
/// Aim(object, belief.Map()).
geometry::TablePose Aim(const model::ObjectModel& object, const belief::Belief& belief);

/// The risk of executing the goal WRT at `at`: the belief mass of the cells s whose
/// canonical pose is outside the goal set, i.e. for which
/// region.Contains(true_pose = s, at, symmetric) is false (the paper, section III-C.1,
/// with the 0-1 loss). A symmetric object ignores θ (model::GoalRegion).
double RiskAt(const belief::Belief& belief, const model::GoalRegion& region, bool symmetric,
              const geometry::TablePose& at);

/// ρ0(b): the risk of the goal WRT executed at Aim(object, belief) (the MAP pose ŵ(b), at
/// θ = 0 for a symmetric object), with the object's goal region and symmetry.
double Risk(const belief::Belief& belief, const model::ObjectModel& object);

}  // namespace tactex::planning
