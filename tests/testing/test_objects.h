#pragma once

// Objects built in code for world tests: analytic shapes whose faces are known exactly.

#include <string>

#include "tactex/geometry/mesh.h"
#include "tactex/model/object_model.h"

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
