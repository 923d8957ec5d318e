#include "tactex/model/object_model.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "tactex/common/error.h"
#include "tactex/model/hand_model.h"
#include "testing/expect_throws_message.h"
#include "testing/temp_dir.h"

namespace tactex::model {
namespace {

using tactex::testing::TempDir;

namespace fs = std::filesystem;
using geometry::DegToRad;
using geometry::TablePose;

const fs::path kObjectsDir = fs::path(TACTEX_DATA_DIR) / "objects";

// Nominal reach of the fingertips along the approach at zero flexion, where the fingers are
// straight (the far side of the fingertip cylinders in data/hands/bh280.xml:
// 0.003 + 0.03 + 0.07 + 0.045 + 0.011).
constexpr double kFingertipReach_m = 0.159;

// ---------------------------------------------------------------------------------------
// Helpers

// Distance from a point to a triangle (Ericson, Real-Time Collision Detection, 5.1.5).
double PointTriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                             const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  }
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * vb * denom + ac * vc * denom)).norm();
}

double DistanceToMesh(const Eigen::Vector3d& p, const geometry::TriangleMesh& mesh) {
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    best = std::min(best, PointTriangleDistance(p, mesh.vertices[t[0]], mesh.vertices[t[1]],
                                                mesh.vertices[t[2]]));
  }
  return best;
}

double SignedVolume(const geometry::TriangleMesh& mesh) {
  double volume = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    volume += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]])) / 6.0;
  }
  return volume;
}

// Whether every edge is used exactly once in each direction (closed and consistently wound).
bool IsClosedAndConsistent(const geometry::TriangleMesh& mesh) {
  std::vector<std::pair<int, int>> edges;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) edges.emplace_back(t[k], t[(k + 1) % 3]);
  }
  std::sort(edges.begin(), edges.end());
  if (std::adjacent_find(edges.begin(), edges.end()) != edges.end()) return false;
  for (const auto& [a, b] : edges) {
    if (!std::binary_search(edges.begin(), edges.end(), std::make_pair(b, a))) return false;
  }
  return true;
}

// Whether every directed edge is matched by as many edges the other way: a union of closed,
// consistently wound shells, also when the loader joined the vertices where two shells
// touch (a bottle's body and shoulder share a ring), which makes an edge appear twice.
bool IsUnionOfClosedShells(const geometry::TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> count;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) ++count[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [edge, n] : count) {
    const auto reverse = count.find({edge.second, edge.first});
    if (reverse == count.end() || reverse->second != n) return false;
  }
  return true;
}

// Whether no vertex lies in front of any face's plane.
bool IsConvex(const geometry::TriangleMesh& mesh) {
  for (int i = 0; i < static_cast<int>(mesh.triangles.size()); ++i) {
    const Eigen::Vector3d normal = mesh.TriangleNormal(i);
    const Eigen::Vector3d& on_plane = mesh.vertices[mesh.triangles[i][0]];
    for (const Eigen::Vector3d& v : mesh.vertices) {
      if (normal.dot(v - on_plane) > 1e-7) return false;
    }
  }
  return true;
}

void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// `text` with the only occurrence of `from` replaced by `to`; a fixture edit that misses
// would make its test pass for the wrong reason, so it throws instead.
std::string Replace(const std::string& text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  if (at == std::string::npos || text.find(from, at + 1) != std::string::npos) {
    throw std::logic_error("fixture edit: '" + from + "' must occur exactly once");
  }
  return text.substr(0, at) + to + text.substr(at + from.size());
}

// The 1-based number of the first line of `text` that contains `needle`.
int LineOf(const std::string& text, const std::string& needle) {
  const size_t at = text.find(needle);
  if (at == std::string::npos) throw std::logic_error("no line contains '" + needle + "'");
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

// A small valid object using the shipped can's meshes. Tests break one thing in it.
const std::string kValidYaml = R"(# test fixture
name: can
description: fixture
mesh: mesh.obj
convex_parts: convex_parts.obj
mass_kg: 0.35
symmetric: true
goal:
  wrt: grasp
  tolerance: {x: 0.02, y: 0.02}
wrts:
  - name: grasp
    kind: goal
    waypoints:
      - {position: [-0.25, 0, 0.055], approach: [1, 0, 0], finger3: [0, 1, 0]}
      - {position: [-0.06, 0, 0.055], approach: [1, 0, 0], finger3: [0, 1, 0]}
  - name: poke
    kind: info
    spread_deg: 90
    waypoints:
      - {position: [0, 0, 0.30], approach: [0, 0, -1], finger3: [0, 1, 0]}
)";

// Writes `<root>/<folder>/object.yaml` with `yaml` beside copies of the can's meshes.
fs::path MakeObject(const fs::path& root, const std::string& yaml,
                    const std::string& folder = "can") {
  const fs::path dir = root / folder;
  fs::create_directories(dir);
  for (const char* mesh : {"mesh.obj", "convex_parts.obj"}) {
    fs::copy_file(kObjectsDir / "can" / mesh, dir / mesh, fs::copy_options::overwrite_existing);
  }
  WriteFile(dir / "object.yaml", yaml);
  return dir;
}

// LoadObject on `yaml` throws an error that starts with the file and the line of `needle`
// ("/tmp/.../can/object.yaml:7: ") and holds every one of `patterns`.
void ExpectLoadErrorAt(const std::string& yaml, const std::string& needle,
                       std::vector<testing::MessagePattern> patterns) {
  TempDir temp;
  const fs::path dir = MakeObject(temp.path(), yaml);
  patterns.insert(patterns.begin(),
                  testing::StartsWith((dir / "object.yaml").string() + ":" +
                                      std::to_string(LineOf(yaml, needle)) + ": "));
  EXPECT_THROWS_MESSAGE(LoadObject(dir), Error, patterns) << "for the line of '" << needle << "'";
}

// ---------------------------------------------------------------------------------------
// The shipped objects

// The ten shipped objects, sorted by name.
const std::vector<std::string> kShipped = {"bottle",      "box",         "can",     "cooler",
                                           "cup",         "giant_teacup", "pitcher", "power_drill",
                                           "soap_bottle", "tea_box"};

TEST(ObjectLibraryTest, ListsTheShippedObjectsSorted) {
  const std::vector<std::string>& expected = kShipped;
  EXPECT_EQ(ObjectLibrary({kObjectsDir}).names(), expected);
  EXPECT_EQ(ObjectLibrary::Default().names(), expected);
}

class ShippedObjectTest : public ::testing::TestWithParam<std::string> {
 protected:
  // Loaded on first use, one object at a time: ctest runs every case in a process of its
  // own, and loading all ten there costs seconds (half a minute sanitized).
  static const ObjectModel& Object(const std::string& name) {
    static auto* objects = new std::map<std::string, ObjectModel>;
    auto found = objects->find(name);
    if (found == objects->end()) {
      found = objects->emplace(name, ObjectLibrary({kObjectsDir}).Load(name)).first;
    }
    return found->second;
  }
  const ObjectModel& object() const { return Object(GetParam()); }
};

