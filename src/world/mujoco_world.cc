#include "tactex/world/mujoco_world.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "tactex/common/config_check.h"
#include "tactex/common/error.h"
#include "tactex/geometry/rigid_motion.h"
#include "tactex/model/motion_plan.h"
#include "world/scene.h"

namespace tactex::world {
namespace {

using estimation::ContactReading;
using estimation::Motion;
using estimation::MotionObservation;
using estimation::Observation;
using geometry::Interpolate;
using geometry::PerturbDirection;
using geometry::TablePose;
using model::HandConfiguration;
using model::SensorKind;

constexpr double kSettleSeconds = 0.3;
// How far the hand backs away along its last guarded move before it retracts.
constexpr double kRetreatM = 0.03;
constexpr double kToppleCos = 0.9397;  // cos 20°
// The wrist sensor's noise has a generator of its own, so that turning the sensor on or off
// leaves the fingertips' noise as it was.
constexpr uint64_t kWristNoiseStream = 0x5772697374465431ull;  // "WristFT1"

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) TACTEX_THROW(path.string() << ": cannot read the hand MJCF");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

int RequireId(const mjModel* model, mjtObj type, const std::string& name) {
  const int id = mj_name2id(model, type, name.c_str());
  if (id < 0) TACTEX_THROW("hand MJCF: the scene needs an element named '" << name << "'");
  return id;
}

// MuJoCo's warnings (mjData::warning) that end a simulation, and what each means for it.
// mjWARN_VGEOMFULL (visual geoms) does not concern physics.
struct FatalWarning {
  int warning;
  const char* what;
};
constexpr FatalWarning kFatalWarnings[] = {
    {mjWARN_BADQACC, "a NaN or huge acceleration (qacc) at dof"},
    {mjWARN_BADQVEL, "a NaN or huge velocity (qvel) at dof"},
    {mjWARN_BADQPOS, "a NaN or huge position (qpos) at coordinate"},
    {mjWARN_BADCTRL, "a NaN or huge control at actuator"},
    {mjWARN_CONTACTFULL, "a full contact buffer (contacts dropped), with"},
    {mjWARN_CNSTRFULL, "a full constraint buffer (constraints dropped), with"},
    {mjWARN_INERTIA, "a singular inertia matrix at dof"},
};

// The object on the table at one moment: where it is and whether it fell over.
struct ObjectState {
  TablePose pose;
  bool toppled = false;
};

// A target of the arm's Cartesian servo: where the palm should be and how fast it moves.
struct ArmTarget {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
};

// The servo's turn from a to b, in radians, which times a move. It is the angle of Eigen's
// angle-axis of aᵀb, not geometry::RotationAngle (the acos of the trace, which the
// estimator and the geometric simulator use): the two differ in the last bits, and through
// the servo's velocities such a difference grows into visibly different physics (a
// fingertip normal 2° apart, a carried cup turned 4° less), so the servo keeps the formula
// its trajectories were recorded with.
double ServoTurnAngle(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

// The controller's view of the wrist sensor during one guarded move: each step's reading
// with noise, acted on `delay_s` later (MujocoWorldOptions::wrist).
class WristMonitor {
 public:
  WristMonitor(const WristSensorOptions& options, double timestep_s, std::mt19937_64* rng)
      : options_(options),
        delay_steps_(static_cast<size_t>(std::lround(options.delay_s / timestep_s))),
        rng_(rng) {}

  // Takes this step's true reading; whether the reading `delay_s` old passes the threshold.
  bool Feels(const Eigen::Vector3d& force_n) {
    if (!options_.enabled) return false;
    std::normal_distribution<double> noise(0.0, options_.force_noise_n);
    const Eigen::Vector3d read =
        force_n + Eigen::Vector3d(noise(*rng_), noise(*rng_), noise(*rng_));
    pending_.push_back(read.norm());
    if (pending_.size() <= delay_steps_) return false;
    const double acted_on = pending_.front();
    pending_.pop_front();
    return acted_on > options_.force_threshold_n;
  }

 private:
  const WristSensorOptions& options_;
  size_t delay_steps_;
  std::mt19937_64* rng_;
  std::deque<double> pending_;  // readings not yet acted on, oldest first
};

}  // namespace

class MujocoWorld::Impl {
 public:
  Impl(const model::ObjectModel& object, const model::HandModel& hand, const TablePose& pose,
       uint64_t seed, const MujocoWorldOptions& options)
      : object_(object),
        hand_(hand),
        options_(options),
        rng_(seed),
        wrist_rng_(seed ^ kWristNoiseStream) {
    action_ = "the scene settling with the object at " + pose.ToString();
    const std::string xml = BuildSceneXml(ReadFile(hand.mjcf_path()), object, pose, options);
    model_ = CompileXmlWithExplicitPairs(xml, "scene for object '" + object.name + "'");
    model_->opt.timestep = options.timestep_s;
    // No sensor stage: the pads' touch is read when a guard asks (PadTouch), and the hand
    // MJCF's force and torque sensors, which nothing reads, would make MuJoCo compute every
    // body's constraint forces each step (mj_rnePostConstraint).
    model_->opt.disableflags |= mjDSBL_SENSOR;
    // Elliptic friction cones: with the default pyramid, a fingertip pinch on a flat face
    // (one contact point that jumps between pad corners) slips under loads it should hold.
    model_->opt.cone = mjCONE_ELLIPTIC;
    data_.reset(mj_makeData(model_.get()));
    stepper_ = std::make_unique<SceneStepper>(model_.get());
    FindElements();
    SetServoDamping();
    ResetHandToStart();
    HoldArm(kSettleSeconds);
  }

