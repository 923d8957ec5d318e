#pragma once

// Objects built in code: analytic shapes whose faces are known exactly.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "tactex/geometry/mesh.h"
#include "tactex/geometry/signed_distance_field.h"
#include "tactex/model/object_model.h"
#include "testing/paths.h"

namespace tactex::testing {

/// A closed box mesh centred on (0, 0, half.z) so that it rests on z = 0.
inline geometry::TriangleMesh BoxMesh(const Eigen::Vector3d& half) {
  geometry::TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.emplace_back((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(),
                               (i & 4) ? 2.0 * half.z() : 0.0);
  }
  // Counter-clockwise seen from outside.
  mesh.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                    {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return mesh;
}

/// The exact signed distance from `p` (object frame) to the box of BoxMesh(half), negative
/// inside.
inline double BoxDistance(const Eigen::Vector3d& half, const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = (p - Eigen::Vector3d(0, 0, half.z())).cwiseAbs() - half;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

/// A box object of the given half extents and mass, with one guarded WRT per waypoint list.
inline model::ObjectModel BoxObject(const std::string& name, const Eigen::Vector3d& half,
                                    double mass_kg) {
  model::ObjectModel object;
  object.name = name;
  object.mesh = BoxMesh(half);
  object.convex_parts = {object.mesh};
  object.mass_kg = mass_kg;
  object.friction = 1.0;
  object.center_of_mass = Eigen::Vector3d(0, 0, half.z());
  return object;
}

/// An object built in code and its signed distance field.
struct ObjectScene {
  model::ObjectModel object;
  geometry::SignedDistanceField sdf;
};

/// BoxObject(name, half, 0.5 kg) and its SDF at the default SdfOptions (2.5 mm voxels, 3 cm
/// padding), made once per test process and per (half extents, name). The SDF comes from the
/// build tree's cache (CachedSdf, keyed by the mesh's content), as the shipped objects' do:
/// ctest runs every case in a process of its own, and building it there cost each case of the
/// observation model, filter and simulator tests 6-8 s under the sanitizers (0.3 s in
/// Release); the build itself is tested in SignedDistanceFieldTest, the cache in SdfCacheTest.
inline const ObjectScene& BoxScene(const Eigen::Vector3d& half,
                                   const std::string& name = "test_box") {
  static std::mutex mutex;
  static auto* scenes =
      new std::map<std::pair<std::array<double, 3>, std::string>, std::unique_ptr<ObjectScene>>;
  const std::lock_guard<std::mutex> lock(mutex);
  std::unique_ptr<ObjectScene>& scene = (*scenes)[{{half.x(), half.y(), half.z()}, name}];
  if (!scene) {
    model::ObjectModel object = BoxObject(name, half, 0.5);
    geometry::SignedDistanceField sdf = CachedSdf(object.mesh);
    scene = std::make_unique<ObjectScene>(ObjectScene{std::move(object), std::move(sdf)});
  }
  return *scene;
}

/// A WRT of one straight guarded move from `from` to `to` (palm positions in the object
/// frame) with the given approach and finger-3 directions.
inline model::Wrt StraightWrt(const std::string& name, const Eigen::Vector3d& from,
                              const Eigen::Vector3d& to, const Eigen::Vector3d& approach,
                              const Eigen::Vector3d& finger3, double spread_rad = 0.0,
                              double preshape_flex_rad = 0.0) {
  model::Wrt wrt;
  wrt.name = name;
  wrt.kind = model::WrtKind::kInfo;
  wrt.spread_rad = spread_rad;
  wrt.preshape_flex_rad = preshape_flex_rad;
  wrt.waypoints = {model::HandPoseFromApproach(from, approach, finger3),
                   model::HandPoseFromApproach(to, approach, finger3)};
  return wrt;
}

}  // namespace tactex::testing
