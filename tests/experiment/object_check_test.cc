#include "tactex/experiment/object_check.h"

#include <gtest/gtest.h>

#include "tactex/common/error.h"
#include "testing/expect_throws_message.h"

namespace tactex::experiment {
namespace {

const model::ObjectModel& Can() {
  static const model::ObjectModel can = model::ObjectLibrary::Default().Load("can");
  return can;
}

const model::HandModel& Hand() {
  static const model::HandModel hand = model::HandModel::LoadDefault();
  return hand;
}

std::vector<ObjectWarning> Of(const std::vector<ObjectWarning>& warnings,
                              ObjectWarningKind kind) {
  std::vector<ObjectWarning> out;
  for (const ObjectWarning& w : warnings) {
    if (w.kind == kind) out.push_back(w);
  }
  return out;
}

TEST(ObjectCheckTest, TheShippedCanIsWarnedOnlyOfItsNarrowXAgainstTheHighPriorsCell) {
  const std::vector<ObjectWarning> warnings = CheckObject(Can(), Hand(), {});
  ASSERT_EQ(warnings.size(), 1u) << warnings[0].message;
  EXPECT_EQ(warnings[0].kind, ObjectWarningKind::kCell);
  EXPECT_NE(warnings[0].message.find("goal tolerance x"), std::string::npos);
  EXPECT_NE(warnings[0].message.find("(9.68 mm)"), std::string::npos) << warnings[0].message;
  // At the low prior (1 cm, 1 cm, 3°) a cell is 0.65 mm: nothing to warn of.
  ObjectCheckOptions low;
  low.episode.uncertainty = Uncertainty::Low();
  EXPECT_TRUE(CheckObject(Can(), Hand(), low).empty());
}

TEST(ObjectCheckTest, AFirstWaypointCloseToTheObjectIsAClearanceWarning) {
  model::ObjectModel can = Can();
  // The grasp's approach 3 cm from the can's side instead of 21.6 cm.
  can.wrts[0].waypoints.front().translation().y() = -0.064;
  const std::vector<ObjectWarning> clearance =
      Of(CheckObject(can, Hand(), {}), ObjectWarningKind::kClearance);
  ASSERT_EQ(clearance.size(), 1u);
  EXPECT_EQ(clearance[0].wrt, "grasp");
  EXPECT_NE(clearance[0].message.find("the palm 30 mm"), std::string::npos)
      << clearance[0].message;
}

TEST(ObjectCheckTest, AWaypointInTheTableIsATableWarning) {
  model::ObjectModel can = Can();
  can.wrts[0].waypoints.back().translation().z() = 0.03;
  const std::vector<ObjectWarning> table =
      Of(CheckObject(can, Hand(), {}), ObjectWarningKind::kTable);
  ASSERT_EQ(table.size(), 1u);
  EXPECT_NE(table[0].message.find("waypoint 2 puts the palm centre 30 mm"), std::string::npos)
      << table[0].message;
}

TEST(ObjectCheckTest, AGoalOutOfReachIsWarnedAtTheMeanAndOverThePrior) {
  model::ObjectModel can = Can();
  for (Eigen::Isometry3d& waypoint : can.wrts[0].waypoints) waypoint.translation().x() += 1.0;
  const std::vector<ObjectWarning> reach =
      Of(CheckObject(can, Hand(), {}), ObjectWarningKind::kReach);
  ASSERT_EQ(reach.size(), 2u);
  EXPECT_NE(reach[0].message.find("out of the arm's reach at the prior's mean"),
            std::string::npos);
  EXPECT_NE(reach[1].message.find("of 500 poses drawn from the prior"), std::string::npos)
      << reach[1].message;
}

TEST(ObjectCheckTest, AToleranceOfACellOrMoreIsNotWarned) {
  model::ObjectModel can = Can();
  can.goal_region.x_m = 0.01;
  EXPECT_TRUE(Of(CheckObject(can, Hand(), {}), ObjectWarningKind::kCell).empty());
}

TEST(ObjectCheckTest, AFootprintOffTheOriginIsAFootprintWarningThatSaysHowToMoveIt) {
  model::ObjectModel can = Can();
  // The can's mesh 2 cm along x and 1 cm along −y, as a scan in its own frame would be. Its
  // top (0.12 m up) moved 4 cm more: only the part within 1 cm of the table counts.
  for (Eigen::Vector3d& v : can.mesh.vertices) {
    v += Eigen::Vector3d(0.02, -0.01, 0.0);
    if (v.z() > 0.05) v.x() += 0.04;
  }
  const std::vector<ObjectWarning> footprint =
      Of(CheckObject(can, Hand(), {}), ObjectWarningKind::kFootprint);
  ASSERT_EQ(footprint.size(), 1u);
  EXPECT_EQ(footprint[0].wrt, "");
  EXPECT_NE(footprint[0].message.find("at (20.0, -10.0) mm, 22.4 mm from the origin"),
            std::string::npos)
      << footprint[0].message;
  EXPECT_NE(footprint[0].message.find("mesh_offset_m: [-0.0200, 0.0100, 0]"), std::string::npos)
      << footprint[0].message;
  // 4 mm off is within the check's 5 mm.
  model::ObjectModel near = Can();
  for (Eigen::Vector3d& v : near.mesh.vertices) v.x() += 0.004;
  EXPECT_TRUE(Of(CheckObject(near, Hand(), {}), ObjectWarningKind::kFootprint).empty());
}

TEST(ObjectCheckTest, BadOptionsAreRefused) {
  ObjectCheckOptions options;
  options.push_aims = -1;
  EXPECT_THROWS_MESSAGE(CheckObject(Can(), Hand(), options), Error, "--pushes must be >= 0");
}

}  // namespace
}  // namespace tactex::experiment
