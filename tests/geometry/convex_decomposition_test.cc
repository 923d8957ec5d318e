#include "tactex/geometry/convex_decomposition.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "tactex/common/error.h"
#include "tactex/model/object_model.h"
#include "testing/expect_throws_message.h"
#include "testing/temp_dir.h"

namespace tactex::geometry {
namespace {

namespace fs = std::filesystem;

const fs::path kDataDir = TACTEX_DATA_DIR;

// How far the part's farthest vertex lies outside the plane of one of its faces (0 for a
// convex part with outward faces).
double Dent(const TriangleMesh& part) {
  double worst = 0.0;
  for (int i = 0; i < static_cast<int>(part.triangles.size()); ++i) {
    const Eigen::Vector3d normal = part.TriangleNormal(i);
    if (normal.squaredNorm() < 0.5) continue;
    const Eigen::Vector3d& on_face = part.vertices[part.triangles[i][0]];
    for (const Eigen::Vector3d& v : part.vertices) {
      worst = std::max(worst, normal.dot(v - on_face));
    }
  }
  return worst;
}

// How far `point` lies outside the convex part (negative inside).
double Outside(const Eigen::Vector3d& point, const TriangleMesh& part) {
  double outside = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < static_cast<int>(part.triangles.size()); ++i) {
    const Eigen::Vector3d normal = part.TriangleNormal(i);
    if (normal.squaredNorm() < 0.5) continue;
    outside = std::max(outside, normal.dot(point - part.vertices[part.triangles[i][0]]));
  }
  return outside;
}

// The largest distance of a mesh vertex or triangle centre outside every part.
double Uncovered(const TriangleMesh& mesh, const std::vector<TriangleMesh>& parts) {
  std::vector<Eigen::Vector3d> points = mesh.vertices;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    points.push_back((mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.0);
  }
  double worst = 0.0;
  for (const Eigen::Vector3d& p : points) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const TriangleMesh& part : parts) nearest = std::min(nearest, Outside(p, part));
    worst = std::max(worst, nearest);
  }
  return worst;
}

// The can's object.yaml with its convex parts replaced by `parts_file`: LoadObject then runs
// the loader's own convexity and coverage checks on them.
void LoadCanWithParts(const fs::path& parts_file, const fs::path& folder) {
  fs::create_directories(folder);
  std::ifstream in(kDataDir / "objects/can/object.yaml");
  std::ofstream out(folder / "object.yaml");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("mesh:", 0) == 0) line = "mesh: " + (kDataDir / "objects/can/mesh.obj").string();
    if (line.rfind("convex_parts:", 0) == 0) line = "convex_parts: " + parts_file.string();
    if (line.rfind("name:", 0) == 0) line = "name: " + folder.filename().string();
    out << line << "\n";
  }
  out.close();
  model::LoadObject(folder);
}

TEST(ConvexDecompositionTest, TheCanIsOneConvexPartThatCoversItAndPassesTheLoader) {
  const TriangleMesh can = LoadMesh(kDataDir / "objects/can/mesh.obj");
  const ConvexDecomposition decomposition = DecomposeConvex(can, ConvexDecompositionOptions{});
  ASSERT_EQ(decomposition.parts.size(), 1u);
  EXPECT_GT(decomposition.parts[0].Volume(), 0.0) << "faces must point outward";
  EXPECT_LE(Dent(decomposition.parts[0]), 1e-6);
  EXPECT_LE(Uncovered(can, decomposition.parts), 1e-6);
  const testing::TempDir dir;
  WriteObj(decomposition.parts, dir.path() / "parts.obj");
  EXPECT_NO_THROW(LoadCanWithParts(dir.path() / "parts.obj", dir.path() / "hacd_can"));
}

TEST(ConvexDecompositionTest, TheCupSplitsIntoConvexPartsThatCoverIt) {
  // A hollow cylinder with a handle: a single hull would fill its inside.
  const TriangleMesh cup = LoadMesh(kDataDir / "objects/cup/mesh.obj");
  const ConvexDecompositionOptions options;
  const ConvexDecomposition decomposition = DecomposeConvex(cup, options);
  EXPECT_GT(decomposition.parts.size(), 4u);
  EXPECT_LE(static_cast<int>(decomposition.parts.size()), options.max_parts);
  for (size_t k = 0; k < decomposition.parts.size(); ++k) {
    EXPECT_GT(decomposition.parts[k].Volume(), 0.0) << "part " << k;
    EXPECT_LE(Dent(decomposition.parts[k]), 1e-6) << "part " << k;
  }
  EXPECT_LE(Uncovered(cup, decomposition.parts), 1e-6);
  // The cup's inside stays open: its centre at mid-height is in no part.
  const Eigen::Vector3d inside(0.0, 0.0, 0.05);
  for (const TriangleMesh& part : decomposition.parts) EXPECT_GT(Outside(inside, part), 0.01);
}

TEST(ConvexDecompositionTest, RefusesBadOptions) {
  const TriangleMesh can = LoadMesh(kDataDir / "objects/can/mesh.obj");
  EXPECT_THROWS_MESSAGE(DecomposeConvex(can, {.concavity_m = 0.0}), Error, "concavity_m", "got 0");
  EXPECT_THROWS_MESSAGE(DecomposeConvex(can, {.max_parts = 0}), Error, "max_parts", "got 0");
  EXPECT_THROWS_MESSAGE(DecomposeConvex(TriangleMesh{}, {}), Error, "no triangles");
}

TEST(ConvexDecompositionTest, CountsTheEdgesOfAHole) {
  // A unit cube of 12 triangles is closed; without its top's two triangles, the top's four
  // edges are open.
  TriangleMesh cube;
  for (int i = 0; i < 8; ++i) cube.vertices.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  cube.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                    {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  EXPECT_EQ(CountOpenEdges(cube), 0);
  TriangleMesh open = cube;
  open.triangles.erase(open.triangles.begin() + 2, open.triangles.begin() + 4);
  EXPECT_EQ(CountOpenEdges(open), 4);
  // Repeated vertices (a file that lists them per face) are welded first.
  TriangleMesh unwelded;
  for (const Eigen::Vector3i& t : cube.triangles) {
    const int base = static_cast<int>(unwelded.vertices.size());
    for (int k = 0; k < 3; ++k) unwelded.vertices.push_back(cube.vertices[t[k]]);
    unwelded.triangles.emplace_back(base, base + 1, base + 2);
  }
  EXPECT_EQ(CountOpenEdges(unwelded), 0);
}

}  // namespace
}  // namespace tactex::geometry
