#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "tactex/experiment/suite.h"
#include "tactex/geometry/mesh.h"
#include "tactex/model/object_model.h"
#include "tactex/model/wrt.h"

namespace tactex::experiment {

/// How a mesh file is put into the object frame (docs/objects.md, "Frames and units"): turned
/// about z so that its longer horizontal side lies along x, then moved so that it rests on
/// z = 0 with its footprint's centre at the origin. object.yaml's mesh_rotation_deg and
/// mesh_offset_m.
struct MeshPlacement {
  double rotation_z_deg = 0.0;  ///< 0 or 90.
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
};

/// The placement of a mesh given in its file's frame, z up, in metres.
MeshPlacement PlaceOnTable(const geometry::TriangleMesh& mesh);

/// `mesh` turned and moved by `placement`, as LoadObject reads it.
geometry::TriangleMesh ApplyPlacement(const geometry::TriangleMesh& mesh,
                                      const MeshPlacement& placement);

/// The goal grasps `tactex synthesize` tries on a placed mesh (object frame), each a WRT of
/// kind goal named by what it is ("top_y_s12": top-down across y, spread 12°; "side_z55":
/// from −y at z = 55 mm): top-down pinches across y and across x at spreads 0° and 12°, a
/// top-down grasp at spread 90° (fingers 1 and 2 facing across x), and side grasps from −y at
/// 50% and 70% of the height, each only where the open hand fits around the object. Their
/// waypoints follow docs/objects.md, "Writing waypoints": the first 5 cm clear of the mesh
/// with the fingertips, the last with the knuckles 5 mm short of the surface (side) or the
/// palm 9 cm above the top and the fingertips at least 1 cm above the table (top-down).
std::vector<model::Wrt> SampleGoalGrasps(const geometry::TriangleMesh& placed_mesh);

/// What goes into a synthesized object.yaml.
struct SynthesizedObject {
  std::string name;
  std::string description;
  std::string mesh_file;          ///< Relative to the object's folder.
  std::string convex_parts_file;  ///< Relative to the object's folder.
  MeshPlacement placement;
  double mass_kg = 0.0;
  double friction = 0.8;
  std::vector<model::Wrt> wrts;  ///< The goal first.
  model::GoalRegion tolerance;
  std::string tolerance_comment;  ///< After the tolerance line, e.g. how it was measured.
};

/// The object.yaml text of `object` (symmetric false; every field LoadObject reads back).
std::string ObjectYaml(const SynthesizedObject& object);

/// How goal grasp candidates are screened: each aimed `trials` times with errors drawn
/// uniformly within ±`error` (the low prior's σ: 1 cm, 1 cm, 3°) from where the object
/// settled, the object's true pose drawn from the high prior, then lifted.
struct GraspScreenOptions {
  int trials = 24;
  geometry::TablePose error{0.01, 0.01, 0.05235987755982988};  // 3°
  uint64_t seed = 1;
};

/// The screening trials of `object` (calibration trials with a chosen error,
/// "synthesize/<object>/screen/<repetition>"), each's error drawn from its own seed.
std::vector<Trial> GraspScreenTrials(const std::string& object, const GraspScreenOptions& options);

}  // namespace tactex::experiment