  TablePose ObjectPose() const {
    return TablePose::FromIsometry(BodyPose(object_body_));
  }

  bool ObjectToppled() const {
    return data_->xmat[9 * object_body_ + 8] < kToppleCos;
  }

  double ObjectHeight() const { return data_->xipos[3 * object_body_ + 2]; }

  double sim_time() const { return data_->time; }
  int unsensed_steps() const { return unsensed_steps_; }
  /// The last Run's phases; absent when its action was infeasible.
  const std::optional<ActionPhases>& phases() const { return phases_; }

  // Runs one action: guarded move, closing, then (for a grasp) squeeze and lift, or (for a
  // re-orientation) carry and turn; then open and retract. Returns the observation. For a
  // grasp and lift, `held` receives the object's pose and tilt once the hand has squeezed
  // it, before the lift, and `lifted` whether it rose with the hand at the lift's top.
  Observation Run(const model::Wrt& wrt, const TablePose& at, bool grasp_and_lift, bool* lifted,
                  ObjectState* held) {
    if (!diverged_.empty()) throw SimulationDiverged(diverged_);
    action_ = "WRT '" + wrt.name + "' at " + at.ToString();
    action_start_s_ = data_->time;
    const std::vector<Eigen::Isometry3d> waypoints = wrt.Instantiate(at);
    phases_.reset();
    if (auto reason = model::InfeasibleReason(wrt, at, waypoints, options_.workspace)) {
      return estimation::InfeasibleObservation(*reason);
    }
    Observation observation = estimation::LabelledObservation();
    unsensed_steps_ = 0;
    phases_ = ActionPhases{};
    ResetHandToStart();
    spread_target_ = wrt.spread_rad;
    flex_target_.fill(wrt.preshape_flex_rad);
    // Let the fingers take their preshape at the start pose, far from the object.
    HoldArm(0.4);

    GuardedArmMove(waypoints, &observation.motions[0]);
    if (wrt.close_fingers) {
      CloseFingers(&observation);
    } else {
      KeepFingers(&observation);
    }
    phases_->fingers = ObjectPose();

    if (grasp_and_lift || wrt.kind == model::WrtKind::kReorient) {
      const double height_before = ObjectHeight();
      Squeeze();
      if (wrt.kind == model::WrtKind::kReorient && !grasp_and_lift) {
        CarryAndTurn(wrt, at);
      } else {
        if (held != nullptr) *held = {ObjectPose(), ObjectToppled()};
        Lift(options_.lift_height_m);
        if (lifted != nullptr) {
          *lifted = ObjectHeight() - height_before >= options_.lifted_threshold_m;
        }
      }
    }
    OpenAndRetract();
    return observation;
  }

 private:
  void FindElements() {
    const mjModel* m = model_.get();
    const int hand_joint = RequireId(m, mjOBJ_JOINT, kHandJoint);
    hand_qpos_ = m->jnt_qposadr[hand_joint];
    hand_dof_ = m->jnt_dofadr[hand_joint];
    hand_body_ = m->jnt_bodyid[hand_joint];
    palm_body_ = RequireId(m, mjOBJ_BODY, "palm");
    RequireId(m, mjOBJ_JOINT, kObjectJoint);
    object_body_ = RequireId(m, mjOBJ_BODY, kObjectBody);
    spread_act_ = RequireId(m, mjOBJ_ACTUATOR, "spread_act");
    for (int f = 0; f < model::kNumFingers; ++f) {
      const std::string prefix = "f" + std::to_string(f + 1);
      flex_act_[f] = RequireId(m, mjOBJ_ACTUATOR, prefix + "_flex_act");
      flex_qpos_[f] = m->jnt_qposadr[RequireId(m, mjOBJ_JOINT, prefix + "_flex")];
      distal_qpos_[f] = m->jnt_qposadr[RequireId(m, mjOBJ_JOINT, prefix + "_distal")];
    }
    spread_qpos_ = m->jnt_qposadr[RequireId(m, mjOBJ_JOINT, "f1_spread")];
    if (options_.wrist.enabled) wrist_site_ = RequireId(m, mjOBJ_SITE, kWristSite);

    // Each of the hand model's sensors, found in the compiled scene.
    for (const model::SensorInfo& info : hand_.sensors()) {
      SimSensor sensor;
      sensor.site = RequireId(m, mjOBJ_SITE, info.name);
      if (info.kind == SensorKind::kPad) {
        const int id = RequireId(m, mjOBJ_SENSOR, info.name);
        if (m->sensor_type[id] != mjSENS_TOUCH || m->sensor_objid[id] != sensor.site) {
          TACTEX_THROW("hand MJCF: sensor '" << info.name << "' must be a touch sensor on site '"
                                             << info.name << "'");
        }
        sensor.body = m->site_bodyid[sensor.site];
        sensor.cutoff = m->sensor_cutoff[id];
      } else {
        sensor.tip_geom = RequireId(m, mjOBJ_GEOM, "f" + std::to_string(info.finger + 1) +
                                                       "_tip_geom");
      }
      sensors_.push_back(sensor);
    }
    hand_dofs_.clear();
    for (int dof = 0; dof < m->nv; ++dof) {
      if (m->body_rootid[m->dof_bodyid[dof]] == hand_body_) hand_dofs_.push_back(dof);
    }
  }

