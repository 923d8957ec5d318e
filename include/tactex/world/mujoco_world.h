#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "tactex/common/serialize.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/motion_plan.h"
#include "tactex/model/object_model.h"
#include "tactex/model/workspace.h"
#include "tactex/world/simulated_world.h"

namespace tactex::world {

/// The wrist force/torque sensor between the arm's flange and the hand (site wrist_ft_site of
/// data/hands/bh280.xml), as on a WAM with a BH8-280. It reads the contact force on the whole
/// hand, sensed surfaces or not, as a tared sensor whose controller removes the hand's own
/// weight and inertia reads it; the reading carries Gaussian noise and reaches the controller
/// `delay_s` late. The guarded move stops when its magnitude passes the threshold
/// (docs/estimation.md, "Wrist sensing", gives the values' sources). Off, the hand is the
/// paper's: only its tactile sensors stop the arm.
struct WristSensorOptions {
  bool enabled = true;
  double force_threshold_n = 5.0;
  double force_noise_n = 0.1;  ///< σ of the noise on each axis of the force.
  double delay_s = 0.004;      ///< The controller acts on the reading this old.

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(TACTEX_NVP(enabled));
    a->Visit(TACTEX_NVP(force_threshold_n));
    a->Visit(TACTEX_NVP(force_noise_n));
    a->Visit(TACTEX_NVP(delay_s));
  }
  /// Whether the threshold is finite and > 0 and the noise and the delay finite and >= 0;
  /// otherwise false, with the first field that is not in `error`.
  bool IsValid(std::string* error) const;
};

/// How the simulated robot moves and how its sensors behave. Defaults are what the
/// experiments use; every number is in SI units.
struct MujocoWorldOptions {
  double timestep_s = 0.002;
  double arm_speed_mps = 0.10;         ///< Palm speed along the WRT's own waypoints.
  double transit_speed_mps = 0.30;     ///< Palm speed from the start to above the first waypoint.
  double descent_speed_mps = 0.20;     ///< Palm speed from there down to the first waypoint.
  double arm_turn_speed_radps = 0.8;   ///< Palm turning speed along a guarded move.
  double finger_speed_radps = 1.2;     ///< Flexion speed while closing.
  /// The start pose, transit and swept-path spacings: every world's (the geometric
  /// world's simulator has the same struct).
  model::MotionPlanOptions motion;
  double pad_threshold_n = 0.3;        ///< A pad fires above this normal force.
  double fingertip_threshold_n = 0.3;  ///< A fingertip fires above this contact force.
  /// Simulated sensor noise (the real sensor's, smaller than the estimator's model σ).
  double fingertip_location_noise_m = 0.002;
  double fingertip_normal_noise_rad = 0.17;  // ~10°
  WristSensorOptions wrist;
  double lift_height_m = 0.10;
  double lifted_threshold_m = 0.05;  ///< The object rose at least this much with the hand.
  /// The arm's Cartesian servo: stiffness, damping and the largest force and torque it
  /// exerts (a guarded move pushes an object it meets on an unsensed surface, but never
  /// crushes it). The stiffness and the damping's feed-forward (damping × the target's
  /// velocity) are force-limited; the damping of the hand's own velocity is damping of its
  /// free joint, which MuJoCo's Euler integrator integrates implicitly, so no damping rings
  /// the hand however small its inertia (applied once per step it did: ±0.7° at 170 Hz at
  /// 1.5 N m s/rad; ±1.5° at 38 Hz at 0.55 with the fingers spread 180°, docs/objects.md,
  /// "How a WRT runs"). The rotational damping is the critical damping of the rotational
  /// stiffness on the hand's smallest rotational inertia, 2·√(40 · 1.94e-3) ≈ 0.55.
  double arm_stiffness_npm = 3000.0;
  double arm_damping_nspm = 120.0;
  double arm_max_force_n = 60.0;
  double arm_rot_stiffness_nmprad = 40.0;
  double arm_rot_damping_nmsprad = 0.55;
  double arm_max_torque_nm = 6.0;
  model::Workspace workspace;
  /// The world's physics alone, for mismatch experiments (docs/experiments.md, "Physics
  /// mismatch"): the scene's object friction against the hand, its mass and its friction
  /// against the table are the object model's times these factors. The object model the
  /// estimator and the planner use is not changed.
  double object_friction_scale = 1.0;
  double object_mass_scale = 1.0;
  double table_friction_scale = 1.0;

