#pragma once

#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace tactex::model {

/// The three fingers of the Barrett BH8-280. Fingers 1 and 2 spread, mirrored; finger 3
/// is fixed opposite them.
enum class Finger { kFinger1 = 0, kFinger2 = 1, kFinger3 = 2 };
constexpr int kNumFingers = 3;

/// What a sensor gives (the paper, section IV-A.1): a fingertip force/torque sensor gives a
/// contact location and a normal; a binary pad gives only that it was touched, read as the
/// pad's centre and its surface normal.
enum class SensorKind { kFingertip, kPad };

/// A configuration of the hand: where the palm is and how its joints are set.
/// The hand frame: origin at the centre of the palm's front face, +z the approach
/// direction (out of the palm, along the fingers at zero flexion), +y toward finger 3.
struct HandConfiguration {
  Eigen::Isometry3d hand_in_world = Eigen::Isometry3d::Identity();
  double spread_rad = 0.0;                  ///< Fingers 1 and 2, mirrored; 0..π.
  std::array<double, kNumFingers> flex_rad{};  ///< Proximal flexion; the distal joint follows.
};

/// A rigid part of the hand (palm, knuckle, medial or distal link, fingertip).
struct HandLink {
  std::string name;  ///< The MJCF body name, e.g. "f1_distal".
  int finger = -1;   ///< 0..2, or -1 for the palm.
};

/// The shape of a hand geom (MuJoCo's primitive types that a hand may use).
enum class GeomShape { kBox, kSphere, kCylinder, kCapsule };

/// A collision geom of the hand, as MuJoCo compiled it: the estimator samples its surface,
/// the viewer (`tactex view`) draws it.
struct HandGeom {
  std::string name;  ///< The MJCF geom name, e.g. "f1_distal_geom" ("" when unnamed).
  int link = 0;      ///< Index into HandModel::links().
  GeomShape shape = GeomShape::kBox;
  /// MuJoCo's geom_size, metres: a box's half extents; a sphere's radius; a cylinder's or
  /// capsule's radius and half length along the geom's z axis (the third value unused).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Isometry3d geom_in_link = Eigen::Isometry3d::Identity();
  std::array<float, 4> rgba{};  ///< MuJoCo's geom_rgba.
};

/// A point on a link's surface, in the link's frame, with the outward surface normal, and
/// the sensor that covers it (-1 where the surface carries no sensor).
struct SurfaceSample {
  int link = 0;
  Eigen::Vector3d point_in_link = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_in_link = Eigen::Vector3d::UnitZ();
  int sensor = -1;
};

/// A contact sensor of the hand.
struct SensorInfo {
  std::string name;  ///< The MJCF site name, e.g. "f1_tip_site", "palm_pad".
  SensorKind kind = SensorKind::kPad;
  int link = 0;     ///< Index into HandModel::links().
  int finger = -1;  ///< 0..2, or -1 for the palm.
  /// The sensor site in its link's frame; for a pad, +z is the pad's outward normal.
  Eigen::Isometry3d site_in_link = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half_size_m = Eigen::Vector3d::Zero();  ///< Half extents of a pad's site box.
  // The estimator's model of a reading's noise is estimation::ObservationModelConfig's.
};

/// The hand as the estimator and the simulator see it, read from its MJCF
/// (`data/hands/bh280.xml`) through MuJoCo. Forward kinematics is evaluated from the
/// model's body and joint parameters without MuJoCo state, so a const HandModel is safe to
/// share between threads.
///
/// The MJCF's names are an interface (the world drives them): the free joint hand_free on
/// body hand_base, which carries body "palm" (the hand frame) rigidly, with no joint between
/// them; the hand has no arm joints or arm actuators (the world moves it by a wrench on the
/// palm). Per finger i: bodies fi_knuckle, fi_medial, fi_distal, fi_tip; joints f1_spread,
/// f2_spread (coupled), fi_flex, fi_distal (coupled to fi_flex); position actuators
/// spread_act, fi_flex_act; pad sites *_pad with touch sensors of the same name; fingertip
/// sites fi_tip_site with force and torque sensors fi_tip_force, fi_tip_torque; fingertip
/// geoms fi_tip_geom.
class HandModel {
 public:
  /// Reads and compiles the MJCF.
  /// @throws tactex::Error when the file is missing, does not compile, lacks a name above, or
  /// hand_free is not a free joint carrying the palm.
  static HandModel Load(const std::filesystem::path& mjcf_path);

  /// The shipped Barrett hand of the source tree, `SourceDataDir()/hands/bh280.xml`.
  static HandModel LoadDefault();
  /// The Barrett hand of a data folder, `data_dir/hands/bh280.xml`. @throws as Load.
  static HandModel LoadFromDataDir(const std::filesystem::path& data_dir);

  const std::filesystem::path& mjcf_path() const { return mjcf_path_; }
  const std::vector<HandLink>& links() const { return links_; }
  const std::vector<SensorInfo>& sensors() const { return sensors_; }
  /// Every geom of the hand's links, in MuJoCo's geom order.
  const std::vector<HandGeom>& geoms() const { return geoms_; }
  /// Samples over every link's surface, about `sample_spacing_m()` apart.
  const std::vector<SurfaceSample>& surface_samples() const { return samples_; }
  double sample_spacing_m() const { return sample_spacing_m_; }

  /// link_in_world for every link, in the order of links().
  std::vector<Eigen::Isometry3d> LinkPoses(const HandConfiguration& config) const;

  /// The distal joint angle that the coupling gives for a proximal flexion.
  double DistalAngle(double flex_rad) const;

  /// Position of finger `finger`'s tip site in the world.
  Eigen::Vector3d FingertipPosition(const HandConfiguration& config, Finger finger) const;

  double max_flex_rad() const { return max_flex_rad_; }
  double max_spread_rad() const { return max_spread_rad_; }

  /// Index of the link or sensor of that name. @throws tactex::Error when there is none.
  int LinkIndex(const std::string& name) const;
  int SensorIndex(const std::string& name) const;

 private:
  /// The steps of Load (hand_model.cc), which fill the members below.
  class Loader;

  /// One body of the hand's tree below the palm, as MuJoCo compiled it.
  struct KinematicBody {
    int parent = -1;  ///< Index into bodies_, or -1 for the palm.
    Eigen::Isometry3d body_in_parent = Eigen::Isometry3d::Identity();
    /// -1 none; else which configuration value drives its hinge: 0 the spread, 1 + i the
    /// flexion of finger i.
    int joint_role = -1;
    /// The hinge angle is joint_offset_rad + joint_ratio * value (the MJCF's joint
    /// equalities, less the joint's qpos0).
    double joint_offset_rad = 0.0;
    double joint_ratio = 1.0;
    Eigen::Vector3d joint_axis_in_body = Eigen::Vector3d::UnitX();
    Eigen::Vector3d joint_pos_in_body = Eigen::Vector3d::Zero();
  };

  std::filesystem::path mjcf_path_;
  std::vector<HandLink> links_;
  std::vector<SensorInfo> sensors_;
  std::vector<HandGeom> geoms_;
  std::vector<SurfaceSample> samples_;
  std::vector<KinematicBody> bodies_;  ///< Parallel to links_; bodies_[0] is the palm.
  std::array<int, kNumFingers> tip_sensor_{};  ///< Index into sensors_ of each fingertip.
  double sample_spacing_m_ = 0.005;
  double max_flex_rad_ = 0.0;
  double max_spread_rad_ = 0.0;
  double distal_offset_rad_ = 0.0;
  double distal_ratio_ = 0.0;
};

}  // namespace tactex::model