  // The servo's damping, as damping of the hand's free joint (linear on its three
  // translations, rotational on its three rotations; the joint's origin is the palm's), which
  // MuJoCo's Euler integrator integrates implicitly, as it does the fingers' joint damping:
  // no step can take more momentum from the hand than it has, whatever the damping and the
  // hand's inertia. Applied once per step instead (through xfrc_applied), the damping rang:
  // with the fingers spread 180°, in a row, the palm's apparent inertia (fingers free on
  // their joints) falls to 1.1e-3 kg m², the 0.55 N m s/rad × 2 ms of one step, and the hand
  // turned ±1.5° at 38 Hz, sweeping the fingertips sideways at up to 0.5 m/s, in every
  // sweep (docs/objects.md, "Pushes by WRT").
  void SetServoDamping() {
    const mjtNum* palm_pos = model_->body_pos + 3 * palm_body_;
    const mjtNum* palm_quat = model_->body_quat + 4 * palm_body_;
    if (model_->body_parentid[palm_body_] != hand_body_ || palm_pos[0] != 0 || palm_pos[1] != 0 ||
        palm_pos[2] != 0 || palm_quat[0] != 1) {
      TACTEX_THROW(
          "hand MJCF: body 'palm' must be a child of the free joint's body at its origin "
          "(pos 0 0 0, no rotation): the servo damps the free joint as the palm's motion");
    }
    for (int i = 0; i < 3; ++i) {
      model_->dof_damping[hand_dof_ + i] = options_.arm_damping_nspm;
      model_->dof_damping[hand_dof_ + 3 + i] = options_.arm_rot_damping_nmsprad;
    }
  }

  Eigen::Isometry3d BodyPose(int body) const {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = Eigen::Map<const Eigen::Vector3d>(data_->xpos + 3 * body);
    pose.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(
        data_->xmat + 9 * body);
    return pose;
  }

  bool IsHandGeom(int geom) const {
    return model_->body_rootid[model_->geom_bodyid[geom]] == hand_body_;
  }

  HandConfiguration MeasuredConfiguration() const {
    HandConfiguration config;
    config.hand_in_world = BodyPose(palm_body_);
    config.spread_rad = data_->qpos[spread_qpos_];
    for (int f = 0; f < model::kNumFingers; ++f) config.flex_rad[f] = data_->qpos[flex_qpos_[f]];
    return config;
  }

  void SetHandPose(const Eigen::Isometry3d& palm_in_world) {
    // The free joint moves hand_base; the palm sits at a fixed offset in it.
    const Eigen::Isometry3d base_in_palm = BodyPose(palm_body_).inverse() * BodyPose(hand_body_);
    const Eigen::Isometry3d base = palm_in_world * base_in_palm;
    const Eigen::Quaterniond q(base.linear());
    double* qpos = data_->qpos + hand_qpos_;
    qpos[0] = base.translation().x();
    qpos[1] = base.translation().y();
    qpos[2] = base.translation().z();
    qpos[3] = q.w();
    qpos[4] = q.x();
    qpos[5] = q.y();
    qpos[6] = q.z();
    for (int i = 0; i < 6; ++i) data_->qvel[hand_dof_ + i] = 0.0;
  }

  void ResetHandToStart() {
    stepper_->Forward(data_.get());
    SetHandPose(model::StartPose(options_.motion));
    // Open fingers, the distal joints already on their coupling.
    for (int f = 0; f < model::kNumFingers; ++f) {
      data_->qpos[flex_qpos_[f]] = 0.0;
      data_->qpos[distal_qpos_[f]] = hand_.DistalAngle(0.0);
    }
    for (int dof : hand_dofs_) data_->qvel[dof] = 0.0;
    spread_target_ = data_->qpos[spread_qpos_];
    flex_target_.fill(0.0);
    stepper_->Forward(data_.get());
    arm_target_ = ArmTarget{};
    arm_target_.pose = BodyPose(palm_body_);
  }

  // One physics step with the arm servoing toward arm_target_ and the fingers toward their
  // targets, the hand's own weight compensated as a real arm controller does. The servo is
  // stiffness toward the target plus damping toward the target's velocity: the stiffness and
  // the damping's feed-forward (damping × the target's velocity) act here, force-limited,
  // and the damping of the hand's own velocity is the free joint's (SetServoDamping).
  void Step() {
    const Eigen::Isometry3d palm = BodyPose(palm_body_);
    Eigen::Vector3d force =
        options_.arm_stiffness_npm * (arm_target_.pose.translation() - palm.translation()) +
        options_.arm_damping_nspm * arm_target_.linear_velocity;
    if (force.norm() > options_.arm_max_force_n) force *= options_.arm_max_force_n / force.norm();
    const Eigen::AngleAxisd error(arm_target_.pose.linear() * palm.linear().transpose());
    Eigen::Vector3d torque = options_.arm_rot_stiffness_nmprad * error.angle() * error.axis() +
                             options_.arm_rot_damping_nmsprad * arm_target_.angular_velocity;
    if (torque.norm() > options_.arm_max_torque_nm) {
      torque *= options_.arm_max_torque_nm / torque.norm();
    }
    // xfrc_applied acts at the body's centre of mass: move the servo's force from the palm
    // origin there.
    const Eigen::Vector3d com = Eigen::Map<const Eigen::Vector3d>(data_->xipos + 3 * palm_body_);
    torque += (palm.translation() - com).cross(force);
    mju_zero(data_->xfrc_applied + 6 * palm_body_, 6);
    for (int i = 0; i < 3; ++i) {
      data_->xfrc_applied[6 * palm_body_ + i] = force[i];
      data_->xfrc_applied[6 * palm_body_ + 3 + i] = torque[i];
    }
    for (int dof : hand_dofs_) data_->qfrc_applied[dof] = data_->qfrc_bias[dof];

    data_->ctrl[spread_act_] = spread_target_;
    for (int f = 0; f < model::kNumFingers; ++f) data_->ctrl[flex_act_[f]] = flex_target_[f];
    const double time_s = data_->time + model_->opt.timestep;  // A reset sets data_->time to 0.
    stepper_->Step(data_.get());
    CheckStillPhysics(time_s);
    CountUnsensedContact();
  }