  /// Every field, once: the planner's cache key, the config JSON and manifests visit them.
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(TACTEX_NVP(timestep_s));
    a->Visit(TACTEX_NVP(arm_speed_mps));
    a->Visit(TACTEX_NVP(transit_speed_mps));
    a->Visit(TACTEX_NVP(descent_speed_mps));
    a->Visit(TACTEX_NVP(arm_turn_speed_radps));
    a->Visit(TACTEX_NVP(finger_speed_radps));
    a->Visit(TACTEX_NVP(motion));
    a->Visit(TACTEX_NVP(pad_threshold_n));
    a->Visit(TACTEX_NVP(fingertip_threshold_n));
    a->Visit(TACTEX_NVP(fingertip_location_noise_m));
    a->Visit(TACTEX_NVP(fingertip_normal_noise_rad));
    a->Visit(TACTEX_NVP(wrist));
    a->Visit(TACTEX_NVP(lift_height_m));
    a->Visit(TACTEX_NVP(lifted_threshold_m));
    a->Visit(TACTEX_NVP(arm_stiffness_npm));
    a->Visit(TACTEX_NVP(arm_damping_nspm));
    a->Visit(TACTEX_NVP(arm_max_force_n));
    a->Visit(TACTEX_NVP(arm_rot_stiffness_nmprad));
    a->Visit(TACTEX_NVP(arm_rot_damping_nmsprad));
    a->Visit(TACTEX_NVP(arm_max_torque_nm));
    a->Visit(TACTEX_NVP(workspace));
    a->Visit(TACTEX_NVP(object_friction_scale));
    a->Visit(TACTEX_NVP(object_mass_scale));
    a->Visit(TACTEX_NVP(table_friction_scale));
  }
  /// Whether every time step, speed, threshold, gain, limit and scale is finite and > 0 (the
  /// noise and the servo's damping >= 0), the lift is higher than the rise that counts as
  /// lifted, and the motion and the workspace are valid; otherwise false, with the first field
  /// that is not, by its path, in `error`.
  bool IsValid(std::string* error) const;
};

/// The physics ground truth (docs/architecture.md, "Honest simulation"): a MuJoCo scene of table,
/// object (a free body colliding as its convex parts) and the Barrett hand driven by a
/// Cartesian servo. Contacts are decided by MuJoCo, the object moves when it is bumped,
/// readings carry noise from the seeded generator, and unsensed surfaces stay silent.
/// Not thread-safe; make one per thread.
class MujocoWorld final : public SimulatedWorld {
 public:
  /// @throws tactex::Error when the scene does not compile or the pose is not finite, and
  /// SimulationDiverged when the scene diverges while it settles.
  MujocoWorld(const model::ObjectModel& object, const model::HandModel& hand,
              const geometry::TablePose& true_pose, uint64_t seed,
              const MujocoWorldOptions& options = {});
  ~MujocoWorld() override;
  MujocoWorld(const MujocoWorld&) = delete;
  MujocoWorld& operator=(const MujocoWorld&) = delete;

  /// @throws SimulationDiverged when the simulation of the action diverges (MuJoCo's
  /// warnings, a body leaving the scene; see kSceneHalfWidthM), or diverged in an earlier
  /// action.
  estimation::Observation Execute(const model::Wrt& wrt, const geometry::TablePose& at) override;
  /// @throws SimulationDiverged as Execute.
  GraspOutcome GraspAndLift(const model::Wrt& wrt, const geometry::TablePose& at) override;

  /// The scene a simulation must stay in: a body (the object, or the hand's palm) whose
  /// centre leaves |x|, |y| <= kSceneHalfWidthM or kSceneMinZM <= z <= kSceneMaxZM has been
  /// flung or has fallen through the table, which no action of a hand moving at 0.3 m/s does
  /// to an object on a 1.2 m table within the arm's 0.95 m reach.
  static constexpr double kSceneHalfWidthM = 2.0;
  static constexpr double kSceneMinZM = -0.5;
  static constexpr double kSceneMaxZM = 2.0;

  geometry::TablePose TruePose() const override;
  const ActionTruth& last_truth() const override { return last_truth_; }
  const MujocoWorldOptions& options() const { return options_; }

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
  MujocoWorldOptions options_;
  ActionTruth last_truth_;
};

}  // namespace tactex::world
