#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tactex/model/hand_model.h"

namespace tactex::estimation {

/// The four motions of an action (the paper, section IV-A): the arm's guarded move and the
/// closing of each finger.
enum class Motion { kArm = 0, kFinger1 = 1, kFinger2 = 2, kFinger3 = 3 };
constexpr int kNumMotions = 4;
/// "arm", "finger1", "finger2", "finger3" (the JSON's names).
constexpr std::string_view MotionName(Motion motion) {
  constexpr std::string_view kNames[kNumMotions] = {"arm", "finger1", "finger2", "finger3"};
  return kNames[static_cast<int>(motion)];
}

/// One contact sensor's reading, in the world frame.
struct ContactReading {
  int sensor = -1;  ///< Index into model::HandModel::sensors().
  model::SensorKind kind = model::SensorKind::kPad;
  /// The contact location: measured for a fingertip, the pad's centre for a pad.
  Eigen::Vector3d location_world = Eigen::Vector3d::Zero();
  /// The touched surface's outward normal (pointing from the object toward the hand):
  /// measured for a fingertip; for a pad, the opposite of the pad's outward normal.
  Eigen::Vector3d normal_world = Eigen::Vector3d::UnitZ();
  /// Whether the sensor measures the normal (fingertips) or it is only the pad's (pads).
  bool normal_measured = false;
  /// For a pad, its site's x axis (unit): the pad's face spans ±half_size_m.x() along it and
  /// ±half_size_m.y() along −normal_world × pad_axis_world, from the hand's kinematics as
  /// location_world is. Zero for a fingertip.
  Eigen::Vector3d pad_axis_world = Eigen::Vector3d::Zero();
};

/// ⟨φ, c, ψ⟩ of one motion: where it stopped, what the sensors read, and the path the hand
/// believes it swept (from proprioception), as a sequence of configurations.
struct MotionObservation {
  Motion motion = Motion::kArm;
  model::HandConfiguration stop;
  std::vector<model::HandConfiguration> swept_path;
  /// The configurations proprioception recorded from the moment the motion's guard fired
  /// (its first sensed contact, or the wrist's) to `stop`: the hand's path after the first
  /// contact it noticed, which can push the object (the arm coasts and holds, a finger's
  /// position loop settles). What a real arm records: its trajectory and when the guard
  /// fired; never the object's motion. Empty when the guard never fired (a finger that
  /// closed fully or stalled, a guarded move that reached its end) or the world does not
  /// record it.
  std::vector<model::HandConfiguration> path_after_contact;
  std::vector<ContactReading> contacts;
  /// The arm only: its guarded move stopped because the wrist force/torque sensor felt a
  /// contact that no tactile sensor located (`contacts` is then empty). Some surface of the
  /// hand at `stop` touches the object; where is not known.
  bool felt = false;
};

/// What one action observed: the four motions. `feasible` is false when the WRT at that
/// parameterization leaves the robot's workspace; then nothing moved.
struct Observation {
  bool feasible = true;
  std::string infeasible_reason;
  std::array<MotionObservation, kNumMotions> motions;

  int num_contacts() const {
    int n = 0;
    for (const auto& m : motions) n += static_cast<int>(m.contacts.size());
    return n;
  }
  /// Whether the wrist felt the arm's stop (MotionObservation::felt).
  bool felt() const { return motions[static_cast<int>(Motion::kArm)].felt; }
};

/// An observation whose four motions are labelled (kArm, kFinger1, ...) and hold nothing
/// yet: what a world fills in as it executes an action.
inline Observation LabelledObservation() {
  Observation observation;
  for (int m = 0; m < kNumMotions; ++m) observation.motions[m].motion = static_cast<Motion>(m);
  return observation;
}

/// The observation of an action that did not run (nothing moved), and why.
inline Observation InfeasibleObservation(std::string reason) {
  Observation observation = LabelledObservation();
  observation.feasible = false;
  observation.infeasible_reason = std::move(reason);
  return observation;
}

}  // namespace tactex::estimation
