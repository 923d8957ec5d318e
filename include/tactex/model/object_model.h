#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tactex/geometry/mesh.h"
#include "tactex/geometry/signed_distance_field.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/wrt.h"

namespace tactex::model {

/// Tolerances on the pose error of the final grasp: the goal set G (the paper, III-C.1).
/// The error is the grasp's parameterization ŵ expressed in the frame of the true pose s,
/// s⁻¹ ∘ ŵ; a rotationally symmetric object ignores θ and takes its error in ŵ's frame.
struct GoalRegion {
  double x_m = 0.01;
  double y_m = 0.01;
  double theta_rad = 0.1;

  /// The pose error of grasping at `at` when the object is at `true_pose`.
  static geometry::TablePose Error(const geometry::TablePose& true_pose,
                                   const geometry::TablePose& at, bool symmetric);
  /// Whether grasping at `at` lands in the goal set: each |error| at most its tolerance, an
  /// error of exactly the tolerance (up to 1 nm or 1 nrad of rounding) inside on either sign.
  bool Contains(const geometry::TablePose& true_pose, const geometry::TablePose& at,
                bool symmetric) const;
};

/// What the space a solid object's mesh encloses can weigh per cubic metre, hollows
/// included: from an empty cardboard box of hand size or packaging foam (expanded
/// polystyrene, 10 to 30 kg/m^3) to osmium, the densest element (22,590 kg/m^3, CRC Handbook
/// of Chemistry and Physics). Outside it the mass or the mesh's unit is wrong, and MuJoCo
/// flings a can of 10 mg across the room (docs/objects.md, "Physics that is refused").
inline constexpr double kMinDensityKgpm3 = 10.0;
inline constexpr double kMaxDensityKgpm3 = 23000.0;
/// Coefficients of sliding friction of real material pairs: from 0.01 for lubricated
/// cartilage (synovial joints; 0.04 for PTFE on PTFE) in Serway and Beichner, Physics for
/// Scientists and Engineers, 5th ed., Table 5.2, to 1 to 2 for rubber on dry surfaces
/// (Wikipedia, "Friction", coefficient of friction).
inline constexpr double kMinFriction = 0.01;
inline constexpr double kMaxFriction = 2.0;
/// The object–table friction when object.yaml gives none: common materials on a dry wooden
/// or laminate table top, hard plastic on dry wood 0.4, wood on wood 0.25 to 0.5 and metal on
/// wood 0.2 to 0.6 (static, Engineering ToolBox's table; 0.5 static and 0.3 kinetic for both
/// in S. A. Hill's table). docs/objects.md lists the sources.
inline constexpr double kDefaultTableFriction = 0.4;

/// Everything tactex knows of one object, read from `<dir>/object.yaml`: the estimator's
/// mesh in the object frame (z up, resting on z = 0), the convex parts the simulator
/// collides, physical properties, the goal region and the WRT set. Immutable once loaded.
struct ObjectModel {
  std::string name;
  std::string description;
  std::filesystem::path directory;
  geometry::TriangleMesh mesh;
  std::vector<geometry::TriangleMesh> convex_parts;
  double mass_kg = 0.0;
  /// Coefficient of sliding friction between the hand's rubber-padded surfaces and the
  /// object's (the simulator's hand–object contacts; docs/objects.md).
  double friction = 0.8;
  /// Coefficient of sliding friction between the object and the table (the simulator's
  /// object–table contacts), kDefaultTableFriction unless object.yaml says otherwise.
  double table_friction = kDefaultTableFriction;
  bool symmetric = false;  ///< Rotationally symmetric about z: θ is ignored.
  Eigen::Vector3d center_of_mass = Eigen::Vector3d::Zero();  ///< Object frame, metres.
  std::string goal_wrt;
  GoalRegion goal_region;
  std::vector<Wrt> wrts;

  /// The WRT of that name. @throws tactex::Error listing the valid names.
  const Wrt& FindWrt(const std::string& wrt_name) const;
  const Wrt& goal() const { return FindWrt(goal_wrt); }
  /// Half the largest horizontal extent of the mesh, metres.
  double horizontal_radius_m() const;
};

/// Reads `<directory>/object.yaml` and the meshes it names, in named steps: the file's
/// fields (as ReadObjectFields), then the meshes and convex parts (moved by mesh_offset_m),
/// the checks between them (the object rests on the table; the parts span and cover the
/// mesh), the density mass_kg gives the mesh's volume, and the centre of mass.
/// @throws tactex::Error naming the file, line and field for malformed YAML, missing or
/// invalid meshes, unknown WRT kinds, a goal naming no WRT, non-positive tolerances, or
/// implausible physics: a friction or table_friction outside [0.01, 2] or a density outside
/// [10, 23000] kg/m^3 (docs/objects.md, "Physics that is refused").
ObjectModel LoadObject(const std::filesystem::path& directory);

/// The first steps of LoadObject alone: every field of `<directory>/object.yaml` that can be
/// checked without the meshes (name, description, mass_kg, friction, table_friction,
/// symmetric, goal, wrts), with the same messages; mesh, convex_parts, mesh_offset_m and
/// center_of_mass are neither read nor checked, and the model's meshes stay empty. For a quick
/// check of the file itself (the object_yaml fuzz target).
/// @throws tactex::Error as LoadObject, for the fields it reads.
ObjectModel ReadObjectFields(const std::filesystem::path& directory);

/// The objects found in a list of folders, each a folder with an `object.yaml`.
class ObjectLibrary {
 public:
  /// Scans `roots` (later roots shadow earlier ones of the same name).
  explicit ObjectLibrary(std::vector<std::filesystem::path> roots);
  /// The shipped objects in `data/objects`.
  static ObjectLibrary Default();
  /// The objects of a data folder, `data_dir/objects`, then those of `extra_roots` (the
  /// CLI's and the Python module's --path folders), which shadow them.
  /// @throws tactex::Error as the constructor, naming a root that is not a folder.
  static ObjectLibrary InDataDir(const std::filesystem::path& data_dir,
                                 const std::vector<std::filesystem::path>& extra_roots);

  std::vector<std::string> names() const;  ///< Sorted.
  /// @throws tactex::Error listing the valid names when `name` is unknown.
  ObjectModel Load(const std::string& name) const;

 private:
  std::vector<std::pair<std::string, std::filesystem::path>> entries_;
};

/// The source tree's `data/` (hands, objects), as compiled in. The library reads no
/// environment: the CLI lets TACTEX_DATA_DIR override this and passes folders in.
std::filesystem::path SourceDataDir();

/// The data folder (hands, objects) from the value of the environment variable
/// TACTEX_DATA_DIR (empty when unset), which the caller reads: that folder, else
/// SourceDataDir().
std::filesystem::path DefaultDataDir(std::string_view tactex_data_dir);

}  // namespace tactex::model