TEST_P(ShippedObjectTest, LoadsWithItsFolderNameAndAGoalWrtOfKindGoal) {
  const ObjectModel& o = object();
  EXPECT_EQ(o.name, GetParam());
  EXPECT_FALSE(o.description.empty());
  EXPECT_GT(o.mass_kg, 0.0);
  EXPECT_GT(o.friction, 0.0);
  EXPECT_EQ(o.goal().name, o.goal_wrt);
  EXPECT_EQ(o.goal().kind, WrtKind::kGoal);
  int goals = 0;
  for (const Wrt& wrt : o.wrts) {
    goals += wrt.kind == WrtKind::kGoal;
    EXPECT_FALSE(wrt.description.empty()) << wrt.name;
    EXPECT_GE(wrt.waypoints.size(), 2u) << wrt.name;
  }
  EXPECT_EQ(goals, 1);
}

TEST_P(ShippedObjectTest, MeshIsClosedOutwardAndRestsOnTheTableAroundTheOrigin) {
  const ObjectModel& o = object();
  EXPECT_TRUE(IsUnionOfClosedShells(o.mesh));
  EXPECT_GT(SignedVolume(o.mesh), 0.0);
  EXPECT_NEAR(o.mesh.min_corner().z(), 0.0, 1e-6);
  // The origin is the footprint's centre: the lowest vertices surround it.
  Eigen::Vector2d low_min(1, 1), low_max(-1, -1);
  for (const Eigen::Vector3d& v : o.mesh.vertices) {
    if (v.z() > 1e-9) continue;
    low_min = low_min.cwiseMin(v.head<2>());
    low_max = low_max.cwiseMax(v.head<2>());
  }
  EXPECT_LT(((low_min + low_max) / 2).norm(), 1e-6);
}

TEST_P(ShippedObjectTest, ConvexPartsAreClosedConvexAndCoverTheMesh) {
  const ObjectModel& o = object();
  ASSERT_FALSE(o.convex_parts.empty());
  Eigen::Vector3d lo = o.convex_parts[0].min_corner(), hi = o.convex_parts[0].max_corner();
  for (const geometry::TriangleMesh& part : o.convex_parts) {
    EXPECT_TRUE(IsClosedAndConsistent(part));
    EXPECT_GT(SignedVolume(part), 0.0);
    EXPECT_TRUE(IsConvex(part));
    lo = lo.cwiseMin(part.min_corner());
    hi = hi.cwiseMax(part.max_corner());
  }
  EXPECT_LT((lo - o.mesh.min_corner()).norm(), 1e-6);
  EXPECT_LT((hi - o.mesh.max_corner()).norm(), 1e-6);
}

TEST_P(ShippedObjectTest, WaypointsStayAboveTheTable) {
  // The palm is a disc of radius 0.0445: its centre at z >= 0.05 keeps a side approach clear
  // of the table, and the fingertips must not reach below it either.
  for (const Wrt& wrt : object().wrts) {
    for (size_t i = 0; i < wrt.waypoints.size(); ++i) {
      const Eigen::Isometry3d& pose = wrt.waypoints[i];
      EXPECT_GE(pose.translation().z(), 0.05) << wrt.name << " waypoint " << i;
      const Eigen::Vector3d tips = pose.translation() + kFingertipReach_m * pose.linear().col(2);
      EXPECT_GE(tips.z(), 0.01) << wrt.name << " waypoint " << i;
    }
  }
}

TEST_P(ShippedObjectTest, EveryWrtStartsWellClearOfTheObject) {
  const ObjectModel& o = object();
  for (const Wrt& wrt : o.wrts) {
    const Eigen::Isometry3d& start = wrt.waypoints.front();
    EXPECT_GE(DistanceToMesh(start.translation(), o.mesh), 0.10) << wrt.name << ": palm";
    const Eigen::Vector3d tips = start.translation() + kFingertipReach_m * start.linear().col(2);
    EXPECT_GE(DistanceToMesh(tips, o.mesh), 0.05) << wrt.name << ": fingertips";
  }
}

TEST_P(ShippedObjectTest, DensityAndFrictionAreThoseOfSolidObjects) {
  // The cooler (hollow, 86 kg/m^3) and the cup's walls (2,231 kg/m^3) are the extremes.
  const ObjectModel& o = object();
  const double density = o.mass_kg / o.mesh.Volume();
  EXPECT_GE(density, kMinDensityKgpm3);
  EXPECT_LE(density, kMaxDensityKgpm3);
  EXPECT_GE(o.friction, kMinFriction);
  EXPECT_LE(o.friction, kMaxFriction);
  EXPECT_GE(o.table_friction, kMinFriction);
  EXPECT_LE(o.table_friction, kMaxFriction);
}

TEST_P(ShippedObjectTest, GoalRegionIsPositiveAndSymmetryIgnoresTheta) {
  const ObjectModel& o = object();
  EXPECT_GT(o.goal_region.x_m, 0.0);
  EXPECT_GT(o.goal_region.y_m, 0.0);
  EXPECT_GT(o.goal_region.theta_rad, 0.0);
  // A grasp at the true pose is always in the goal.
  const TablePose pose{0.05, -0.03, 0.7};
  EXPECT_TRUE(o.goal_region.Contains(pose, pose, o.symmetric));
}

INSTANTIATE_TEST_SUITE_P(Shipped, ShippedObjectTest, ::testing::ValuesIn(kShipped));

TEST(ShippedObjectsTest, DimensionsMassesAndWrtSetsAreAsDocumented) {
  const ObjectLibrary library({kObjectsDir});
  const ObjectModel can = library.Load("can");
  EXPECT_TRUE(can.symmetric);
  EXPECT_NEAR(can.mass_kg, 0.35, 1e-12);
  EXPECT_NEAR(can.horizontal_radius_m(), 0.034, 1e-6);
  // Meshes come through assimp in single precision: compare to 1e-6.
  EXPECT_NEAR(can.mesh.max_corner().z(), 0.10, 1e-6);
  // No center_of_mass in the file: the volume centroid, half-way up.
  EXPECT_LT((can.center_of_mass - Eigen::Vector3d(0, 0, 0.05)).norm(), 1e-6);

  const ObjectModel box = library.Load("box");
  EXPECT_FALSE(box.symmetric);
  EXPECT_LT((box.mesh.max_corner() - Eigen::Vector3d(0.15, 0.03, 0.10)).norm(), 1e-6);
  EXPECT_GT(box.goal_region.x_m, 3 * box.goal_region.y_m);  // long along x, tight across
  EXPECT_NO_THROW(box.FindWrt("end_touch"));

  const ObjectModel drill = library.Load("power_drill");
  EXPECT_NEAR(drill.mass_kg, 1.3, 1e-12);
  EXPECT_NEAR(drill.mesh.max_corner().z(), 0.25, 1e-6);
  EXPECT_EQ(drill.convex_parts.size(), 5u);
  // Uniform density: the volume centroid of the five parts, forward of the handle.
  EXPECT_LT((drill.center_of_mass - Eigen::Vector3d(0.02329, 0.0, 0.12737)).norm(), 1e-4);
  std::vector<std::string> names;
  for (const Wrt& wrt : drill.wrts) names.push_back(wrt.name);
  EXPECT_EQ(names, (std::vector<std::string>{"grasp", "info1", "info2", "sweep", "reorient"}));
  const Wrt& reorient = drill.FindWrt("reorient");
  EXPECT_EQ(reorient.kind, WrtKind::kReorient);
  EXPECT_NEAR(reorient.reorient_rad, DegToRad(180), 1e-12);
  EXPECT_NEAR(reorient.reorient_lift_m, 0.03, 1e-12);
  // The re-orientation grasps above the centre of mass (to 1 mm).
  const Eigen::Vector3d grasp_at = reorient.waypoints.back().translation();
  EXPECT_NEAR(grasp_at.x(), drill.center_of_mass.x(), 1e-3);
  EXPECT_NEAR(grasp_at.y(), drill.center_of_mass.y(), 1e-3);
}

