#include "tactex/planning/diagnostics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "tactex/common/error.h"
#include "tactex/estimation/observation_model.h"
#include "testing/expect_throws_message.h"
#include "testing/shipped.h"

namespace tactex::planning {
namespace {

using geometry::DegToRad;

using Scene = testing::ShippedScene;
using testing::LongBox;

DiagnosticsConfig Small() {
  DiagnosticsConfig config;
  config.counts = {9, 9, 9};
  return config;
}

TEST(DiagnosticsTest, InformativenessIsTheBhattacharyyaCoefficientOfTheSensorModel) {
  const model::HandModel& hand = LongBox().hand;
  const int tip = hand.SensorIndex("f1_tip_site");
  NominalObservation a;
  a.contacts.push_back({1, tip, {0, 0, 0}, {1, 0, 0}, true});
  EXPECT_DOUBLE_EQ(Informativeness(a, a, hand), 1.0);
  EXPECT_DOUBLE_EQ(Informativeness(NominalObservation{}, NominalObservation{}, hand), 1.0);
  // With the observation model's fingertip σl and σn: 2 σl off, exp(−(2²)/8)...
  const estimation::ObservationModelConfig model;
  NominalObservation b = a;
  b.contacts[0].location.x() = 2 * model.sigma_fingertip_location_m;
  EXPECT_NEAR(Informativeness(a, b, hand), std::exp(-0.5), 1e-9);
  // ... and one σn off in normal, exp(−1/8).
  NominalObservation c = a;
  const double sigma_n = model.sigma_fingertip_normal_rad;
  c.contacts[0].normal = Eigen::Vector3d(std::cos(sigma_n), std::sin(sigma_n), 0);
  EXPECT_NEAR(Informativeness(a, c, hand), std::exp(-0.125), 1e-9);
  // A contact where the other has none: disjoint distributions.
  EXPECT_EQ(Informativeness(a, NominalObservation{}, hand), 0.0);
}

TEST(DiagnosticsTest, TheLongBoxsGraspAloneIsUninformativeAlongItsLengthAndTheSetSuffices) {
  const Scene& s = LongBox();
  const InformativenessReport report = DiagnoseInformativeness(s.hand, s.object, s.sdf, Small());
  EXPECT_EQ(report.goal_wrt, "grasp");
  EXPECT_GT(report.pairs, 0);
  EXPECT_FALSE(report.goal_sufficient);
  EXPECT_GT(report.goal_failures, 0);
  EXPECT_FALSE(report.goal_axes[0].informative) << "x, the box's length";
  EXPECT_TRUE(report.goal_axes[1].informative) << "y";
  EXPECT_TRUE(report.goal_axes[2].informative) << "theta";
  // It fails outside x's tolerance, short of where the fingers pass the box's end (0.15 m).
  EXPECT_GT(report.goal_axes[0].min_failing_offset, s.object.goal_region.x_m);
  EXPECT_LT(report.goal_axes[0].max_failing_offset, 0.15);
  EXPECT_TRUE(report.set_sufficient);
  EXPECT_EQ(report.set_failures, 0);
  ASSERT_EQ(report.wrts.size(), 3u);
  const WrtInformativeness& end_touch = report.wrts[1];
  EXPECT_EQ(end_touch.wrt, "end_touch");
  EXPECT_EQ(end_touch.repairs, report.goal_failures);
  // The end touch's own profile along x: every offset outside the goal told apart.
  const AxisProfile& x = end_touch.axes[0];
  for (size_t i = 0; i < x.offsets.size(); ++i) {
    if (x.outside_goal[i]) {
      EXPECT_LE(x.at_true[i], report.threshold) << x.offsets[i];
    }
  }
  const std::string text = ToText(report);
  EXPECT_NE(text.find("Goal WRT 'grasp' alone: NOT sufficient"), std::string::npos) << text;
  EXPECT_NE(text.find("  x: uninformative for offsets of"), std::string::npos) << text;
  EXPECT_NE(text.find("  y: informative"), std::string::npos) << text;
  EXPECT_NE(text.find("end_touch repairs"), std::string::npos) << text;
  EXPECT_NE(text.find("The whole set {grasp, end_touch, sweep}: sufficient"), std::string::npos)
      << text;
}

TEST(DiagnosticsTest, WithoutTheEndTouchTheSetIsNotSufficientAlongX) {
  const Scene& s = LongBox();
  model::ObjectModel without = s.object;
  without.wrts = {s.object.FindWrt("grasp"), s.object.FindWrt("sweep")};
  const InformativenessReport report = DiagnoseInformativeness(s.hand, without, s.sdf, Small());
  EXPECT_FALSE(report.set_sufficient);
  EXPECT_FALSE(report.set_axes[0].informative);
  EXPECT_NE(ToText(report).find("sweep repairs 0 of"), std::string::npos);
}

TEST(DiagnosticsTest, ASymmetricObjectIsNotExaminedAlongTheta) {
  const Scene& s = LongBox();
  model::ObjectModel symmetric = s.object;
  symmetric.symmetric = true;
  DiagnosticsConfig config = Small();
  config.counts = {5, 5, 9};
  const InformativenessReport report = DiagnoseInformativeness(s.hand, symmetric, s.sdf, config);
  for (const WrtInformativeness& w : report.wrts) EXPECT_EQ(w.axes[2].offsets.size(), 1u);
  EXPECT_EQ(ToText(report).find("theta:"), std::string::npos);
}

TEST(DiagnosticsTest, BadConfigsAreRejected) {
  const Scene& s = LongBox();
  DiagnosticsConfig config;
  config.counts = {4, 5, 5};
  EXPECT_THROWS_MESSAGE(DiagnoseInformativeness(s.hand, s.object, s.sdf, config), Error,
                        "DiagnosticsConfig: counts[0] must be odd and >= 1, got 4");
  config = {};
  config.informative_below = 0.0;
  EXPECT_THROWS_MESSAGE(DiagnoseInformativeness(s.hand, s.object, s.sdf, config), Error,
                        "DiagnosticsConfig: informative_below must be in (0, 1], got 0");
}

}  // namespace
}  // namespace tactex::planning
