#include "tactex/planning/risk.h"

#include <algorithm>

namespace tactex::planning {

double RiskAt(const belief::Belief& belief, const model::GoalRegion& region, bool symmetric,
              const geometry::TablePose& at) {
  const belief::PoseGrid& grid = belief.grid();
  double outside = 0.0;
  for (int s = 0; s < belief.num_cells(); ++s) {
    const double p = belief.probability(s);
    if (p <= 0.0) continue;
    if (!region.Contains(grid.CanonicalPose(s), at, symmetric)) outside += p;
  }
  return std::clamp(outside, 0.0, 1.0);
}

double Risk(const belief::Belief& belief, const model::ObjectModel& object) {
  return RiskAt(belief, object.goal_region, object.symmetric, belief.Map());
}

}  // namespace tactex::planning