TEST(ShippedObjectsTest, GoalWrtInstantiatedAtATurnedPoseLandsWhereExpected) {
  const ObjectModel can = ObjectLibrary({kObjectsDir}).Load("can");
  // The can's grasp ends at (0, -0.06, 0.055) approaching along +y with finger 3 toward +x.
  // With the can at (0.1, 0.2) turned by 30 deg, that is R(30 deg) (0, -0.06) = (0.03,
  // -0.05196) from the can, approaching along (-sin 30, cos 30).
  const std::vector<Eigen::Isometry3d> hand_in_world =
      can.goal().Instantiate(TablePose{0.1, 0.2, DegToRad(30)});
  ASSERT_EQ(hand_in_world.size(), 2u);
  const Eigen::Isometry3d& stop = hand_in_world.back();
  EXPECT_LT((stop.translation() - Eigen::Vector3d(0.13, 0.2 - 0.0519615, 0.055)).norm(), 1e-6);
  EXPECT_LT((stop.linear().col(2) - Eigen::Vector3d(-0.5, 0.8660254, 0)).norm(), 1e-6);
  EXPECT_LT((stop.linear().col(1) - Eigen::Vector3d(0.8660254, 0.5, 0)).norm(), 1e-6);
}

TEST(ShippedObjectsTest, TheSevenNewObjectsHaveTheirDocumentedSizesMassesAndWrts) {
  const ObjectLibrary library({kObjectsDir});
  struct Expected {
    std::string name;
    double mass_kg;
    bool symmetric;
    Eigen::Vector3d extent_m;  // of the mesh's bounds
    std::vector<std::string> wrts;
  };
  const std::vector<Expected> objects = {
      {"tea_box", 0.11, false, {0.135, 0.063, 0.072}, {"grasp", "end_touch", "sweep"}},
      {"cup", 0.25, false, {0.066, 0.096, 0.10},
       {"grasp", "poke_handle", "poke_inside", "sweep", "reorient"}},
      {"giant_teacup", 0.45, false, {0.203, 0.15, 0.09},
       {"grasp", "wall_poke", "handle_poke", "sweep", "reorient"}},
      {"pitcher", 0.6, false, {0.24, 0.066, 0.25},
       {"grasp", "body_poke", "end_touch", "sweep", "reorient"}},
      {"cooler", 1.6, false, {0.32, 0.22, 0.401}, {"grasp", "face_poke", "post_poke", "sweep"}},
      {"bottle", 0.9, true, {0.074, 0.074, 0.32}, {"grasp", "poke_top", "body_poke", "sweep"}},
      {"soap_bottle", 0.4, false, {0.045, 0.09, 0.225},
       {"grasp", "end_poke", "end_touch", "sweep", "reorient"}},
  };
  for (const Expected& e : objects) {
    SCOPED_TRACE(e.name);
    const ObjectModel o = library.Load(e.name);
    EXPECT_NEAR(o.mass_kg, e.mass_kg, 1e-12);
    EXPECT_EQ(o.symmetric, e.symmetric);
    // Faceted cylinders are inscribed in their nominal circle: 1 mm of slack.
    EXPECT_LT((o.mesh.max_corner() - o.mesh.min_corner() - e.extent_m).cwiseAbs().maxCoeff(),
              1e-3);
    std::vector<std::string> names;
    for (const Wrt& wrt : o.wrts) names.push_back(wrt.name);
    EXPECT_EQ(names, e.wrts);
  }
  // Concave objects collide as several convex parts, so that their openings stay open.
  EXPECT_EQ(library.Load("cup").convex_parts.size(), 20u);           // bottom, 16 wall, handle
  EXPECT_EQ(library.Load("giant_teacup").convex_parts.size(), 28u);  // bottom, 24 wall, handle
  EXPECT_EQ(library.Load("pitcher").convex_parts.size(), 4u);        // body and a handle loop
}

TEST(ShippedObjectsTest, EveryGoalFromTheSideOfAnAsymmetricObjectHasAReorientation) {
  // A goal that approaches horizontally is out of the arm's reach when the object is turned
  // round; unless the object is symmetric (the planner then aims at theta 0), a
  // re-orientation must bring it back. A goal from above is always in reach.
  for (const std::string& name : kShipped) {
    SCOPED_TRACE(name);
    const ObjectModel o = ObjectLibrary({kObjectsDir}).Load(name);
    const bool from_the_side = std::abs(o.goal().waypoints.back().linear().col(2).z()) < 0.5;
    const bool has_reorient = std::any_of(o.wrts.begin(), o.wrts.end(), [](const Wrt& wrt) {
      return wrt.kind == WrtKind::kReorient;
    });
    if (from_the_side && !o.symmetric) {
      EXPECT_TRUE(has_reorient);
    }
    for (const Wrt& wrt : o.wrts) {
      if (wrt.kind != WrtKind::kReorient) continue;
      EXPECT_NEAR(std::abs(wrt.reorient_rad), geometry::kPi, 1e-9) << wrt.name;
    }
  }
}

TEST(ShippedObjectsTest, UnknownWrtNameListsTheValidOnes) {
  const ObjectModel can = ObjectLibrary({kObjectsDir}).Load("can");
  EXPECT_THROWS_MESSAGE(
      can.FindWrt("foo"), Error,
      testing::Exactly("unknown WRT 'foo' for object 'can'; valid: grasp, poke_top, sweep"));
}

// ---------------------------------------------------------------------------------------
// GoalRegion