  // Ends the action when MuJoCo warned (after a bad acceleration it has already reset the
  // state: the next steps would look normal) or a body left the scene.
  void CheckStillPhysics(double time_s) {
    for (const FatalWarning& fatal : kFatalWarnings) {
      const mjWarningStat& stat = data_->warning[fatal.warning];
      if (stat.number == 0) continue;
      std::string where = std::to_string(stat.lastinfo);
      if (fatal.warning == mjWARN_BADQACC || fatal.warning == mjWARN_BADQVEL ||
          fatal.warning == mjWARN_INERTIA) {
        where += DofName(stat.lastinfo);
      } else if (fatal.warning == mjWARN_CONTACTFULL || fatal.warning == mjWARN_CNSTRFULL) {
        where += " of them";
      }
      Diverge(time_s, std::string("MuJoCo reported ") + fatal.what + " " + where);
    }
    for (const auto& [body, name] : {std::pair{object_body_, "the object"},
                                     std::pair{palm_body_, "the hand's palm"}}) {
      const Eigen::Map<const Eigen::Vector3d> at(data_->xipos + 3 * body);
      if (!at.allFinite() || std::abs(at.x()) > MujocoWorld::kSceneHalfWidthM ||
          std::abs(at.y()) > MujocoWorld::kSceneHalfWidthM || at.z() < MujocoWorld::kSceneMinZM ||
          at.z() > MujocoWorld::kSceneMaxZM) {
        std::ostringstream position;
        position << std::fixed << std::setprecision(2) << at.x() << ", " << at.y() << ", "
                 << at.z();
        Diverge(time_s, std::string(name) + " left the scene: its centre reached (" + position.str() +
                ") m");
      }
    }
  }

  // " (joint NAME of body NAME)" for a degree of freedom.
  std::string DofName(int dof) const {
    if (dof < 0 || dof >= model_->nv) return "";
    const int joint = model_->dof_jntid[dof];
    const char* joint_name = mj_id2name(model_.get(), mjOBJ_JOINT, joint);
    const char* body_name = mj_id2name(model_.get(), mjOBJ_BODY, model_->dof_bodyid[dof]);
    return std::string(" (joint ") + (joint_name ? joint_name : "unnamed") + " of body " +
           (body_name ? body_name : "unnamed") + ")";
  }

  [[noreturn]] void Diverge(double time_s, const std::string& what) {
    std::ostringstream message;
    message.precision(3);
    message << "the simulation of " << action_ << " diverged " << time_s - action_start_s_
            << " s into it: " << what
            << "; its outcome cannot be trusted (is the object's mass or friction, or the hand "
               "MJCF's gains, gravity or timestep, physical?)";
    diverged_ = message.str();
    throw SimulationDiverged(diverged_);
  }

  void CountUnsensedContact() {
    bool touching = false;
    for (int i = 0; i < data_->ncon; ++i) {
      const mjContact& c = data_->contact[i];
      const bool hand1 = IsHandGeom(c.geom1);
      const bool hand2 = IsHandGeom(c.geom2);
      if (hand1 != hand2 && (model_->geom_bodyid[hand1 ? c.geom2 : c.geom1] == object_body_)) {
        touching = true;
        break;
      }
    }
    if (!touching) return;
    for (size_t s = 0; s < sensors_.size(); ++s) {
      if (Fires(s)) return;
    }
    ++unsensed_steps_;
  }

  void HoldArm(double seconds) {
    arm_target_.linear_velocity.setZero();
    arm_target_.angular_velocity.setZero();
    const int steps = static_cast<int>(std::ceil(seconds / options_.timestep_s));
    for (int i = 0; i < steps; ++i) Step();
  }

  // The normal force a tip geom feels from geoms outside the hand, and the force-weighted
  // contact location and normal (pointing from the touched surface into the tip).
  double TipContact(int tip_geom, Eigen::Vector3d* location, Eigen::Vector3d* normal) const {
    double total = 0.0;
    Eigen::Vector3d weighted_location = Eigen::Vector3d::Zero();
    Eigen::Vector3d weighted_normal = Eigen::Vector3d::Zero();
    for (int i = 0; i < data_->ncon; ++i) {
      const mjContact& c = data_->contact[i];
      if (c.geom1 != tip_geom && c.geom2 != tip_geom) continue;
      const int other = c.geom1 == tip_geom ? c.geom2 : c.geom1;
      if (IsHandGeom(other)) continue;
      double wrench[6];
      mj_contactForce(model_.get(), data_.get(), i, wrench);
      const double force = std::abs(wrench[0]);
      // The frame's first row points from geom1 to geom2.
      Eigen::Vector3d n(c.frame[0], c.frame[1], c.frame[2]);
      if (c.geom1 == tip_geom) n = -n;
      total += force;
      weighted_location += force * Eigen::Vector3d(c.pos[0], c.pos[1], c.pos[2]);
      weighted_normal += force * n;
    }
    if (total > 0.0 && location != nullptr) {
      *location = weighted_location / total;
      *normal = weighted_normal.normalized();
    }
    return total;
  }

