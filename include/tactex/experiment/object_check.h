#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tactex/experiment/episode.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"

namespace tactex::experiment {

/// What `tactex objects --check` looks for (docs/objects.md, "Checking an object"). An
/// object that loads is valid; these are the mistakes that load without a word and show
/// only in episodes.
enum class ObjectWarningKind {
  kClearance,  ///< A WRT's first waypoint is too close to the object.
  kTable,      ///< A waypoint puts the palm or the fingertips into the table.
  kReach,      ///< A WRT is out of the arm's reach at the prior's mean, or often near it.
  kCell,       ///< A goal tolerance is narrower than a cell of the prior's belief grid.
  kPushes,     ///< A WRT pushes the object in more than 5% of aims at prior-sized errors.
  kFootprint,  ///< The footprint's centre is far from the object frame's origin.
};
/// "clearance", "table", "reach", "cell", "pushes", "footprint".
std::string_view ObjectWarningKindName(ObjectWarningKind kind);

struct ObjectWarning {
  ObjectWarningKind kind = ObjectWarningKind::kClearance;
  std::string wrt;      ///< The WRT it concerns; empty for the goal region.
  std::string message;  ///< One line, with the numbers and what to do.
};

struct ObjectCheckOptions {
  /// The prior the reach, cell and push checks use (EpisodeConfig::uncertainty,
  /// prior_mean, belief, world); the library's defaults are the high prior.
  EpisodeConfig episode;
  /// True poses drawn from the prior for the reach check (no physics: cheap).
  int reach_draws = 500;
  /// Aims per WRT of the push survey in MuJoCo (experiment::SurveyPushes); 0 skips it.
  int push_aims = 0;
  uint64_t seed = 1;
};

/// The checks (clearance and table WRT by WRT, then reach, cell and pushes):
/// - clearance: at each WRT's first waypoint (at the object's own pose) the palm centre is
///   at least 0.10 m and the point the fingertips reach (0.159 m along the approach) at
///   least 0.05 m from the mesh (exact distances, geometry::DistancesToMesh);
/// - table: at every waypoint the palm centre is at least 0.05 m and that fingertip point
///   at least 0.01 m above the table;
/// - reach: every WRT runs at the prior's mean (model::InfeasibleReason), and the goal WRT
///   at 95% or more of `reach_draws` poses drawn from the prior unless the object has a
///   re-orientation;
/// - cell: each goal tolerance is at least the prior's belief cell along its axis;
/// - pushes: with push_aims > 0, each WRT pushes the object (more than 5 mm or 3°) in at
///   most 5% of its feasible aims;
/// - footprint: the middle of the box around the mesh's vertices within 1 cm of the table,
///   seen from above (docs/objects.md, "Frames and units"), is within 5 mm of the origin,
///   from which pose errors and goal regions are measured.
/// @throws tactex::Error for invalid options, or as SurveyPushes.
std::vector<ObjectWarning> CheckObject(const model::ObjectModel& object,
                                       const model::HandModel& hand,
                                       const ObjectCheckOptions& options);

}  // namespace tactex::experiment