TEST(GoalRegionTest, ErrorOfAnAsymmetricObjectIsTheGraspSeenFromTheTruePose) {
  // True pose turned by 30 deg; the grasp is 1 cm off in world x and y and 10 deg further.
  const TablePose truth{0.10, 0.20, DegToRad(30)};
  const TablePose at{0.11, 0.21, DegToRad(40)};
  const TablePose error = GoalRegion::Error(truth, at, false);
  // R(-30 deg) (0.01, 0.01) = (0.01 (cos 30 + sin 30), 0.01 (cos 30 - sin 30)).
  EXPECT_NEAR(error.x_m, 0.0136603, 1e-6);
  EXPECT_NEAR(error.y_m, 0.0036603, 1e-6);
  EXPECT_NEAR(error.theta_rad, DegToRad(10), 1e-12);

  EXPECT_TRUE((GoalRegion{0.014, 0.004, DegToRad(11)}).Contains(truth, at, false));
  EXPECT_FALSE((GoalRegion{0.013, 0.004, DegToRad(11)}).Contains(truth, at, false));
  EXPECT_FALSE((GoalRegion{0.014, 0.003, DegToRad(11)}).Contains(truth, at, false));
  EXPECT_FALSE((GoalRegion{0.014, 0.004, DegToRad(9)}).Contains(truth, at, false));
}

TEST(GoalRegionTest, SymmetricObjectTakesTheOffsetInTheGraspFrameAndIgnoresTheta) {
  const TablePose truth{0.10, 0.20, DegToRad(30)};
  const TablePose at{0.11, 0.21, DegToRad(90)};
  const TablePose error = GoalRegion::Error(truth, at, true);
  // R(-90 deg) (0.01, 0.01) = (0.01, -0.01); the 60 deg difference does not count.
  EXPECT_NEAR(error.x_m, 0.01, 1e-12);
  EXPECT_NEAR(error.y_m, -0.01, 1e-12);
  EXPECT_EQ(error.theta_rad, 0.0);
  const GoalRegion region{0.0101, 0.0101, DegToRad(1)};
  EXPECT_TRUE(region.Contains(truth, at, true));
  EXPECT_FALSE(region.Contains(truth, at, false));
}

TEST(GoalRegionTest, ThetaErrorWrapsAcrossPlusMinus180Degrees) {
  const TablePose truth{0.0, 0.0, DegToRad(179)};
  const TablePose at{0.0, 0.0, DegToRad(-179)};
  EXPECT_NEAR(GoalRegion::Error(truth, at, false).theta_rad, DegToRad(2), 1e-12);
  EXPECT_TRUE((GoalRegion{0.01, 0.01, DegToRad(3)}).Contains(truth, at, false));
}

// An error of exactly the tolerance is inside on both signs and every axis, at true poses
// whose composition rounds either way (issue 17: it was inside on one sign only).
TEST(GoalRegionTest, AnErrorAtTheToleranceIsInsideOnEitherSign) {
  const GoalRegion region{0.003, 0.025, DegToRad(3)};
  int checked = 0;
  for (double theta_deg : {-170.0, -33.0, 0.0, 17.0, 30.0, 91.0}) {
    const TablePose truth{0.013, -0.047, DegToRad(theta_deg)};
    for (bool symmetric : {false, true}) {
      for (double sign : {1.0, -1.0}) {
        const TablePose errors[3] = {{sign * region.x_m, 0.0, 0.0},
                                     {0.0, sign * region.y_m, 0.0},
                                     {0.0, 0.0, sign * region.theta_rad}};
        for (int axis = 0; axis < (symmetric ? 2 : 3); ++axis) {
          // A symmetric object's error is in the grasp's frame, which aims at θ = 0.
          const TablePose at =
              symmetric ? TablePose{truth.x_m + errors[axis].x_m, truth.y_m + errors[axis].y_m, 0.0}
                        : truth.Compose(errors[axis]);
          EXPECT_TRUE(region.Contains(truth, at, symmetric))
              << "θ " << theta_deg << ", axis " << axis << ", sign " << sign;
          const TablePose beyond =
              symmetric ? TablePose{truth.x_m + 1.01 * errors[axis].x_m,
                                    truth.y_m + 1.01 * errors[axis].y_m, 0.0}
                        : truth.Compose({1.01 * errors[axis].x_m, 1.01 * errors[axis].y_m,
                                         1.01 * errors[axis].theta_rad});
          EXPECT_FALSE(region.Contains(truth, beyond, symmetric));
          ++checked;
        }
      }
    }
  }
  EXPECT_EQ(checked, 6 * 2 * 5);
}

// ---------------------------------------------------------------------------------------
// LoadObject: the fixture, then one broken thing per test

TEST(LoadObjectTest, FixtureLoadsWithDefaultsForOmittedFields) {
  TempDir temp;
  const ObjectModel o = LoadObject(MakeObject(temp.path(), kValidYaml));
  EXPECT_EQ(o.name, "can");
  EXPECT_EQ(o.friction, 0.8);
  EXPECT_EQ(o.table_friction, kDefaultTableFriction);
  EXPECT_EQ(o.goal_wrt, "grasp");
  EXPECT_NEAR(o.goal_region.theta_rad, geometry::kPi, 1e-12);  // symmetric: ignored
  ASSERT_EQ(o.wrts.size(), 2u);
  EXPECT_EQ(o.wrts[1].kind, WrtKind::kInfo);
  EXPECT_EQ(o.wrts[1].cost, 1.0);
  EXPECT_NEAR(o.wrts[1].spread_rad, DegToRad(90), 1e-12);
  EXPECT_EQ(o.wrts[1].preshape_flex_rad, 0.0);
  EXPECT_TRUE(o.wrts[0].waypoints[1].translation().isApprox(Eigen::Vector3d(-0.06, 0, 0.055)));
  EXPECT_LT((o.center_of_mass - o.mesh.VolumeCentroid()).norm(), 1e-12);
}

TEST(LoadObjectTest, TabIndentationIsMalformedYamlAtItsLine) {
  const std::string yaml = Replace(kValidYaml, "  wrt: grasp", "\twrt: grasp");
  ExpectLoadErrorAt(yaml, "\twrt: grasp", {"malformed YAML"});
}

TEST(LoadObjectTest, BadIndentationIsMalformedYamlAtItsLine) {
  const std::string yaml = Replace(kValidYaml, "  tolerance: {x: 0.02", " tolerance: {x: 0.02");
  ExpectLoadErrorAt(yaml, " tolerance:", {"malformed YAML"});
}

TEST(LoadObjectTest, UnknownTopLevelFieldIsRejectedWithTheValidOnes) {
  const std::string yaml = Replace(kValidYaml, "mass_kg: 0.35\n", "mass_kg: 0.35\nfrition: 0.5\n");
  ExpectLoadErrorAt(yaml, "frition",
                    {"unknown field 'frition'; valid: name, description, mesh, "
                     "convex_parts, mesh_rotation_deg, mesh_offset_m, mass_kg, friction, "
                     "table_friction, symmetric, "
                     "center_of_mass, goal, wrts"});
}

TEST(LoadObjectTest, UnknownWrtFieldIsRejectedWithTheValidOnes) {
  const std::string yaml = Replace(kValidYaml, "    spread_deg: 90", "    spred_deg: 90");
  ExpectLoadErrorAt(yaml, "spred_deg",
                    {"unknown field 'spred_deg' in wrts[1]; valid: name, kind, description"});
}

