#pragma once

#include "tactex/belief/belief.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/object_model.h"

namespace tactex::planning {

/// The risk of executing the goal WRT at `at`: the belief mass of the cells s whose
/// canonical pose is outside the goal set, i.e. for which
/// region.Contains(true_pose = s, at, symmetric) is false (the paper, section III-C.1,
/// with the 0-1 loss). A symmetric object ignores θ (model::GoalRegion).
double RiskAt(const belief::Belief& belief, const model::GoalRegion& region, bool symmetric,
              const geometry::TablePose& at);

/// ρ0(b): the risk of the goal WRT executed at the MAP pose ŵ(b) = belief.Map(), with the
/// object's goal region and symmetry.
double Risk(const belief::Belief& belief, const model::ObjectModel& object);

}  // namespace tactex::planning
