#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <string_view>

#include "tactex/common/serialize.h"

namespace tactex::geometry {

/// A pose of an object resting on the table: position (x, y) in metres in the world frame
/// and rotation theta about the world's +z axis, in radians. The table top is the world's
/// z = 0 plane, so the 3D pose is a translation (x, y, 0) and a rotation about z.
/// (The paper's state w ∈ W, section III-A.)
struct TablePose {
  double x_m = 0.0;
  double y_m = 0.0;
  double theta_rad = 0.0;

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(TACTEX_NVP(x_m));
    a->Visit(TACTEX_NVP(y_m));
    a->Visit(TACTEX_NVP(theta_rad));
  }

  /// The 3D pose object_in_world.
  Eigen::Isometry3d ToIsometry() const;

  /// Projects a 3D pose onto the table: x, y of its translation and the yaw of its x axis.
  static TablePose FromIsometry(const Eigen::Isometry3d& pose);

  /// This pose composed with `other` (this ∘ other), theta wrapped to (-π, π].
  TablePose Compose(const TablePose& other) const;

  /// The inverse pose, theta wrapped to (-π, π].
  TablePose Inverse() const;

  /// True when all three numbers are finite.
  bool IsFinite() const;

  /// "x=0.0200 m, y=-0.0100 m, theta=10.0 deg".
  std::string ToString() const;
};

/// Wraps an angle in radians to (-π, π].
double WrapAngle(double angle_rad);

/// Parses "A,B,C": three comma-separated finite numbers, as the command line writes a pose.
/// @throws tactex::Error naming `what` when the text is anything else.
std::array<double, 3> ParseThreeNumbers(std::string_view text, std::string_view what);

/// The largest |X| and |Y| (metres) and |THETA_DEG| (degrees) ParseTablePose accepts.
constexpr double kMaxTableCoordinateM = 100.0;
constexpr double kMaxTableThetaDeg = 360.0;

/// Parses "X,Y,THETA_DEG" (metres, metres, degrees), as on the command line.
/// @throws tactex::Error naming `what` when the text is not three finite numbers, or |X| or
/// |Y| is above kMaxTableCoordinateM or |THETA_DEG| above kMaxTableThetaDeg.
TablePose ParseTablePose(std::string_view text, std::string_view what);

constexpr double kPi = 3.14159265358979323846;
constexpr double DegToRad(double deg) { return deg * kPi / 180.0; }
constexpr double RadToDeg(double rad) { return rad * 180.0 / kPi; }

}  // namespace tactex::geometry