TEST(LoadObjectTest, UnknownWaypointFieldIsRejected) {
  const std::string yaml = Replace(kValidYaml, "[0, 0, 0.30], approach", "[0, 0, 0.30], aproach");
  ExpectLoadErrorAt(yaml, "aproach",
                    {"unknown field 'aproach' in wrts[1].waypoints[0]; valid: position, approach, "
                     "finger3"});
}

TEST(LoadObjectTest, DuplicateFieldIsRejected) {
  const std::string yaml = Replace(kValidYaml, "mass_kg: 0.35\n", "mass_kg: 0.35\nmass_kg: 3.5\n");
  ExpectLoadErrorAt(yaml, "mass_kg: 3.5", {"duplicate field 'mass_kg'"});
}

TEST(LoadObjectTest, MissingMeshFieldIsNamed) {
  const std::string yaml = Replace(kValidYaml, "mesh: mesh.obj\n", "");
  ExpectLoadErrorAt(yaml, "name: can", {"missing required field 'mesh'"});
}

TEST(LoadObjectTest, MissingMeshFileIsNamedWithWhereItWasLookedFor) {
  const std::string yaml = Replace(kValidYaml, "mesh: mesh.obj", "mesh: missing.obj");
  ExpectLoadErrorAt(yaml, "mesh: missing.obj",
                    {"mesh: file 'missing.obj' not found (looked for ", "missing.obj)"});
}

TEST(LoadObjectTest, EmptyMeshFileIsRejectedAtTheLineThatNamesIt) {
  TempDir temp;
  const std::string yaml = Replace(kValidYaml, "mesh: mesh.obj", "mesh: empty.obj");
  const fs::path dir = MakeObject(temp.path(), yaml);
  WriteFile(dir / "empty.obj", "");
  EXPECT_THROWS_MESSAGE(LoadObject(dir), Error,
                        (dir / "object.yaml").string() + ":" +
                            std::to_string(LineOf(yaml, "mesh: empty.obj")) + ": mesh: ",
                        (dir / "empty.obj").string() + ": file is empty");
}

TEST(LoadObjectTest, ConvexPartsOfAnotherObjectAreRejected) {
  TempDir temp;
  const fs::path dir = MakeObject(temp.path(), kValidYaml);
  fs::copy_file(kObjectsDir / "box" / "convex_parts.obj", dir / "convex_parts.obj",
                fs::copy_options::overwrite_existing);
  EXPECT_THROWS_MESSAGE(LoadObject(dir), Error,
                        testing::StartsWith((dir / "object.yaml").string() + ":" +
                                            std::to_string(LineOf(kValidYaml, "convex_parts:")) +
                                            ": convex_parts span [-0.15, -0.03, 0] to [0.15, 0.03, "
                                            "0.1] m but the mesh spans [-0.034, -0.034, 0]"),
                        "the parts must cover the same object in the same frame");
}

// Writes `<root>/<folder>/` with `yaml` and the given mesh and parts (written as OBJ).
fs::path MakeObjectWithMeshes(const fs::path& root, const std::string& yaml,
                              const geometry::TriangleMesh& mesh,
                              const std::vector<geometry::TriangleMesh>& parts,
                              const std::string& folder = "can") {
  const fs::path dir = root / folder;
  fs::create_directories(dir);
  geometry::WriteObj({mesh}, dir / "mesh.obj");
  geometry::WriteObj(parts, dir / "convex_parts.obj");
  WriteFile(dir / "object.yaml", yaml);
  return dir;
}

geometry::TriangleMesh Shifted(geometry::TriangleMesh mesh, const Eigen::Vector3d& offset) {
  for (Eigen::Vector3d& v : mesh.vertices) v += offset;
  return mesh;
}

TEST(LoadObjectTest, ConvexPartsLeavingAHoleInsideTheBoundsAreRejected) {
  // The cup without one of its wall's 16 sectors: the parts still span the mesh's bounds,
  // but the simulator would have a hole in the wall that the estimator's mesh has not.
  TempDir temp;
  const fs::path cup = kObjectsDir / "cup";
  std::vector<geometry::TriangleMesh> parts = geometry::LoadMeshParts(cup / "convex_parts.obj");
  ASSERT_EQ(parts.size(), 20u);
  parts.erase(parts.begin() + 6);  // part_6 is wall sector 5, at 112 to 135 deg
  const std::string yaml = Replace(kValidYaml, "name: can", "name: cup");
  const fs::path dir = MakeObjectWithMeshes(temp.path(), yaml, geometry::LoadMesh(cup / "mesh.obj"),
                                            parts, "cup");
  EXPECT_THROWS_MESSAGE(LoadObject(dir), Error,
                        (dir / "object.yaml").string() + ":" +
                            std::to_string(LineOf(yaml, "convex_parts:")) +
                            ": convex_parts do not cover the mesh: ",
                        "lie more than 5 mm outside every part");
}

TEST(LoadObjectTest, APartThatIsNotConvexIsNamedAsSuch) {
  // The cup's whole mesh given as its one convex part (issue 17: this was reported as parts
  // that do not cover the mesh).
  TempDir temp;
  const fs::path cup = kObjectsDir / "cup";
  const geometry::TriangleMesh mesh = geometry::LoadMesh(cup / "mesh.obj");
  const std::string yaml = Replace(kValidYaml, "name: can", "name: cup");
  const fs::path dir = MakeObjectWithMeshes(temp.path(), yaml, mesh, {mesh}, "cup");
  EXPECT_THROWS_MESSAGE(LoadObject(dir), Error,
                        (dir / "object.yaml").string() + ":" +
                            std::to_string(LineOf(yaml, "convex_parts:")) +
                            ": convex_parts: part 1 of 1 is not convex",
                        "each 'o' or 'g' group of the file must be one convex solid");
}

TEST(LoadObjectTest, MeshBelowTheTableIsRejectedWithTheOffsetThatFixesIt) {
  TempDir temp;
  const Eigen::Vector3d down(0, 0, -0.005);
  const fs::path dir = MakeObjectWithMeshes(
      temp.path(), kValidYaml, Shifted(geometry::LoadMesh(kObjectsDir / "can" / "mesh.obj"), down),
      {Shifted(geometry::LoadMesh(kObjectsDir / "can" / "convex_parts.obj"), down)});
  EXPECT_THROWS_MESSAGE(LoadObject(dir), Error,
                        (dir / "object.yaml").string() + ":" +
                            std::to_string(LineOf(kValidYaml, "mesh: mesh.obj")) +
                            ": mesh: the object reaches z = -0.005 m, below the table",
                        "mesh_offset_m: [0, 0, 0.005]");
}

