#pragma once

#include <Eigen/Geometry>
#include <random>

namespace tactex::geometry {

/// The pose a fraction `t` of the way from `a` to `b`: translation linear, rotation slerped
/// (the hand's path between two waypoints in every world and in the estimator).
Eigen::Isometry3d Interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double t);

/// The angle in radians, in [0, π], of the rotation that takes `a` to `b`:
/// acos((tr(aᵀ b) − 1) / 2), the cosine clamped to [−1, 1]. Near 0 it is accurate to about
/// 1e-8 rad (the cosine's rounding), enough for path spacings and speed bounds.
double RotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

/// The unit vector `direction` turned by an angle ~ N(0, sigma_rad²) about a random axis
/// perpendicular to it (a fingertip sensor's normal noise). Draws four standard normals
/// from `rng` (none when sigma_rad <= 0, three when the random axis is degenerate).
Eigen::Vector3d PerturbDirection(const Eigen::Vector3d& direction, double sigma_rad,
                                 std::mt19937_64& rng);

}  // namespace tactex::geometry
