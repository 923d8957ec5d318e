#include "tactex/geometry/rigid_motion.h"

#include <algorithm>
#include <cmath>

namespace tactex::geometry {

Eigen::Isometry3d Interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double t) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = (1.0 - t) * a.translation() + t * b.translation();
  const Eigen::Quaterniond qa(a.linear());
  const Eigen::Quaterniond qb(b.linear());
  pose.linear() = qa.slerp(t, qb).toRotationMatrix();
  return pose;
}

double RotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double cosine = std::clamp(0.5 * ((a.transpose() * b).trace() - 1.0), -1.0, 1.0);
  return std::acos(cosine);
}

Eigen::Vector3d PerturbDirection(const Eigen::Vector3d& direction, double sigma_rad,
                                 std::mt19937_64& rng) {
  if (sigma_rad <= 0.0) return direction;
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Vector3d random(normal(rng), normal(rng), normal(rng));
  Eigen::Vector3d axis = direction.cross(random);
  if (axis.norm() < 1e-9) return direction;
  axis.normalize();
  const double angle = sigma_rad * normal(rng);
  return (Eigen::AngleAxisd(angle, axis) * direction).normalized();
}

}  // namespace tactex::geometry