  // What pad s's touch sensor reads: MuJoCo 2.2's mjSENS_TOUCH (mj_sensorAcc,
  // engine_sensor.c) with its own functions in its order, so equal bit for bit to the
  // sensordata MuJoCo's sensor stage would have left from the same forward pass: the normal
  // forces of the contacts on the pad's body whose force ray meets the pad's site.
  mjtNum PadTouch(size_t s) const {
    const SimSensor& pad = sensors_[s];
    mjtNum touch = 0;
    for (int i = 0; i < data_->ncon; ++i) {
      const mjContact& c = data_->contact[i];
      const int body1 = model_->geom_bodyid[c.geom1];
      const int body2 = model_->geom_bodyid[c.geom2];
      if (c.efc_address < 0 || (pad.body != body1 && pad.body != body2)) continue;
      mjtNum force[6];
      mj_contactForce(model_.get(), data_.get(), i, force);
      if (force[0] <= 0) continue;
      mjtNum ray[3];
      mju_scl3(ray, c.frame, force[0]);
      mju_normalize3(ray);
      if (pad.body == body2) mju_scl3(ray, ray, -1);
      if (mju_rayGeom(data_->site_xpos + 3 * pad.site, data_->site_xmat + 9 * pad.site,
                      model_->site_size + 3 * pad.site, c.pos, ray,
                      model_->site_type[pad.site]) >= 0) {
        touch += force[0];
      }
    }
    return pad.cutoff > 0 ? std::min(pad.cutoff, touch) : touch;
  }

  bool Fires(size_t s) const {
    const model::SensorInfo& info = hand_.sensors()[s];
    if (info.kind == SensorKind::kPad) return PadTouch(s) > options_.pad_threshold_n;
    return TipContact(sensors_[s].tip_geom, nullptr, nullptr) > options_.fingertip_threshold_n;
  }

  ContactReading Read(size_t s) {
    const model::SensorInfo& info = hand_.sensors()[s];
    ContactReading reading;
    reading.sensor = static_cast<int>(s);
    reading.kind = info.kind;
    const int site = sensors_[s].site;
    if (info.kind == SensorKind::kPad) {
      reading.location_world = Eigen::Map<const Eigen::Vector3d>(data_->site_xpos + 3 * site);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> rotation(
          data_->site_xmat + 9 * site);
      reading.normal_world = -rotation.col(2);
      reading.pad_axis_world = rotation.col(0);
      reading.normal_measured = false;
      return reading;
    }
    Eigen::Vector3d location = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
    TipContact(sensors_[s].tip_geom, &location, &normal);
    std::normal_distribution<double> noise(0.0, options_.fingertip_location_noise_m);
    reading.location_world = location + Eigen::Vector3d(noise(rng_), noise(rng_), noise(rng_));
    reading.normal_world = PerturbDirection(normal, options_.fingertip_normal_noise_rad, rng_);
    reading.normal_measured = true;
    return reading;
  }

  // Readings of every firing sensor that belongs to `finger` (-1: any sensor at all).
  std::vector<ContactReading> ReadFiring(int finger) {
    std::vector<ContactReading> readings;
    for (size_t s = 0; s < sensors_.size(); ++s) {
      if (finger >= 0 && hand_.sensors()[s].finger != finger) continue;
      if (Fires(s)) readings.push_back(Read(s));
    }
    return readings;
  }

  bool AnyFires(int finger) const {
    for (size_t s = 0; s < sensors_.size(); ++s) {
      if (finger >= 0 && hand_.sensors()[s].finger != finger) continue;
      if (Fires(s)) return true;
    }
    return false;
  }

  // Sets the servo's feed-forward velocities for a straight move a → b at `speed_mps` (or
  // slower, so that the palm turns at most arm_turn_speed_radps) and returns its steps.
  int StartServoSegment(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double speed_mps) {
    const double distance = (b.translation() - a.translation()).norm();
    const double duration = std::max(
        {distance / speed_mps, ServoTurnAngle(a, b) / options_.arm_turn_speed_radps, 1e-3});
    const Eigen::AngleAxisd turn(b.linear() * a.linear().transpose());
    arm_target_.linear_velocity = (b.translation() - a.translation()) / duration;
    arm_target_.angular_velocity = turn.angle() * turn.axis() / duration;
    return std::max(1, static_cast<int>(std::ceil(duration / options_.timestep_s)));
  }

  double SegmentSpeed(model::ArmSegment segment) const {
    switch (segment) {
      case model::ArmSegment::kTransit:
        return options_.transit_speed_mps;
      case model::ArmSegment::kDescent:
        return options_.descent_speed_mps;
      case model::ArmSegment::kWrt:
        break;
    }
    return options_.arm_speed_mps;
  }

