#include "tactex/planning/risk.h"

#include <algorithm>

namespace tactex::planning {

geometry::TablePose Aim(const model::ObjectModel& object, const geometry::TablePose& map) {
  geometry::TablePose at = map;
  if (object.symmetric) at.theta_rad = 0.0;
  return at;
}

geometry::TablePose Aim(const model::ObjectModel& object, const belief::Belief& belief) {
  return Aim(object, belief.Map());
}

double RiskAt(const belief::Belief& belief, const model::GoalRegion& region, bool symmetric,
              const geometry::TablePose& at) {
  const belief::PoseGrid& grid = belief.grid();
  double outside = 0.0;
  for (int s = 0; s < belief.num_cells(); ++s) {
    const double p = belief.probability(s);
    if (p <= 0.0) continue;
    if (!region.Contains(grid.CanonicalPose(s), at, symmetric)) outside += p;
  }
  // What the belief leaves out (a fine lattice's share outside it) is counted as a miss.
  const double excluded = belief.excluded_mass();
  return std::clamp(excluded + (1.0 - excluded) * outside, 0.0, 1.0);
}

double Risk(const belief::Belief& belief, const model::ObjectModel& object) {
  return RiskAt(belief, object.goal_region, object.symmetric, Aim(object, belief));
}

}  // namespace tactex::planning
