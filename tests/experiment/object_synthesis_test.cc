#include "tactex/experiment/object_synthesis.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <fstream>

#include "tactex/experiment/episode.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"
#include "testing/paths.h"
#include "testing/temp_dir.h"

namespace tactex::experiment {
namespace {

namespace fs = std::filesystem;

const fs::path kDataDir = TACTEX_DATA_DIR;

// A box 4 cm (x) by 12 cm (y) by 5 cm, standing 2 cm above the table, off the origin.
geometry::TriangleMesh OffsetBox() {
  geometry::TriangleMesh box;
  for (int i = 0; i < 8; ++i) {
    box.vertices.emplace_back(0.10 + 0.04 * (i & 1), -0.20 + 0.12 * ((i >> 1) & 1),
                              0.02 + 0.05 * ((i >> 2) & 1));
  }
  box.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                   {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return box;
}

TEST(ObjectSynthesisTest, PlacementTurnsTheLongSideToXAndCentresTheFootprint) {
  const MeshPlacement placement = PlaceOnTable(OffsetBox());
  EXPECT_EQ(placement.rotation_z_deg, 90.0);
  const geometry::TriangleMesh placed = ApplyPlacement(OffsetBox(), placement);
  EXPECT_NEAR(placed.min_corner().z(), 0.0, 1e-12);
  EXPECT_NEAR(placed.max_corner().x() - placed.min_corner().x(), 0.12, 1e-12);
  EXPECT_NEAR(placed.max_corner().y() - placed.min_corner().y(), 0.04, 1e-12);
  EXPECT_NEAR((placed.min_corner() + placed.max_corner()).head<2>().norm(), 0.0, 1e-12);
}

TEST(ObjectSynthesisTest, TheCanGetsSideGraspsWithTheKnucklesShortOfItsSurface) {
  const geometry::TriangleMesh can = geometry::LoadMesh(kDataDir / "objects/can/mesh.obj");
  const std::vector<model::Wrt> grasps = SampleGoalGrasps(can);
  int side = 0;
  for (const model::Wrt& wrt : grasps) {
    EXPECT_EQ(wrt.kind, model::WrtKind::kGoal);
    ASSERT_EQ(wrt.waypoints.size(), 2u);
    if (wrt.name.rfind("side_", 0) != 0) continue;
    ++side;
    // The can's radius is 0.034: the palm stops 26 mm before it, as its hand-written grasp.
    EXPECT_NEAR(wrt.waypoints[1].translation().y(), -0.034 - 0.026, 0.002) << wrt.name;
    // The approach pose's fingertips (0.159 m ahead of the palm) are 6 cm clear.
    EXPECT_NEAR(wrt.waypoints[0].translation().y() + 0.159, -0.034 - 0.06, 0.002) << wrt.name;
    EXPECT_TRUE(wrt.waypoints[1].linear().col(2).isApprox(Eigen::Vector3d::UnitY()));
  }
  EXPECT_EQ(side, 2);
  // The can (6.8 cm) is too wide for a top-down pinch between the open pads (7.4 cm).
  for (const model::Wrt& wrt : grasps) EXPECT_NE(wrt.name.rfind("top_y", 0), 0u) << wrt.name;
}

TEST(ObjectSynthesisTest, TheYamlLoadsBackWithItsGraspsAndPlacement) {
  const testing::TempDir dir;
  const fs::path folder = dir.path() / "boxy";
  fs::create_directories(folder);
  geometry::WriteObj({OffsetBox()}, folder / "mesh.obj");
  geometry::WriteObj({OffsetBox()}, folder / "convex_parts.obj");
  SynthesizedObject object;
  object.name = "boxy";
  object.description = "A test box.";
  object.mesh_file = "mesh.obj";
  object.convex_parts_file = "convex_parts.obj";
  object.placement = PlaceOnTable(OffsetBox());
  object.mass_kg = 0.2;
  object.friction = 0.6;
  const std::vector<model::Wrt> grasps =
      SampleGoalGrasps(ApplyPlacement(OffsetBox(), object.placement));
  ASSERT_FALSE(grasps.empty());
  object.wrts = {grasps.front()};
  object.tolerance = {0.004, 0.03, geometry::DegToRad(6.0)};
  object.tolerance_comment = "measured";
  {
    std::ofstream out(folder / "object.yaml");
    out << ObjectYaml(object);
  }
  const model::ObjectModel loaded = model::LoadObject(folder);
  EXPECT_EQ(loaded.name, "boxy");
  EXPECT_DOUBLE_EQ(loaded.mass_kg, 0.2);
  EXPECT_DOUBLE_EQ(loaded.friction, 0.6);
  EXPECT_FALSE(loaded.symmetric);
  EXPECT_EQ(loaded.goal_wrt, grasps.front().name);
  EXPECT_NEAR(loaded.goal_region.y_m, 0.03, 1e-9);
  EXPECT_NEAR(loaded.goal_region.theta_rad, geometry::DegToRad(6.0), 1e-6);
  EXPECT_NEAR(loaded.mesh.min_corner().z(), 0.0, 1e-9);
  ASSERT_EQ(loaded.wrts.size(), 1u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_TRUE(loaded.wrts[0].waypoints[i].isApprox(grasps.front().waypoints[i], 1e-4));
  }
  // A body of revolution: no theta_deg, and the goal ignores θ.
  object.symmetric = true;
  const std::string yaml = ObjectYaml(object);
  EXPECT_EQ(yaml.find("theta_deg"), std::string::npos) << yaml;
  {
    std::ofstream out(folder / "object.yaml");
    out << yaml;
  }
  EXPECT_TRUE(model::LoadObject(folder).symmetric);
}

TEST(ObjectSynthesisTest, ScreeningTrialsDrawErrorsWithinTheBoxFromTheirSeeds) {
  const GraspScreenOptions options{.trials = 40, .seed = 7};
  const std::vector<Trial> trials = GraspScreenTrials("mine", options);
  ASSERT_EQ(trials.size(), 40u);
  double largest_x = 0.0;
  for (const Trial& trial : trials) {
    ASSERT_TRUE(trial.aim_error.has_value());
    EXPECT_LE(std::abs(trial.aim_error->x_m), options.error.x_m);
    EXPECT_LE(std::abs(trial.aim_error->y_m), options.error.y_m);
    EXPECT_LE(std::abs(trial.aim_error->theta_rad), options.error.theta_rad);
    largest_x = std::max(largest_x, std::abs(trial.aim_error->x_m));
  }
  EXPECT_GT(largest_x, 0.5 * options.error.x_m);  // spread over the box, not at its centre
  const std::vector<Trial> again = GraspScreenTrials("mine", options);
  EXPECT_EQ(again[5].aim_error->y_m, trials[5].aim_error->y_m);
  EXPECT_EQ(again[5].seed, trials[5].seed);
}

TEST(ObjectSynthesisTest, TheCansFacePokeEndsOneCentimetrePastItsFace) {
  const geometry::TriangleMesh can = geometry::LoadMesh(kDataDir / "objects/can/mesh.obj");
  const std::vector<model::Wrt> wrts = SampleInfoWrts(can);
  const auto face = std::find_if(wrts.begin(), wrts.end(),
                                 [](const model::Wrt& w) { return w.name == "face_poke"; });
  ASSERT_NE(face, wrts.end());
  EXPECT_EQ(face->kind, model::WrtKind::kInfo);
  // The fingertips reach 0.159 m ahead of the palm: 1 cm past the can's -y side (r 0.034).
  EXPECT_NEAR(face->waypoints.back().translation().y() + 0.159, -0.034 + 0.01, 0.002);
  for (const model::Wrt& wrt : wrts) {
    for (const Eigen::Isometry3d& pose : wrt.waypoints) EXPECT_GE(pose.translation().z(), 0.05);
  }
}

TEST(ObjectSynthesisTest, TheLongBoxsGoalIsBlindAlongXAndAnEndTouchRepairsIt) {
  // The shipped box with its goal alone: a pinch across y tells nothing along the length
  // (tactex diagnose), which only a touch of an end repairs.
  model::ObjectModel box = model::LoadObject(kDataDir / "objects/box");
  const model::Wrt goal = box.goal();
  box.wrts = {goal};
  const model::HandModel hand = model::HandModel::LoadFromDataDir(kDataDir);
  const geometry::SignedDistanceField sdf = LoadObjectSdf(box, testing::CacheDir());
  const InfoChoice choice =
      ChooseInfoWrts(box, hand, sdf, SampleInfoWrts(box.mesh), {.push_aims = 10, .seed = 3});
  EXPECT_FALSE(choice.goal_sufficient);
  EXPECT_GT(choice.goal_failures, 0);
  ASSERT_FALSE(choice.chosen.empty());
  EXPECT_TRUE(choice.set_sufficient) << choice.set_failures << " pairs left";
  bool touches_an_end = false;
  for (const model::Wrt& wrt : choice.chosen) {
    touches_an_end = touches_an_end || wrt.name.find("end_") == 0;
  }
  EXPECT_TRUE(touches_an_end);
  for (const InfoCandidate& c : choice.candidates) {
    if (!c.chosen) continue;
    EXPECT_LE(c.pushes.max_push_m, 0.005) << c.wrt;
    EXPECT_GT(c.repairs, 0) << c.wrt;
  }
}

}  // namespace
}  // namespace tactex::experiment
