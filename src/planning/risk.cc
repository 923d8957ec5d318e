#include "tactex/planning/risk.h"

#include <algorithm>
#include <limits>
#include <optional>
#include <vector>

#include "tactex/common/error.h"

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

geometry::TablePose GoalMassAim(const model::ObjectModel& object, const belief::Belief& belief,
                                int candidates) {
  std::vector<int> cells = belief.Support();
  const auto more_probable = [&](int a, int b) {
    return belief.probability(a) > belief.probability(b) ||
           (belief.probability(a) == belief.probability(b) && a < b);
  };
  const int n = std::min(static_cast<int>(cells.size()), std::max(1, candidates));
  std::partial_sort(cells.begin(), cells.begin() + n, cells.end(), more_probable);
  geometry::TablePose best;
  double best_risk = std::numeric_limits<double>::infinity();
  for (int c = 0; c < n; ++c) {
    const geometry::TablePose at = Aim(object, belief.grid().CanonicalPose(cells[c]));
    const double risk = RiskAt(belief, object.goal_region, object.symmetric, at);
    if (risk < best_risk) {
      best_risk = risk;
      best = at;
    }
  }
  return best;
}

geometry::TablePose LocalMeanAim(const model::ObjectModel& object, const belief::Belief& belief) {
  const belief::PoseGrid& grid = belief.grid();
  const int map_index = belief.MapIndex();
  const geometry::TablePose map = grid.CanonicalPose(map_index);
  const belief::CellIndex centre = grid.Cell(map_index);
  const std::array<int, belief::kNumAxes>& counts = grid.counts();
  double mass = 0.0;
  double x = 0.0;
  double y = 0.0;
  double theta_offset = 0.0;
  for (int di = -1; di <= 1; ++di) {
    const int i = centre.i + di;
    if (i < 0 || i >= counts[0]) continue;
    for (int dj = -1; dj <= 1; ++dj) {
      const int j = centre.j + dj;
      if (j < 0 || j >= counts[1]) continue;
      for (int dk = -1; dk <= 1; ++dk) {
        int k = centre.k + dk;
        if (grid.theta_wraps()) {
          if (counts[2] < 3 && dk != 0) continue;  // A neighbour would be the centre again.
          k = (k + counts[2]) % counts[2];
        } else if (k < 0 || k >= counts[2]) {
          continue;
        }
        const int index = grid.Index({i, j, k});
        const double p = belief.probability(index);
        if (p <= 0.0) continue;
        const geometry::TablePose pose = grid.CanonicalPose(index);
        mass += p;
        x += p * pose.x_m;
        y += p * pose.y_m;
        theta_offset += p * geometry::WrapAngle(pose.theta_rad - map.theta_rad);
      }
    }
  }
  if (mass <= 0.0) return Aim(object, map);
  return Aim(object,
             {x / mass, y / mass, geometry::WrapAngle(map.theta_rad + theta_offset / mass)});
}

geometry::TablePose Aim(const model::ObjectModel& object, const belief::Belief& belief,
                        AimRule rule) {
  switch (rule) {
    case AimRule::kMap:
      return Aim(object, belief);
    case AimRule::kGoalMass:
      return GoalMassAim(object, belief);
    case AimRule::kLocalMean:
      return LocalMeanAim(object, belief);
  }
  return Aim(object, belief);
}

AimRule ParseAimRule(std::string_view text) {
  if (const std::optional<AimRule> rule = EnumFromName<AimRule>(text)) return *rule;
  TACTEX_THROW("unknown aim '" << text << "'; valid: map, goal-mass, local-mean");
}

double Risk(const belief::Belief& belief, const model::ObjectModel& object) {
  return RiskAt(belief, object.goal_region, object.symmetric, Aim(object, belief));
}

}  // namespace tactex::planning