  // The wrist sensor's true reading: the force that everything outside the hand (the object
  // and the table) exerts on the hand, in the sensor's frame (what a tared sensor reads once
  // the controller has removed the hand's weight and inertia). Zero when the hand has none.
  Eigen::Vector3d WristForce() const {
    if (wrist_site_ < 0) return Eigen::Vector3d::Zero();
    Eigen::Vector3d force = Eigen::Vector3d::Zero();
    for (int i = 0; i < data_->ncon; ++i) {
      const mjContact& c = data_->contact[i];
      const bool hand1 = IsHandGeom(c.geom1);
      if (hand1 == IsHandGeom(c.geom2)) continue;
      double wrench[6];
      mj_contactForce(model_.get(), data_.get(), i, wrench);
      // The contact frame (rows: the normal, from geom1 to geom2, then two tangents), and
      // the force geom1 exerts on geom2 in it.
      const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> frame(c.frame);
      const Eigen::Vector3d on_geom2 =
          frame.transpose() * Eigen::Vector3d(wrench[0], wrench[1], wrench[2]);
      force += hand1 ? -on_geom2 : on_geom2;
    }
    const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> site(
        data_->site_xmat + 9 * wrist_site_);
    return site.transpose() * force;
  }

  // Follows the action's arm path (model::PlanArmPath) from where the palm is, stopping at
  // the first sensed contact, or when the wrist sensor feels one (options_.wrist). The
  // transit belongs to the motion: it is swept too.
  void GuardedArmMove(const std::vector<Eigen::Isometry3d>& waypoints, MotionObservation* arm) {
    const model::ArmPath plan =
        model::PlanArmPath(BodyPose(palm_body_), waypoints, options_.motion);
    const std::vector<Eigen::Isometry3d>& path = plan.poses;

    arm->swept_path.push_back(MeasuredConfiguration());
    Eigen::Isometry3d last_sample = arm->swept_path.back().hand_in_world;
    WristMonitor wrist(options_.wrist, options_.timestep_s, &wrist_rng_);
    bool stopped = false;
    for (size_t seg = 0; seg + 1 < path.size() && !stopped; ++seg) {
      const Eigen::Isometry3d& a = path[seg];
      const Eigen::Isometry3d& b = path[seg + 1];
      const int steps = StartServoSegment(a, b, SegmentSpeed(plan.segments[seg]));
      if ((b.translation() - a.translation()).norm() > 1e-9) {
        travel_in_hand_ = a.linear().transpose() * (b.translation() - a.translation()).normalized();
      }
      for (int i = 1; i <= steps; ++i) {
        arm_target_.pose = Interpolate(a, b, static_cast<double>(i) / steps);
        Step();
        const HandConfiguration now = MeasuredConfiguration();
        if (model::ArmSampleDue(last_sample, now.hand_in_world, options_.motion)) {
          arm->swept_path.push_back(now);
          last_sample = now.hand_in_world;
        }
        if (AnyFires(-1)) {
          arm->contacts = ReadFiring(-1);
          arm->path_after_contact.push_back(now);
          stopped = true;
          break;
        }
        if (wrist.Feels(WristForce())) {
          arm->felt = true;
          arm->path_after_contact.push_back(now);
          stopped = true;
          break;
        }
      }
    }
    phases_->approach = ObjectPose();
    // Hold where the arm is (it stopped, or the trajectory ended).
    arm_target_.pose = BodyPose(palm_body_);
    HoldArm(0.05);
    phases_->stop = ObjectPose();
    arm->stop = MeasuredConfiguration();
    arm->swept_path.push_back(arm->stop);
    if (stopped) arm->path_after_contact.push_back(arm->stop);
  }

  // Closes each finger until its own sensors fire, it is fully closed, or it stalls.
  void CloseFingers(Observation* observation) {
    std::array<bool, model::kNumFingers> active{};
    std::array<double, model::kNumFingers> last_progress_flex{};
    std::array<double, model::kNumFingers> last_progress_time{};
    std::array<double, model::kNumFingers> last_sample{};
    for (int f = 0; f < model::kNumFingers; ++f) {
      MotionObservation& motion = observation->motions[f + 1];
      motion.swept_path.push_back(MeasuredConfiguration());
      // A finger already touching (its contact is the arm's reading) does not move.
      active[f] = !AnyFires(f);
      last_progress_flex[f] = data_->qpos[flex_qpos_[f]];
      last_progress_time[f] = data_->time;
      last_sample[f] = last_progress_flex[f];
    }
    const double max_flex = hand_.max_flex_rad();
    const double step_flex = options_.finger_speed_radps * options_.timestep_s;
    const double timeout = data_->time + 2.0 * max_flex / options_.finger_speed_radps + 1.0;
    while (std::any_of(active.begin(), active.end(), [](bool a) { return a; }) &&
           data_->time < timeout) {
      for (int f = 0; f < model::kNumFingers; ++f) {
        if (active[f]) flex_target_[f] = std::min(max_flex, flex_target_[f] + step_flex);
      }
      Step();
      for (int f = 0; f < model::kNumFingers; ++f) {
        if (!active[f]) continue;
        MotionObservation& motion = observation->motions[f + 1];
        const double flex = data_->qpos[flex_qpos_[f]];
        if (model::FingerSampleDue(last_sample[f], flex, options_.motion)) {
          motion.swept_path.push_back(MeasuredConfiguration());
          last_sample[f] = flex;
        }
        if (flex > last_progress_flex[f] + 0.005) {
          last_progress_flex[f] = flex;
          last_progress_time[f] = data_->time;
        }
        const bool fired = AnyFires(f);
        const bool closed = flex >= max_flex - 0.02;
        const bool stalled = data_->time - last_progress_time[f] > 0.3;
        if (fired || closed || stalled) {
          if (fired) {
            motion.contacts = ReadFiring(f);
            motion.path_after_contact.push_back(MeasuredConfiguration());
          }
          flex_target_[f] = flex;
          active[f] = false;
        }
      }
    }
    for (int f = 0; f < model::kNumFingers; ++f) {
      MotionObservation& motion = observation->motions[f + 1];
      motion.stop = MeasuredConfiguration();
      motion.swept_path.push_back(motion.stop);
      if (!motion.path_after_contact.empty()) motion.path_after_contact.push_back(motion.stop);
    }
  }