TEST(LoadObjectTest, MeshDippingLessThanAMillimetreIsAccepted) {
  // Scans are not perfectly flat underneath (docs/objects.md): 1 mm is tolerated.
  TempDir temp;
  const Eigen::Vector3d down(0, 0, -0.0008);
  const fs::path dir = MakeObjectWithMeshes(
      temp.path(), kValidYaml, Shifted(geometry::LoadMesh(kObjectsDir / "can" / "mesh.obj"), down),
      {Shifted(geometry::LoadMesh(kObjectsDir / "can" / "convex_parts.obj"), down)});
  EXPECT_NEAR(LoadObject(dir).mesh.min_corner().z(), -0.0008, 1e-6);
}

TEST(LoadObjectTest, MeshOffsetMovesTheMeshAndThePartsIntoTheObjectFrame) {
  // A can modelled 2 cm under the table and 1 cm off in x, put back by mesh_offset_m.
  TempDir temp;
  const Eigen::Vector3d wrong(0.01, 0, -0.02);
  const std::string yaml =
      Replace(kValidYaml, "mass_kg: 0.35\n", "mesh_offset_m: [-0.01, 0, 0.02]\nmass_kg: 0.35\n");
  const fs::path dir = MakeObjectWithMeshes(
      temp.path(), yaml, Shifted(geometry::LoadMesh(kObjectsDir / "can" / "mesh.obj"), wrong),
      {Shifted(geometry::LoadMesh(kObjectsDir / "can" / "convex_parts.obj"), wrong)});
  const ObjectModel o = LoadObject(dir);
  EXPECT_LT((o.mesh.min_corner() - Eigen::Vector3d(-0.034, -0.034, 0)).norm(), 1e-6);
  EXPECT_LT((o.convex_parts[0].max_corner() - Eigen::Vector3d(0.034, 0.034, 0.10)).norm(), 1e-6);
  // The centre of mass follows the mesh.
  EXPECT_LT((o.center_of_mass - Eigen::Vector3d(0, 0, 0.05)).norm(), 1e-6);
}

