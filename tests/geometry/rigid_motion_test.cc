#include "tactex/geometry/rigid_motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace tactex::geometry {
namespace {

TEST(RigidMotionTest, RotationAngleIsTheAngleOfTheRelativeRotation) {
  const Eigen::Matrix3d a = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d b =
      a * Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  EXPECT_NEAR(RotationAngle(a, b), 0.7, 1e-12);
  EXPECT_NEAR(RotationAngle(b, a), 0.7, 1e-12);
  EXPECT_NEAR(RotationAngle(a, a), 0.0, 1e-7);
  const Eigen::Matrix3d flip =
      Eigen::AngleAxisd(3.14159265358979, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(RotationAngle(Eigen::Matrix3d::Identity(), flip), 3.14159265358979, 1e-6);
}

TEST(RigidMotionTest, InterpolateGoesLinearlyInTranslationAndSlerpsTheRotation) {
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d b = Eigen::Isometry3d::Identity();
  b.translation() = Eigen::Vector3d(0.2, -0.4, 0.6);
  b.linear() = Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Isometry3d mid = Interpolate(a, b, 0.25);
  EXPECT_TRUE(mid.translation().isApprox(Eigen::Vector3d(0.05, -0.1, 0.15), 1e-12));
  EXPECT_NEAR(RotationAngle(a.linear(), mid.linear()), 0.3, 1e-9);
  EXPECT_NEAR(RotationAngle(mid.linear(), b.linear()), 0.9, 1e-9);
  EXPECT_TRUE(Interpolate(a, b, 1.0).isApprox(b, 1e-12));
}

TEST(RigidMotionTest, PerturbDirectionTurnsAboutAPerpendicularAxisBySigmaOnAverage) {
  std::mt19937_64 rng(3);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  EXPECT_EQ(PerturbDirection(up, 0.0, rng), up);
  constexpr int kDraws = 4000;
  constexpr double kSigma = 0.2;
  double sum_squares = 0.0;
  for (int i = 0; i < kDraws; ++i) {
    const Eigen::Vector3d turned = PerturbDirection(up, kSigma, rng);
    EXPECT_NEAR(turned.norm(), 1.0, 1e-12);
    const double angle = std::acos(std::clamp(turned.dot(up), -1.0, 1.0));
    sum_squares += angle * angle;
  }
  // E[angle²] = σ²; with 4000 draws the estimate's relative standard error is about 2%.
  EXPECT_NEAR(std::sqrt(sum_squares / kDraws), kSigma, 0.1 * kSigma);
}

}  // namespace
}  // namespace tactex::geometry
