#include "tactex/geometry/convex_decomposition.h"

#include <HACD/hacdHACD.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <utility>

#include "tactex/common/error.h"

namespace tactex::geometry {
namespace {

// HACD scales the mesh so that its bounding box's diagonal is 2 × this (its default), and
// measures concavity in those units.
constexpr double kHacdScale = 1000.0;
// Parts whose hull encloses less than this (1 mm³) are flat patches MuJoCo cannot collide.
constexpr double kSmallestPartM3 = 1e-9;

// One HACD run at `concavity_m`: the hulls of its clusters, outward, flat ones left out.
std::vector<TriangleMesh> RunHacd(const TriangleMesh& mesh, double concavity_m) {
  std::vector<HACD::Vec3<HACD::Real>> points;
  points.reserve(mesh.vertices.size());
  for (const Eigen::Vector3d& v : mesh.vertices) points.emplace_back(v.x(), v.y(), v.z());
  std::vector<HACD::Vec3<long>> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  const double diagonal_m = (mesh.max_corner() - mesh.min_corner()).norm();

  HACD::HACD hacd;
  hacd.SetPoints(points.data());
  hacd.SetNPoints(points.size());
  hacd.SetTriangles(triangles.data());
  hacd.SetNTriangles(triangles.size());
  hacd.SetScaleFactor(kHacdScale);
  hacd.SetConcavity(concavity_m * 2.0 * kHacdScale / diagonal_m);
  // One part for a convex mesh (HACD's default keeps at least 3).
  hacd.SetNClusters(1);
  // Concavity alone decides the merges: compactness (α) and volume (β) would split a long
  // convex part for its shape alone.
  hacd.SetCompacityWeight(0.0001);
  hacd.SetVolumeWeight(0.0);
  // The points behind each face (a cup's far wall seen from its inside) count toward
  // concavity, so that a cluster does not close over a cavity; face centres too, so that
  // large flat triangles are measured.
  hacd.SetAddExtraDistPoints(true);
  hacd.SetAddFacesPoints(true);
  hacd.SetAddNeighboursDistPoints(false);
  // Full hulls: a hull cut to a vertex budget would no longer cover its triangles.
  if (!hacd.Compute(/*fullCH=*/true)) TACTEX_THROW("convex decomposition: HACD failed");

  std::vector<TriangleMesh> parts;
  for (size_t c = 0; c < hacd.GetNClusters(); ++c) {
    std::vector<HACD::Vec3<HACD::Real>> hull_points(hacd.GetNPointsCH(c));
    std::vector<HACD::Vec3<long>> hull_triangles(hacd.GetNTrianglesCH(c));
    if (hull_points.empty() || hull_triangles.empty()) continue;
    hacd.GetCH(c, hull_points.data(), hull_triangles.data());
    TriangleMesh part;
    for (auto& p : hull_points) part.vertices.emplace_back(p.X(), p.Y(), p.Z());
    for (auto& t : hull_triangles) {
      part.triangles.emplace_back(static_cast<int>(t.X()), static_cast<int>(t.Y()),
                                  static_cast<int>(t.Z()));
    }
    const double volume = part.Volume();
    if (std::abs(volume) < kSmallestPartM3) continue;
    if (volume < 0.0) {
      for (Eigen::Vector3i& t : part.triangles) std::swap(t[1], t[2]);
    }
    parts.push_back(std::move(part));
  }
  return parts;
}

}  // namespace

void ConvexDecompositionOptions::Validate() const {
  if (!(concavity_m > 0.0 && concavity_m < 1.0)) {
    TACTEX_THROW("convex decomposition: concavity_m must be in (0, 1) m, got " << concavity_m);
  }
  if (max_parts < 1) {
    TACTEX_THROW("convex decomposition: max_parts must be >= 1, got " << max_parts);
  }
  if (max_attempts < 1) {
    TACTEX_THROW("convex decomposition: max_attempts must be >= 1, got " << max_attempts);
  }
}

ConvexDecomposition DecomposeConvex(const TriangleMesh& mesh,
                                    const ConvexDecompositionOptions& options) {
  options.Validate();
  if (mesh.triangles.empty()) TACTEX_THROW("convex decomposition: the mesh has no triangles");
  const auto start = std::chrono::steady_clock::now();
  ConvexDecomposition result;
  double concavity_m = options.concavity_m;
  for (int attempt = 1; attempt <= options.max_attempts; ++attempt) {
    result.parts = RunHacd(mesh, concavity_m);
    result.concavity_m = concavity_m;
    result.attempts = attempt;
    if (static_cast<int>(result.parts.size()) <= options.max_parts) break;
    concavity_m *= 2.0;
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (result.parts.empty()) {
    TACTEX_THROW("convex decomposition: HACD gave no part of non-zero volume; is the mesh closed?");
  }
  return result;
}

int CountOpenEdges(const TriangleMesh& mesh) {
  // Vertices within 1 µm are one: a file may repeat them per face.
  std::map<std::array<long long, 3>, int> index_of;
  std::vector<int> welded(mesh.vertices.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3d& v = mesh.vertices[i];
    const std::array<long long, 3> key = {std::llround(v.x() * 1e6), std::llround(v.y() * 1e6),
                                          std::llround(v.z() * 1e6)};
    welded[i] = index_of.emplace(key, static_cast<int>(index_of.size())).first->second;
  }
  std::map<std::pair<int, int>, int> uses;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = welded[t[k]];
      const int b = welded[t[(k + 1) % 3]];
      if (a == b) continue;
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  return static_cast<int>(
      std::count_if(uses.begin(), uses.end(), [](const auto& edge) { return edge.second != 2; }));
}

}  // namespace tactex::geometry
