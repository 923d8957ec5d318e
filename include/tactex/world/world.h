#pragma once

#include "tactex/estimation/observation.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/wrt.h"

namespace tactex::world {

/// The outcome of a final grasp and lift, as the robot itself can tell it. Whether the grasp
/// was in the goal region needs the truth, so experiment/ judges it (GroundTruth).
struct GraspOutcome {
  estimation::Observation observation;  ///< What the grasp itself observed.
  bool lifted = false;                  ///< The object came up with the hand.
};

/// Where actions are executed: a simulator, or one day a real robot. The estimator and the
/// planner see the world only through what these calls return (docs/architecture.md); nothing in
/// them reads a simulator's state. A simulator's truth is a separate interface (GroundTruth,
/// simulated_world.h) that only experiment/ holds.
class World {
 public:
  virtual ~World() = default;

  /// Executes τ(at): moves to the common start configuration, follows the WRT as a guarded
  /// move, closes the fingers, records the four motions, then opens and retracts.
  virtual estimation::Observation Execute(const model::Wrt& wrt,
                                          const geometry::TablePose& at) = 0;

  /// Executes the goal WRT at `at`, closes the hand firmly and lifts 10 cm.
  virtual GraspOutcome GraspAndLift(const model::Wrt& wrt, const geometry::TablePose& at) = 0;
};

}  // namespace tactex::world