  // Records each finger's motion as staying where the arm stopped (a WRT that keeps its
  // preshape: Wrt::close_fingers).
  void KeepFingers(Observation* observation) const {
    for (int f = 0; f < model::kNumFingers; ++f) {
      MotionObservation& motion = observation->motions[f + 1];
      motion.stop = MeasuredConfiguration();
      motion.swept_path = {motion.stop, motion.stop};
    }
  }

  // Drives every finger to full flexion; the torque-limited actuators squeeze what they hold.
  void Squeeze() {
    flex_target_.fill(hand_.max_flex_rad());
    HoldArm(0.5);
  }

  void MoveArmTo(const Eigen::Isometry3d& goal, double speed_mps) {
    const Eigen::Isometry3d start = arm_target_.pose;
    const int steps = StartServoSegment(start, goal, speed_mps);
    for (int i = 1; i <= steps; ++i) {
      arm_target_.pose = Interpolate(start, goal, static_cast<double>(i) / steps);
      Step();
    }
    arm_target_.pose = goal;
    arm_target_.linear_velocity.setZero();
    arm_target_.angular_velocity.setZero();
  }

  void Lift(double height_m) {
    Eigen::Isometry3d up = arm_target_.pose;
    up.translation().z() += height_m;
    MoveArmTo(up, 0.1);
    HoldArm(0.5);
  }

  // Re-orientation: lift, turn about the vertical through the centre of mass at `at`, lower.
  void CarryAndTurn(const model::Wrt& wrt, const TablePose& at) {
    Lift(wrt.reorient_lift_m);
    const Eigen::Vector3d com = at.ToIsometry() * object_.center_of_mass;
    // Turn in small steps so the palm sweeps the arc rather than its chord.
    const int pieces = std::max(1, static_cast<int>(std::ceil(std::abs(wrt.reorient_rad) / 0.1)));
    const Eigen::Isometry3d held = arm_target_.pose;
    for (int k = 1; k <= pieces; ++k) {
      Eigen::Isometry3d partial = Eigen::Isometry3d::Identity();
      partial.translation() = Eigen::Vector3d(com.x(), com.y(), 0.0);
      partial.rotate(Eigen::AngleAxisd(wrt.reorient_rad * k / pieces, Eigen::Vector3d::UnitZ()));
      partial.translate(-Eigen::Vector3d(com.x(), com.y(), 0.0));
      MoveArmTo(partial * held, options_.arm_speed_mps);
    }
    Eigen::Isometry3d down = arm_target_.pose;
    down.translation().z() -= wrt.reorient_lift_m;
    MoveArmTo(down, 0.05);
    HoldArm(0.2);
  }

  void OpenAndRetract() {
    flex_target_.fill(0.0);
    HoldArm(0.6);
    // First back away the way the guarded move came (its last direction, turned with the
    // hand): a sweep's pads rest against the object's side, and backing out along the
    // approach (up) alone dragged it along (docs/objects.md, "Pushes by WRT").
    Eigen::Isometry3d away = arm_target_.pose;
    away.translation() -= kRetreatM * (away.linear() * travel_in_hand_);
    MoveArmTo(away, 0.1);
    // Then out along the approach by more than a finger's length (16 cm), so a finger under
    // an overhang does not lift the object on the way up.
    Eigen::Isometry3d back = arm_target_.pose;
    back.translation() -= 0.18 * back.linear().col(2);
    MoveArmTo(back, 0.2);
    Eigen::Isometry3d up = arm_target_.pose;
    up.translation().z() = std::max(up.translation().z(), options_.motion.transit_height_m);
    MoveArmTo(up, 0.3);
    ResetHandToStart();
    HoldArm(kSettleSeconds);
  }

  struct SimSensor {
    int site = -1;
    int body = -1;        // pads: the site's body, whose contacts the touch sensor reads
    mjtNum cutoff = 0;    // pads: the touch sensor's cutoff (none when 0)
    int tip_geom = -1;    // fingertips
  };

