#include "tactex/model/wrt.h"

#include <cmath>
#include <sstream>

#include "tactex/common/error.h"

namespace tactex::model {
namespace {

// "[1, 0, 0]", as the vector would be written in an object.yaml.
std::string Format(const Eigen::Vector3d& v) {
  std::ostringstream out;
  out << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return out.str();
}

}  // namespace

std::string_view WrtKindName(WrtKind kind) {
  switch (kind) {
    case WrtKind::kGoal:
      return "goal";
    case WrtKind::kInfo:
      return "info";
    case WrtKind::kReorient:
      return "reorient";
  }
  return "unknown";
}

std::vector<Eigen::Isometry3d> Wrt::Instantiate(const geometry::TablePose& at) const {
  const Eigen::Isometry3d object_in_world = at.ToIsometry();
  std::vector<Eigen::Isometry3d> hand_in_world;
  hand_in_world.reserve(waypoints.size());
  for (const Eigen::Isometry3d& hand_in_object : waypoints) {
    hand_in_world.push_back(object_in_world * hand_in_object);
  }
  return hand_in_world;
}

Eigen::Isometry3d HandPoseFromApproach(const Eigen::Vector3d& position_m,
                                       const Eigen::Vector3d& approach,
                                       const Eigen::Vector3d& finger3) {
  if (!position_m.allFinite() || !approach.allFinite() || !finger3.allFinite()) {
    TACTEX_THROW("hand pose: position, approach and finger3 must be finite, got position "
                 << Format(position_m) << ", approach " << Format(approach) << ", finger3 "
                 << Format(finger3));
  }
  // Directions are unitless; anything this short is a zero vector written with rounding.
  constexpr double kMinNorm = 1e-9;
  const double approach_norm = approach.norm();
  if (approach_norm < kMinNorm) {
    TACTEX_THROW("hand pose: approach must be a non-zero vector, got " << Format(approach));
  }
  const double finger3_norm = finger3.norm();
  if (finger3_norm < kMinNorm) {
    TACTEX_THROW("hand pose: finger3 must be a non-zero vector, got " << Format(finger3));
  }
  // Gram-Schmidt: z is the approach, y what is left of finger3 once its z part is removed.
  const Eigen::Vector3d z = approach / approach_norm;
  const Eigen::Vector3d y_raw = finger3 / finger3_norm - z.dot(finger3 / finger3_norm) * z;
  // sin(angle between them) below 1e-6 (0.2 arc seconds): parallel for any practical purpose.
  if (y_raw.norm() < 1e-6) {
    TACTEX_THROW("hand pose: finger3 " << Format(finger3) << " must not be parallel to approach "
                                       << Format(approach));
  }
  const Eigen::Vector3d y = y_raw.normalized();
  const Eigen::Vector3d x = y.cross(z);

  Eigen::Isometry3d hand_in_object = Eigen::Isometry3d::Identity();
  hand_in_object.linear().col(0) = x;
  hand_in_object.linear().col(1) = y;
  hand_in_object.linear().col(2) = z;
  hand_in_object.translation() = position_m;
  return hand_in_object;
}

}  // namespace tactex::model