TEST(LoadObjectTest, MeshRotationTurnsThenTheOffsetMovesTheMeshesIntoTheObjectFrame) {
  // The box scanned on its end, its long axis along the file's z and its y turned to x: a
  // scan's frame (issue 17). mesh_rotation_deg turns it upright (x by 90°, then z by 90°),
  // and the offset then lifts it onto the table.
  TempDir temp;
  const fs::path box = kObjectsDir / "box";
  const Eigen::Matrix3d turn =
      (Eigen::AngleAxisd(geometry::DegToRad(90), Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(geometry::DegToRad(90), Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  const auto scanned = [&](geometry::TriangleMesh mesh) {
    // The inverse turn, 5 cm down: what the file holds.
    for (Eigen::Vector3d& v : mesh.vertices)
      v = turn.transpose() * (v - Eigen::Vector3d(0, 0, 0.05));
    return mesh;
  };
  const geometry::TriangleMesh mesh = geometry::LoadMesh(box / "mesh.obj");
  std::vector<geometry::TriangleMesh> parts;
  for (const auto& part : geometry::LoadMeshParts(box / "convex_parts.obj")) {
    parts.push_back(scanned(part));
  }
  const std::string yaml =
      Replace(Replace(kValidYaml, "name: can", "name: box"), "mass_kg: 0.35\n",
              "mesh_rotation_deg: [90, 0, 90]\nmesh_offset_m: [0, 0, 0.05]\nmass_kg: 0.35\n");
  const fs::path dir = MakeObjectWithMeshes(temp.path(), yaml, scanned(mesh), parts, "box");
  const ObjectModel o = LoadObject(dir);
  EXPECT_LT((o.mesh.min_corner() - mesh.min_corner()).norm(), 1e-9);
  EXPECT_LT((o.mesh.max_corner() - mesh.max_corner()).norm(), 1e-9);
  EXPECT_NEAR(o.mesh.Volume(), mesh.Volume(), 1e-12);  // The turn keeps the faces outward.
}

TEST(LoadObjectTest, MeshOffsetMustBeThreeNumbers) {
  const std::string yaml =
      Replace(kValidYaml, "mass_kg: 0.35\n", "mesh_offset_m: [0, 0.02]\nmass_kg: 0.35\n");
  ExpectLoadErrorAt(yaml, "mesh_offset_m",
                    {"mesh_offset_m must be a list of three numbers [x, y, z], got 2 items"});
}

TEST(LoadObjectTest, AbsoluteMeshPathsAreReadInPlace) {
  // A user with only a mesh file may name it where it lies (docs/objects.md).
  TempDir temp;
  const fs::path can = kObjectsDir / "can";
  std::string yaml = Replace(kValidYaml, "mesh: mesh.obj", "mesh: " + (can / "mesh.obj").string());
  yaml = Replace(yaml, "convex_parts: convex_parts.obj",
                 "convex_parts: " + (can / "convex_parts.obj").string());
  const fs::path dir = temp.path() / "can";
  fs::create_directories(dir);
  WriteFile(dir / "object.yaml", yaml);
  EXPECT_FALSE(fs::exists(dir / "mesh.obj"));
  const ObjectModel o = LoadObject(dir);
  EXPECT_NEAR(o.mesh.max_corner().z(), 0.10, 1e-6);
  // A missing absolute path is named as it was written.
  const std::string missing = Replace(yaml, (can / "mesh.obj").string(), "/nonexistent/mesh.obj");
  WriteFile(dir / "object.yaml", missing);
  EXPECT_THROWS_MESSAGE(
      LoadObject(dir), Error,
      testing::StartsWith((dir / "object.yaml").string() + ":" +
                          std::to_string(LineOf(missing, "mesh: /nonexistent/mesh.obj")) + ": "),
      "mesh: file '/nonexistent/mesh.obj' not found (looked for /nonexistent/mesh.obj)");
}

TEST(LoadObjectTest, NegativeToleranceIsRejectedWithItsValue) {
  const std::string yaml = Replace(kValidYaml, "{x: 0.02, y", "{x: -0.01, y");
  ExpectLoadErrorAt(yaml, "{x: -0.01", {"goal.tolerance.x must be > 0, got -0.01"});
}

TEST(LoadObjectTest, ThetaToleranceIsRequiredUnlessSymmetric) {
  const std::string yaml = Replace(kValidYaml, "symmetric: true", "symmetric: false");
  ExpectLoadErrorAt(yaml, "tolerance:", {"missing required field 'goal.tolerance.theta_deg'"});
}

TEST(LoadObjectTest, NonPositiveMassIsRejected) {
  const std::string yaml = Replace(kValidYaml, "mass_kg: 0.35", "mass_kg: 0");
  ExpectLoadErrorAt(yaml, "mass_kg: 0", {"mass_kg must be > 0, got 0"});
}

TEST(LoadObjectTest, AMassNoSolidObjectHasForItsMeshIsRejected) {
  // The can's mesh encloses 361 cm^3: 10 mg is 0.028 kg/m^3, which MuJoCo's grasp flings
  // metres away; 10 kg is 27,700 kg/m^3, denser than osmium.
  ExpectLoadErrorAt(Replace(kValidYaml, "mass_kg: 0.35", "mass_kg: 0.00001"), "mass_kg: 0.00001",
                    {"mass_kg 1e-05 kg in the mesh's volume of 0.000360"});
  ExpectLoadErrorAt(Replace(kValidYaml, "mass_kg: 0.35", "mass_kg: 10"), "mass_kg: 10",
                    {"mass_kg 10 kg in the mesh's volume of 0.000360", " m^3 is a density of 27",
                     " kg/m^3, outside [10, 23000] kg/m^3 (packaging foam to osmium); is the "
                     "mass in kilograms, and the mesh closed and in metres?"});
  // Just inside either end.
  TempDir temp;
  EXPECT_NO_THROW(
      LoadObject(MakeObject(temp.path(), Replace(kValidYaml, "mass_kg: 0.35", "mass_kg: 0.004"))));
  EXPECT_NO_THROW(
      LoadObject(MakeObject(temp.path(), Replace(kValidYaml, "mass_kg: 0.35", "mass_kg: 8"))));
}

TEST(LoadObjectTest, AFrictionNoMaterialHasIsRejected) {
  for (const char* friction : {"0", "0.001", "5", "-0.5"}) {
    const std::string line = std::string("friction: ") + friction;
    const std::string yaml = Replace(kValidYaml, "mass_kg: 0.35\n", "mass_kg: 0.35\n" + line + "\n");
    ExpectLoadErrorAt(yaml, line,
                      {"friction must be in [0.01, 2], the sliding friction coefficients of real "
                       "materials (lubricated joints to rubber), got " +
                       std::string(friction)});
  }
  TempDir temp;
  const std::string rubber = Replace(kValidYaml, "mass_kg: 0.35\n", "mass_kg: 0.35\nfriction: 2\n");
  EXPECT_EQ(LoadObject(MakeObject(temp.path(), rubber)).friction, 2.0);
}

TEST(LoadObjectTest, ATableFrictionNoMaterialHasIsRejected) {
  for (const char* friction : {"0", "0.001", "5", "-0.5"}) {
    const std::string line = std::string("table_friction: ") + friction;
    const std::string yaml =
        Replace(kValidYaml, "mass_kg: 0.35\n", "mass_kg: 0.35\n" + line + "\n");
    ExpectLoadErrorAt(yaml, line,
                      {"table_friction must be in [0.01, 2], the sliding friction coefficients of "
                       "real materials (lubricated joints to rubber), got " +
                       std::string(friction)});
  }
}

TEST(LoadObjectTest, TableFrictionIsReadApartFromTheHandsFriction) {
  TempDir temp;
  const std::string yaml = Replace(kValidYaml, "mass_kg: 0.35\n",
                                   "mass_kg: 0.35\nfriction: 0.9\ntable_friction: 0.25\n");
  const ObjectModel o = LoadObject(MakeObject(temp.path(), yaml));
  EXPECT_EQ(o.friction, 0.9);
  EXPECT_EQ(o.table_friction, 0.25);
}

TEST(ReadObjectFieldsTest, ReadsAndChecksTheFieldsWithoutTouchingTheMeshes) {
  TempDir temp;
  const fs::path dir = MakeObject(temp.path(), kValidYaml);
  fs::remove(dir / "mesh.obj");
  const ObjectModel fields = ReadObjectFields(dir);
  EXPECT_EQ(fields.name, "can");
  EXPECT_EQ(fields.mass_kg, 0.35);
  EXPECT_EQ(fields.goal().name, "grasp");
  EXPECT_EQ(fields.wrts.size(), 2u);
  EXPECT_TRUE(fields.mesh.vertices.empty());
  EXPECT_TRUE(fields.convex_parts.empty());
  EXPECT_THROWS_MESSAGE(LoadObject(dir), Error, "mesh: file 'mesh.obj' not found");
  // The fields' own checks, with LoadObject's messages.
  TempDir other("bad");
  const fs::path bad = MakeObject(other.path(), Replace(kValidYaml, "wrt: grasp", "wrt: grab"));
  EXPECT_THROWS_MESSAGE(ReadObjectFields(bad), Error, "goal.wrt names no WRT: 'grab'");
}

TEST(LoadObjectTest, TextWhereANumberBelongsIsRejected) {
  const std::string yaml = Replace(kValidYaml, "mass_kg: 0.35", "mass_kg: heavy");
  ExpectLoadErrorAt(yaml, "mass_kg: heavy", {"mass_kg must be a number, got 'heavy'"});
}

TEST(LoadObjectTest, GoalNamingNoWrtListsTheValidOnes) {
  const std::string yaml = Replace(kValidYaml, "wrt: grasp", "wrt: grab");
  ExpectLoadErrorAt(yaml, "wrt: grab", {"goal.wrt names no WRT: 'grab'; valid: grasp, poke"});
}

TEST(LoadObjectTest, GoalNamingAnInfoWrtIsRejected) {
  const std::string yaml = Replace(kValidYaml, "wrt: grasp", "wrt: poke");
  ExpectLoadErrorAt(yaml, "wrt: poke",
                    {"goal.wrt 'poke' has kind info; the goal WRT must have kind goal"});
}

TEST(LoadObjectTest, TwoWrtsOfKindGoalAreRejected) {
  const std::string yaml = Replace(kValidYaml, "kind: info", "kind: goal");
  ExpectLoadErrorAt(
      yaml, "  - name: grasp",
      {"exactly one WRT must have kind goal (the one goal.wrt names), found 2: grasp, "
       "poke"});
}

TEST(LoadObjectTest, UnknownKindIsRejected) {
  const std::string yaml = Replace(kValidYaml, "kind: info", "kind: inf");
  ExpectLoadErrorAt(yaml, "kind: inf", {"wrts[1].kind must be goal, info or reorient, got 'inf'"});
}

TEST(LoadObjectTest, DuplicateWrtNamesAreRejected) {
  const std::string yaml = Replace(kValidYaml, "name: poke", "name: grasp");
  ExpectLoadErrorAt(yaml, "  - name: grasp\n    kind: info",
                    {"wrts[1].name 'grasp' is already used by wrts[0]"});
}

TEST(LoadObjectTest, NanInAWaypointIsRejected) {
  const std::string yaml =
      Replace(kValidYaml, "[-0.06, 0, 0.055], approach", "[-0.06, .nan, 0.055], approach");
  ExpectLoadErrorAt(yaml, ".nan", {"wrts[0].waypoints[1].position[1] must be finite, got .nan"});
}

TEST(LoadObjectTest, WaypointBelowTheTableIsRejected) {
  const std::string yaml = Replace(kValidYaml, "[0, 0, 0.30]", "[0, 0, -0.30]");
  ExpectLoadErrorAt(yaml, "-0.30", {"wrts[1].waypoints[0].position is below the table"});
}

TEST(LoadObjectTest, ApproachParallelToFinger3IsRejected) {
  const std::string yaml = Replace(kValidYaml, "approach: [0, 0, -1], finger3: [0, 1, 0]",
                                   "approach: [0, 0, -1], finger3: [0, 0, 1]");
  ExpectLoadErrorAt(yaml, "finger3: [0, 0, 1]", {"wrts[1].waypoints[0]: hand pose: finger3"});
}

TEST(LoadObjectTest, VectorOfTwoNumbersIsRejected) {
  const std::string yaml = Replace(kValidYaml, "[0, 0, 0.30]", "[0, 0.30]");
  ExpectLoadErrorAt(yaml, "[0, 0.30]",
                    {"wrts[1].waypoints[0].position must be a list of three numbers [x, y, z], got "
                     "2 items"});
}

TEST(LoadObjectTest, WrtWithoutWaypointsIsRejected) {
  const std::string yaml =
      Replace(kValidYaml,
              "    waypoints:\n      - {position: [0, 0, 0.30], approach: [0, 0, -1], finger3: "
              "[0, 1, 0]}\n",
              "    waypoints: []\n");
  ExpectLoadErrorAt(yaml, "waypoints: []", {"wrts[1].waypoints must be a list of at least one"});
}

TEST(LoadObjectTest, ReorientFieldsOnAnInfoWrtAreRejected) {
  const std::string yaml = Replace(kValidYaml, "    spread_deg: 90", "    reorient_deg: 90");
  ExpectLoadErrorAt(yaml, "reorient_deg", {"wrts[1].reorient_deg is only valid for kind reorient"});
}

TEST(LoadObjectTest, AnInfoWrtMayKeepItsFingersAndAGoalMayNot) {
  TempDir temp;
  const ObjectModel o = LoadObject(MakeObject(
      temp.path(),
      Replace(kValidYaml, "    spread_deg: 90", "    spread_deg: 90\n    close_fingers: false")));
  EXPECT_TRUE(o.FindWrt("grasp").close_fingers);
  EXPECT_FALSE(o.FindWrt("poke").close_fingers);
  const std::string goal =
      Replace(kValidYaml, "    kind: goal\n", "    kind: goal\n    close_fingers: false\n");
  ExpectLoadErrorAt(goal, "close_fingers",
                    {"wrts[0].close_fingers: false is only valid for kind info (this WRT is kind "
                     "goal)"});
}

TEST(LoadObjectTest, ReorientWrtNeedsItsTurn) {
  const std::string yaml = Replace(kValidYaml, "kind: info", "kind: reorient");
  ExpectLoadErrorAt(yaml, "  - name: poke", {"missing required field 'wrts[1].reorient_deg'"});
  const ObjectModel o = [&] {
    TempDir temp;
    return LoadObject(
        MakeObject(temp.path(), Replace(yaml, "    spread_deg: 90", "    reorient_deg: -45")));
  }();
  EXPECT_NEAR(o.wrts[1].reorient_rad, DegToRad(-45), 1e-12);
  EXPECT_NEAR(o.wrts[1].reorient_lift_m, 0.02, 1e-12);  // the default
}

TEST(LoadObjectTest, SpreadOutsideTheHandsRangeIsRejected) {
  const std::string yaml = Replace(kValidYaml, "spread_deg: 90", "spread_deg: 200");
  ExpectLoadErrorAt(yaml, "spread_deg: 200",
                    {"wrts[1].spread_deg must be in [0, 180] deg, got 200"});
}

TEST(LoadObjectTest, NameMustMatchTheFolder) {
  const std::string yaml = Replace(kValidYaml, "name: can", "name: tin");
  ExpectLoadErrorAt(yaml, "name: tin", {"name 'tin' must match the object's folder name 'can'"});
}

TEST(LoadObjectTest, ExplicitCenterOfMassReplacesTheVolumeCentroid) {
  TempDir temp;
  const ObjectModel o = LoadObject(
      MakeObject(temp.path(), Replace(kValidYaml, "symmetric: true\n",
                                      "symmetric: true\ncenter_of_mass: [0.01, 0, 0.03]\n")));
  EXPECT_TRUE(o.center_of_mass.isApprox(Eigen::Vector3d(0.01, 0, 0.03)));
}

TEST(LoadObjectTest, CenterOfMassOutsideTheMeshIsRejected) {
  const std::string yaml =
      Replace(kValidYaml, "symmetric: true\n", "symmetric: true\ncenter_of_mass: [0, 0, 0.5]\n");
  ExpectLoadErrorAt(yaml, "center_of_mass", {"center_of_mass [0, 0, 0.5] m lies outside"});
}

TEST(LoadObjectTest, EmptyOrMissingFileIsNamed) {
  TempDir temp;
  const fs::path dir = MakeObject(temp.path(), "# nothing but a comment\n");
  EXPECT_THROWS_MESSAGE(LoadObject(dir), Error,
                        (dir / "object.yaml").string() + ": the file is empty");
  fs::remove(dir / "object.yaml");
  EXPECT_THROWS_MESSAGE(
      LoadObject(dir), Error,
      testing::Exactly((dir / "object.yaml").string() + ": object description not found"));
}

// ---------------------------------------------------------------------------------------
// ObjectLibrary and DataDir

TEST(ObjectLibraryTest, UnknownObjectNameListsTheValidOnes) {
  EXPECT_THROWS_MESSAGE(
      ObjectLibrary({kObjectsDir}).Load("foo"), Error,
      testing::Exactly(
          "unknown object 'foo'; valid: bottle, box, can, cooler, cup, giant_teacup, pitcher, "
          "power_drill, soap_bottle, tea_box"));
}

TEST(ObjectLibraryTest, LaterRootsShadowEarlierOnesAndFoldersWithoutYamlAreSkipped) {
  TempDir temp;
  MakeObject(temp.path(), Replace(kValidYaml, "mass_kg: 0.35", "mass_kg: 0.5"));
  fs::create_directories(temp.path() / "not_an_object");
  const ObjectLibrary library({kObjectsDir, temp.path()});
  EXPECT_EQ(library.names(), kShipped);
  EXPECT_EQ(library.Load("can").mass_kg, 0.5);
  EXPECT_EQ(ObjectLibrary({temp.path(), kObjectsDir}).Load("can").mass_kg, 0.35);
}

TEST(ObjectLibraryTest, MissingRootIsAnError) {
  EXPECT_THROWS_MESSAGE(ObjectLibrary({"/nonexistent/tactex/objects"}), Error,
                        "object library: '/nonexistent/tactex/objects' is not a folder");
}

TEST(DataDirTest, TheSourceTreesDataIsCompiledInAndNoEnvironmentChangesIt) {
  const char* saved = std::getenv("TACTEX_DATA_DIR");
  const std::string restore = saved ? saved : "";
  ::setenv("TACTEX_DATA_DIR", "/somewhere/else", 1);
  EXPECT_TRUE(fs::equivalent(SourceDataDir(), fs::path(TACTEX_DATA_DIR)));
  EXPECT_NO_THROW(HandModel::LoadDefault());
  if (saved) {
    ::setenv("TACTEX_DATA_DIR", restore.c_str(), 1);
  } else {
    ::unsetenv("TACTEX_DATA_DIR");
  }
}

}  // namespace
}  // namespace tactex::model