  const model::ObjectModel& object_;
  const model::HandModel& hand_;
  MujocoWorldOptions options_;
  std::mt19937_64 rng_;
  std::mt19937_64 wrist_rng_;
  // The guarded move's last direction of travel, in the hand's frame (its approach, +z, until
  // a move says otherwise): where OpenAndRetract backs away first.
  Eigen::Vector3d travel_in_hand_ = Eigen::Vector3d::UnitZ();
  int wrist_site_ = -1;  // the wrist sensor's site, when options_.wrist.enabled
  MjModelPtr model_;
  MjDataPtr data_;
  std::unique_ptr<SceneStepper> stepper_;  // steps model_, whose pair list it owns
  int hand_qpos_ = -1, hand_dof_ = -1, hand_body_ = -1, palm_body_ = -1;
  int object_body_ = -1;
  int spread_act_ = -1, spread_qpos_ = -1;
  std::array<int, model::kNumFingers> flex_act_{}, flex_qpos_{}, distal_qpos_{};
  std::vector<SimSensor> sensors_;
  std::vector<int> hand_dofs_;
  ArmTarget arm_target_;
  double spread_target_ = 0.0;
  std::array<double, model::kNumFingers> flex_target_{};
  int unsensed_steps_ = 0;
  std::optional<ActionPhases> phases_;
  std::string action_;           // What is being simulated, for a divergence's message.
  double action_start_s_ = 0.0;  // Simulated time at its start.
  std::string diverged_;         // Why the simulation diverged; empty while it has not.
};

bool WristSensorOptions::IsValid(std::string* error) const {
  return CheckPositive(force_threshold_n, "force_threshold_n", error) &&
         CheckNonNegative(force_noise_n, "force_noise_n", error) &&
         CheckNonNegative(delay_s, "delay_s", error);
}

bool MujocoWorldOptions::IsValid(std::string* error) const {
  return CheckPositive(timestep_s, "timestep_s", error) &&
         CheckPositive(arm_speed_mps, "arm_speed_mps", error) &&
         CheckPositive(transit_speed_mps, "transit_speed_mps", error) &&
         CheckPositive(descent_speed_mps, "descent_speed_mps", error) &&
         CheckPositive(arm_turn_speed_radps, "arm_turn_speed_radps", error) &&
         CheckPositive(finger_speed_radps, "finger_speed_radps", error) &&
         CheckNested(motion, "motion", error) &&
         CheckPositive(pad_threshold_n, "pad_threshold_n", error) &&
         CheckPositive(fingertip_threshold_n, "fingertip_threshold_n", error) &&
         CheckNonNegative(fingertip_location_noise_m, "fingertip_location_noise_m", error) &&
         CheckNonNegative(fingertip_normal_noise_rad, "fingertip_normal_noise_rad", error) &&
         CheckNested(wrist, "wrist", error) &&
         CheckPositive(lift_height_m, "lift_height_m", error) &&
         CheckPositive(lifted_threshold_m, "lifted_threshold_m", error) &&
         Require(lifted_threshold_m < lift_height_m, "lifted_threshold_m",
                 "below lift_height_m", lifted_threshold_m, error) &&
         CheckPositive(arm_stiffness_npm, "arm_stiffness_npm", error) &&
         CheckNonNegative(arm_damping_nspm, "arm_damping_nspm", error) &&
         CheckPositive(arm_max_force_n, "arm_max_force_n", error) &&
         CheckPositive(arm_rot_stiffness_nmprad, "arm_rot_stiffness_nmprad", error) &&
         CheckNonNegative(arm_rot_damping_nmsprad, "arm_rot_damping_nmsprad", error) &&
         CheckPositive(arm_max_torque_nm, "arm_max_torque_nm", error) &&
         CheckNested(workspace, "workspace", error) &&
         CheckPositive(object_friction_scale, "object_friction_scale", error) &&
         CheckPositive(object_mass_scale, "object_mass_scale", error) &&
         CheckPositive(table_friction_scale, "table_friction_scale", error);
}

MujocoWorld::MujocoWorld(const model::ObjectModel& object, const model::HandModel& hand,
                         const TablePose& true_pose, uint64_t seed,
                         const MujocoWorldOptions& options)
    : options_(options) {
  ThrowIfInvalid(options, "MujocoWorldOptions");
  if (!true_pose.IsFinite()) TACTEX_THROW("true pose must be finite, got " << true_pose.ToString());
  impl_ = std::make_unique<Impl>(object, hand, true_pose, seed, options);
}

MujocoWorld::~MujocoWorld() = default;

TablePose MujocoWorld::TruePose() const { return impl_->ObjectPose(); }

Observation MujocoWorld::Execute(const model::Wrt& wrt, const TablePose& at) {
  if (!at.IsFinite()) TACTEX_THROW("WRT parameterization must be finite, got " << at.ToString());
  const double t0 = impl_->sim_time();
  last_truth_ = ActionTruth{};
  last_truth_.object_before = impl_->ObjectPose();
  Observation observation = impl_->Run(wrt, at, /*grasp_and_lift=*/false, nullptr, nullptr);
  last_truth_.object_after = impl_->ObjectPose();
  last_truth_.object_toppled = impl_->ObjectToppled();
  last_truth_.unsensed_contacts = impl_->unsensed_steps();
  last_truth_.phases = impl_->phases();
  last_truth_.sim_seconds = impl_->sim_time() - t0;
  return observation;
}

GraspOutcome MujocoWorld::GraspAndLift(const model::Wrt& wrt, const TablePose& at) {
  if (!at.IsFinite()) TACTEX_THROW("WRT parameterization must be finite, got " << at.ToString());
  const double t0 = impl_->sim_time();
  last_truth_ = ActionTruth{};
  last_truth_.object_before = impl_->ObjectPose();
  GraspOutcome outcome;
  bool lifted = false;
  // An infeasible grasp never reaches the lift: the object stays where it is.
  ObjectState held{impl_->ObjectPose(), impl_->ObjectToppled()};
  outcome.observation = impl_->Run(wrt, at, /*grasp_and_lift=*/true, &lifted, &held);
  outcome.lifted = outcome.observation.feasible && lifted;
  last_truth_.object_after = held.pose;
  last_truth_.object_toppled = held.toppled;
  last_truth_.unsensed_contacts = impl_->unsensed_steps();
  last_truth_.phases = impl_->phases();
  last_truth_.sim_seconds = impl_->sim_time() - t0;
  return outcome;
}

}  // namespace tactex::world
