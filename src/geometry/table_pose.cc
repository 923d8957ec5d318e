#include "tactex/geometry/table_pose.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <vector>

#include "tactex/common/error.h"

namespace tactex::geometry {

Eigen::Isometry3d TablePose::ToIsometry() const {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(x_m, y_m, 0.0);
  pose.linear() = Eigen::AngleAxisd(theta_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return pose;
}

TablePose TablePose::FromIsometry(const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d x_axis = pose.linear().col(0);
  return {pose.translation().x(), pose.translation().y(), std::atan2(x_axis.y(), x_axis.x())};
}

TablePose TablePose::Compose(const TablePose& other) const {
  const double c = std::cos(theta_rad);
  const double s = std::sin(theta_rad);
  return {x_m + c * other.x_m - s * other.y_m, y_m + s * other.x_m + c * other.y_m,
          WrapAngle(theta_rad + other.theta_rad)};
}

TablePose TablePose::Inverse() const {
  const double c = std::cos(theta_rad);
  const double s = std::sin(theta_rad);
  return {-(c * x_m + s * y_m), s * x_m - c * y_m, WrapAngle(-theta_rad)};
}

bool TablePose::IsFinite() const {
  return std::isfinite(x_m) && std::isfinite(y_m) && std::isfinite(theta_rad);
}

std::string TablePose::ToString() const {
  char buffer[96];
  std::snprintf(buffer, sizeof(buffer), "x=%.4f m, y=%.4f m, theta=%.1f deg", x_m, y_m,
                RadToDeg(theta_rad));
  return buffer;
}

double WrapAngle(double angle_rad) {
  double wrapped = std::remainder(angle_rad, 2.0 * kPi);
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

std::array<double, 3> ParseThreeNumbers(std::string_view text, std::string_view what) {
  std::vector<double> numbers;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string_view field =
        text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    double value = 0.0;
    // from_chars accepts "nan" and "inf"; both are rejected below.
    const auto [end, error] = std::from_chars(field.data(), field.data() + field.size(), value);
    if (field.empty() || error != std::errc() || end != field.data() + field.size()) {
      TACTEX_THROW(what << ": expected X,Y,THETA_DEG (metres, metres, degrees), got '" << text
                        << "'");
    }
    numbers.push_back(value);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (numbers.size() != 3) {
    TACTEX_THROW(what << ": expected three numbers X,Y,THETA_DEG, got " << numbers.size()
                      << " in '" << text << "'");
  }
  for (double value : numbers) {
    if (!std::isfinite(value)) {
      TACTEX_THROW(what << ": numbers must be finite, got '" << text << "'");
    }
  }
  return {numbers[0], numbers[1], numbers[2]};
}

TablePose ParseTablePose(std::string_view text, std::string_view what) {
  const std::array<double, 3> numbers = ParseThreeNumbers(text, what);
  // Finite is not enough: 1e308 degrees overflows to an infinite angle in radians, and a
  // pose 1e15 m away makes the simulator unstable. Farther than any table is a typo.
  if (std::abs(numbers[0]) > kMaxTableCoordinateM || std::abs(numbers[1]) > kMaxTableCoordinateM ||
      std::abs(numbers[2]) > kMaxTableThetaDeg) {
    TACTEX_THROW(what << ": X and Y must be within +-" << kMaxTableCoordinateM
                      << " m and THETA_DEG within +-" << kMaxTableThetaDeg << " deg, got '"
                      << text << "'");
  }
  return {numbers[0], numbers[1], DegToRad(numbers[2])};
}

}  // namespace tactex::geometry
