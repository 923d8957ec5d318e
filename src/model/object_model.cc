#include "tactex/model/object_model.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <system_error>
#include <utility>

#include "tactex/common/error.h"

namespace tactex::model {
namespace {

using geometry::DegToRad;
using geometry::kPi;

std::string JoinNames(const std::vector<std::string>& names) {
  std::string joined;
  for (const std::string& name : names) {
    if (!joined.empty()) joined += ", ";
    joined += name;
  }
  return joined;
}

// ":<line>" for a place in the file (yaml-cpp counts lines from 0), or nothing when yaml-cpp
// does not know the place.
std::string Line(const YAML::Mark& mark) {
  return mark.is_null() ? std::string() : ":" + std::to_string(mark.line + 1);
}

// The file being read: every message starts with "<file>:<line>: ".
class Source {
 public:
  explicit Source(std::filesystem::path file) : file_(std::move(file)) {}

  const std::filesystem::path& file() const { return file_; }

  // "<file>:<line>" for a node parsed from the file.
  std::string Where(const YAML::Node& node) const {
    return file_.string() + Line(node.IsDefined() ? node.Mark() : YAML::Mark::null_mark());
  }

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& message) const {
    TACTEX_THROW(Where(node) << ": " << message);
  }

 private:
  std::filesystem::path file_;
};

// One YAML mapping, read with its keys checked: duplicates and unknown keys are errors (a
// typo must not be silently ignored), and a missing required key names the map.
class MapReader {
 public:
  MapReader(const Source& source, const YAML::Node& node, std::string path,
            std::vector<std::string> valid_keys)
      : source_(source), node_(node), path_(std::move(path)) {
    if (!node.IsMap()) {
      source_.Fail(node, (path_.empty() ? std::string("the file") : path_) +
                             " must be a mapping of fields (key: value)");
    }
    for (const auto& entry : node) {
      const YAML::Node& key = entry.first;
      if (!key.IsScalar()) source_.Fail(key, Prefix() + "keys must be plain names");
      const std::string name = key.Scalar();
      if (std::find(valid_keys.begin(), valid_keys.end(), name) == valid_keys.end()) {
        source_.Fail(key, "unknown field '" + name + "'" +
                              (path_.empty() ? std::string() : " in " + path_) +
                              "; valid: " + JoinNames(valid_keys));
      }
      if (!fields_.emplace(name, std::make_pair(key, entry.second)).second) {
        source_.Fail(key, "duplicate field '" + Path(name) + "'");
      }
    }
  }

  bool Has(const std::string& key) const { return fields_.count(key) > 0; }

  // The value of `key`. @throws when it is absent.
  YAML::Node Required(const std::string& key) const {
    const auto it = fields_.find(key);
    if (it == fields_.end()) {
      source_.Fail(node_, "missing required field '" + Path(key) + "'");
    }
    return it->second.second;
  }

  // The full path of a field of this map, e.g. "goal.tolerance.x".
  std::string Path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

 private:
  std::string Prefix() const { return path_.empty() ? std::string() : path_ + ": "; }

  const Source& source_;
  YAML::Node node_;
  std::string path_;
  std::map<std::string, std::pair<YAML::Node, YAML::Node>> fields_;
};

std::string ScalarText(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "nothing";
}

std::string FormatNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// "[0.04, 0, 0.155]", as the vector would be written in the YAML file.
std::string FormatVector(const Eigen::Vector3d& v) {
  return "[" + FormatNumber(v.x()) + ", " + FormatNumber(v.y()) + ", " + FormatNumber(v.z()) + "]";
}

double ReadNumber(const Source& source, const YAML::Node& node, const std::string& path) {
  double value = 0.0;
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, value)) {
    source.Fail(node, path + " must be a number, got " + ScalarText(node));
  }
  if (!std::isfinite(value)) {
    source.Fail(node, path + " must be finite, got " + node.Scalar());
  }
  return value;
}

double ReadPositive(const Source& source, const YAML::Node& node, const std::string& path) {
  const double value = ReadNumber(source, node, path);
  if (!(value > 0.0)) source.Fail(node, path + " must be > 0, got " + FormatNumber(value));
  return value;
}

double ReadInRange(const Source& source, const YAML::Node& node, const std::string& path,
                   double low, double high, const char* unit) {
  const double value = ReadNumber(source, node, path);
  if (value < low || value > high) {
    source.Fail(node, path + " must be in [" + FormatNumber(low) + ", " + FormatNumber(high) +
                          "] " + unit + ", got " + FormatNumber(value));
  }
  return value;
}

std::string ReadString(const Source& source, const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) source.Fail(node, path + " must be text, got " + ScalarText(node));
  return node.Scalar();
}

std::string ReadName(const Source& source, const YAML::Node& node, const std::string& path) {
  const std::string name = ReadString(source, node, path);
  if (name.empty()) source.Fail(node, path + " must not be empty");
  return name;
}

bool ReadBool(const Source& source, const YAML::Node& node, const std::string& path) {
  bool value = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) {
    source.Fail(node, path + " must be true or false, got " + ScalarText(node));
  }
  return value;
}

Eigen::Vector3d ReadVector3(const Source& source, const YAML::Node& node, const std::string& path) {
  if (!node.IsSequence() || node.size() != 3) {
    source.Fail(
        node, path + " must be a list of three numbers [x, y, z], got " +
                  (node.IsSequence() ? std::to_string(node.size()) + " items" : ScalarText(node)));
  }
  Eigen::Vector3d value;
  for (int i = 0; i < 3; ++i) {
    value[i] = ReadNumber(source, node[i], path + "[" + std::to_string(i) + "]");
  }
  return value;
}

// A mesh file named relative to the object's folder, loaded by `load` with the failure
// reworded to name the YAML line that asked for it.
template <typename Loader>
auto LoadNamedMesh(const Source& source, const YAML::Node& node, const std::string& path,
                   const std::filesystem::path& directory, Loader load) {
  const std::string name = ReadName(source, node, path);
  const std::filesystem::path file = directory / name;
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error)) {
    source.Fail(node, path + ": file '" + name + "' not found (looked for " + file.string() + ")");
  }
  try {
    return load(file);
  } catch (const Error& e) {
    source.Fail(node, path + ": " + e.what());
  }
}

std::optional<WrtKind> ParseKind(const std::string& text) {
  for (WrtKind kind : {WrtKind::kGoal, WrtKind::kInfo, WrtKind::kReorient}) {
    if (text == WrtKindName(kind)) return kind;
  }
  return std::nullopt;
}

Eigen::Isometry3d ReadWaypoint(const Source& source, const YAML::Node& node,
                               const std::string& path) {
  const MapReader map(source, node, path, {"position", "approach", "finger3"});
  const Eigen::Vector3d position =
      ReadVector3(source, map.Required("position"), map.Path("position"));
  const Eigen::Vector3d approach =
      ReadVector3(source, map.Required("approach"), map.Path("approach"));
  const Eigen::Vector3d finger3 = ReadVector3(source, map.Required("finger3"), map.Path("finger3"));
  // The object frame's z = 0 is the table top: a palm centre under it is a typo.
  if (position.z() < 0.0) {
    source.Fail(map.Required("position"),
                map.Path("position") + " is below the table (z = " + FormatNumber(position.z()) +
                    " m); the palm centre must have z >= 0");
  }
  try {
    return HandPoseFromApproach(position, approach, finger3);
  } catch (const Error& e) {
    source.Fail(node, path + ": " + e.what());
  }
}

Wrt ReadWrt(const Source& source, const YAML::Node& node, const std::string& path) {
  const MapReader map(source, node, path,
                      {"name", "kind", "description", "cost", "spread_deg", "preshape_flex_deg",
                       "close_fingers", "waypoints", "reorient_deg", "reorient_lift_m"});
  Wrt wrt;
  wrt.name = ReadName(source, map.Required("name"), map.Path("name"));
  const YAML::Node kind_node = map.Required("kind");
  const std::string kind_text = ReadString(source, kind_node, map.Path("kind"));
  const std::optional<WrtKind> kind = ParseKind(kind_text);
  if (!kind) {
    source.Fail(kind_node,
                map.Path("kind") + " must be goal, info or reorient, got '" + kind_text + "'");
  }
  wrt.kind = *kind;
  if (map.Has("description")) {
    wrt.description = ReadString(source, map.Required("description"), map.Path("description"));
  }
  if (map.Has("cost")) wrt.cost = ReadPositive(source, map.Required("cost"), map.Path("cost"));
  if (map.Has("spread_deg")) {
    wrt.spread_rad = DegToRad(
        ReadInRange(source, map.Required("spread_deg"), map.Path("spread_deg"), 0.0, 180.0, "deg"));
  }
  if (map.Has("preshape_flex_deg")) {
    wrt.preshape_flex_rad = DegToRad(ReadInRange(source, map.Required("preshape_flex_deg"),
                                                 map.Path("preshape_flex_deg"), 0.0, 140.0, "deg"));
  }

  if (map.Has("close_fingers")) {
    const YAML::Node close = map.Required("close_fingers");
    wrt.close_fingers = ReadBool(source, close, map.Path("close_fingers"));
    // A goal WRT grasps and a re-orientation carries: both need their fingers closed.
    if (!wrt.close_fingers && wrt.kind != WrtKind::kInfo) {
      source.Fail(close, map.Path("close_fingers") + ": false is only valid for kind info (this "
                                                     "WRT is kind " + kind_text + ")");
    }
  }

  // Only a re-orientation carries the object: its turn is required, and elsewhere a turn is
  // a mistake (most likely a wrong kind), not something to ignore.
  for (const char* key : {"reorient_deg", "reorient_lift_m"}) {
    if (wrt.kind != WrtKind::kReorient && map.Has(key)) {
      const std::string message =
          map.Path(key) + " is only valid for kind reorient (this WRT is kind " + kind_text + ")";
      source.Fail(map.Required(key), message);
    }
  }
  if (wrt.kind == WrtKind::kReorient) {
    const YAML::Node turn = map.Required("reorient_deg");
    const double turn_deg =
        ReadInRange(source, turn, map.Path("reorient_deg"), -180.0, 180.0, "deg");
    if (turn_deg == 0.0) source.Fail(turn, map.Path("reorient_deg") + " must not be 0");
    wrt.reorient_rad = DegToRad(turn_deg);
    if (map.Has("reorient_lift_m")) {
      const YAML::Node lift = map.Required("reorient_lift_m");
      wrt.reorient_lift_m = ReadPositive(source, lift, map.Path("reorient_lift_m"));
      if (wrt.reorient_lift_m > 0.3) {
        source.Fail(lift, map.Path("reorient_lift_m") + " must be at most 0.3 m, got " +
                              FormatNumber(wrt.reorient_lift_m));
      }
    }
  }

  const YAML::Node waypoints = map.Required("waypoints");
  if (!waypoints.IsSequence() || waypoints.size() == 0) {
    source.Fail(waypoints, map.Path("waypoints") +
                               " must be a list of at least one waypoint {position, approach, "
                               "finger3}");
  }
  for (size_t i = 0; i < waypoints.size(); ++i) {
    wrt.waypoints.push_back(
        ReadWaypoint(source, waypoints[i], map.Path("waypoints") + "[" + std::to_string(i) + "]"));
  }
  return wrt;
}

Eigen::Vector3d MinCorner(const std::vector<geometry::TriangleMesh>& parts) {
  Eigen::Vector3d corner = parts.front().min_corner();
  for (const auto& part : parts) corner = corner.cwiseMin(part.min_corner());
  return corner;
}

Eigen::Vector3d MaxCorner(const std::vector<geometry::TriangleMesh>& parts) {
  Eigen::Vector3d corner = parts.front().max_corner();
  for (const auto& part : parts) corner = corner.cwiseMax(part.max_corner());
  return corner;
}

// The planes of a convex polytope's faces: each face's unit outward normal and a point on it.
// Degenerate triangles have no plane and are left out.
struct FacePlanes {
  std::vector<Eigen::Vector3d> normals;
  std::vector<Eigen::Vector3d> points;
};

FacePlanes PlanesOf(const geometry::TriangleMesh& part) {
  FacePlanes planes;
  for (int i = 0; i < static_cast<int>(part.triangles.size()); ++i) {
    const Eigen::Vector3d normal = part.TriangleNormal(i);
    if (normal.squaredNorm() < 0.5) continue;  // degenerate triangle: no plane
    planes.normals.push_back(normal);
    planes.points.push_back(part.vertices[part.triangles[i][0]]);
  }
  return planes;
}

// How far `point` lies outside the convex polytope of `planes`: the largest signed distance
// to the planes of its faces (negative inside). Outside, this is a lower bound of the true
// distance and exact near a face, which is all a coverage check needs.
double OutsideConvexPart(const Eigen::Vector3d& point, const FacePlanes& planes) {
  double outside = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < planes.normals.size(); ++i) {
    outside = std::max(outside, planes.normals[i].dot(point - planes.points[i]));
  }
  return outside;
}

// How far the part's farthest vertex lies outside the plane of one of its faces: 0 for a
// convex part (up to rounding), the depth of its dent for one that is not. Faces are taken
// outward whichever way the file winds them. Stops at the first vertex beyond `enough_m`,
// so that a whole scanned mesh given as one part is refused in milliseconds.
double NonConvexity(const geometry::TriangleMesh& part, double enough_m) {
  FacePlanes planes = PlanesOf(part);
  if (part.Volume() < 0.0) {
    for (Eigen::Vector3d& normal : planes.normals) normal = -normal;
  }
  double worst = 0.0;
  for (size_t i = 0; i < planes.normals.size(); ++i) {
    for (const Eigen::Vector3d& vertex : part.vertices) {
      worst = std::max(worst, planes.normals[i].dot(vertex - planes.points[i]));
      if (worst > enough_m) return worst;
    }
  }
  return worst;
}

// Points on the mesh's surface no farther than `spacing_m` apart: each triangle's
// vertices and a barycentric grid over it.
std::vector<Eigen::Vector3d> SurfaceSamples(const geometry::TriangleMesh& mesh,
                                            double spacing_m) {
  std::vector<Eigen::Vector3d> samples;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d& b = mesh.vertices[t[1]];
    const Eigen::Vector3d& c = mesh.vertices[t[2]];
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / spacing_m)));
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        samples.push_back(a + (static_cast<double>(i) / n) * (b - a) +
                          (static_cast<double>(j) / n) * (c - a));
      }
    }
  }
  return samples;
}

// The points of the mesh's surface that lie farther than `slack_m` outside every convex
// part, and the farthest of them. Sampling the faces, not only the vertices, finds a part
// left out whose corners all touch its neighbours' (a sector of a cup's wall).
struct Coverage {
  size_t samples = 0;
  size_t uncovered = 0;
  Eigen::Vector3d worst = Eigen::Vector3d::Zero();
  double worst_m = 0.0;
};

Coverage CheckCoverage(const geometry::TriangleMesh& mesh,
                       const std::vector<geometry::TriangleMesh>& parts, double slack_m) {
  std::vector<Eigen::Vector3d> part_min, part_max;
  std::vector<FacePlanes> part_planes;
  for (const auto& part : parts) {
    part_min.push_back(part.min_corner());
    part_max.push_back(part.max_corner());
    part_planes.push_back(PlanesOf(part));
  }
  Coverage coverage;
  const std::vector<Eigen::Vector3d> samples = SurfaceSamples(mesh, 0.8 * slack_m);
  coverage.samples = samples.size();
  for (const Eigen::Vector3d& point : samples) {
    double nearest = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < parts.size() && nearest > slack_m; ++k) {
      // Skip parts whose box is already farther than the slack.
      const Eigen::Vector3d gap =
          (part_min[k] - point).cwiseMax(point - part_max[k]).cwiseMax(0.0);
      if (gap.norm() > slack_m) continue;
      nearest = std::min(nearest, OutsideConvexPart(point, part_planes[k]));
    }
    if (nearest > slack_m) {
      ++coverage.uncovered;
      // A point no part's box comes near is at least the slack away.
      const double how_far = std::isfinite(nearest) ? nearest : slack_m;
      if (how_far >= coverage.worst_m) {
        coverage.worst_m = how_far;
        coverage.worst = point;
      }
    }
  }
  return coverage;
}

void Translate(geometry::TriangleMesh* mesh, const Eigen::Vector3d& offset) {
  for (Eigen::Vector3d& vertex : mesh->vertices) vertex += offset;
}

void Rotate(geometry::TriangleMesh* mesh, const Eigen::Matrix3d& rotation) {
  for (Eigen::Vector3d& vertex : mesh->vertices) vertex = rotation * vertex;
}

// The folder's own name, also for "data/objects/can/".
std::string FolderName(const std::filesystem::path& directory) {
  std::filesystem::path normal = directory.lexically_normal();
  if (normal.filename().empty()) normal = normal.parent_path();
  return normal.filename().string();
}

}  // namespace

geometry::TablePose GoalRegion::Error(const geometry::TablePose& true_pose,
                                      const geometry::TablePose& at, bool symmetric) {
  if (!symmetric) return true_pose.Inverse().Compose(at);
  // Any rotation of a symmetric object is the same object: only the offset counts, seen
  // from the grasp's frame.
  const double c = std::cos(at.theta_rad);
  const double s = std::sin(at.theta_rad);
  const double dx = at.x_m - true_pose.x_m;
  const double dy = at.y_m - true_pose.y_m;
  return {c * dx + s * dy, -s * dx + c * dy, 0.0};
}

bool GoalRegion::Contains(const geometry::TablePose& true_pose, const geometry::TablePose& at,
                          bool symmetric) const {
  // An error that is the tolerance up to the rounding of Error's composition is inside, on
  // either sign: 1 nm and 1 nrad are far below anything a grasp can tell apart.
  constexpr double kRounding = 1e-9;
  const geometry::TablePose error = Error(true_pose, at, symmetric);
  return std::abs(error.x_m) <= x_m + kRounding && std::abs(error.y_m) <= y_m + kRounding &&
         (symmetric || std::abs(error.theta_rad) <= theta_rad + kRounding);
}

const Wrt& ObjectModel::FindWrt(const std::string& wrt_name) const {
  std::vector<std::string> names;
  for (const Wrt& wrt : wrts) {
    if (wrt.name == wrt_name) return wrt;
    names.push_back(wrt.name);
  }
  TACTEX_THROW("unknown WRT '" << wrt_name << "' for object '" << name
                               << "'; valid: " << JoinNames(names));
}

double ObjectModel::horizontal_radius_m() const {
  double radius = 0.0;
  for (const Eigen::Vector3d& vertex : mesh.vertices) {
    radius = std::max(radius, std::hypot(vertex.x(), vertex.y()));
  }
  return radius;
}

namespace {

// The file's text, parsed; an empty file is an error of its own.
YAML::Node ReadYamlFile(const Source& source) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(source.file(), error)) {
    TACTEX_THROW(source.file().string() << ": object description not found");
  }
  std::ifstream in(source.file());
  std::stringstream text;
  text << in.rdbuf();
  if (!in) TACTEX_THROW(source.file().string() << ": cannot read the file");

  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    TACTEX_THROW(source.file().string()
                 << Line(e.mark) << ": malformed YAML"
                 << (e.mark.is_null() ? "" : " (column " + std::to_string(e.mark.column + 1) + ")")
                 << ": " << e.msg);
  }
  if (!root.IsDefined() || root.IsNull()) {
    TACTEX_THROW(source.file().string() << ": the file is empty; expected the fields of an object "
                                           "(docs/objects.md)");
  }
  return root;
}

// name, which must be the folder's, and description.
void ReadIdentity(const Source& source, const MapReader& top,
                  const std::filesystem::path& directory, ObjectModel* object) {
  object->name = ReadName(source, top.Required("name"), "name");
  const std::string folder = FolderName(directory);
  if (object->name != folder) {
    source.Fail(top.Required("name"),
                "name '" + object->name + "' must match the object's folder name '" + folder + "'");
  }
  if (top.Has("description")) {
    object->description = ReadString(source, top.Required("description"), "description");
  }
}

// An optional friction coefficient `key`, in [kMinFriction, kMaxFriction]; `value` keeps
// its default when the field is absent.
void ReadFriction(const Source& source, const MapReader& top, const std::string& key,
                  double* value) {
  if (!top.Has(key)) return;
  const YAML::Node node = top.Required(key);
  *value = ReadNumber(source, node, key);
  if (!(*value >= kMinFriction && *value <= kMaxFriction)) {
    source.Fail(node, key + " must be in [" + FormatNumber(kMinFriction) + ", " +
                          FormatNumber(kMaxFriction) +
                          "], the sliding friction coefficients of real materials (lubricated "
                          "joints to rubber), got " +
                          FormatNumber(*value));
  }
}

// mass_kg (its density is judged once the mesh is loaded), friction, table_friction and
// symmetric.
void ReadPhysics(const Source& source, const MapReader& top, ObjectModel* object) {
  object->mass_kg = ReadPositive(source, top.Required("mass_kg"), "mass_kg");
  ReadFriction(source, top, "friction", &object->friction);
  ReadFriction(source, top, "table_friction", &object->table_friction);
  if (top.Has("symmetric")) {
    object->symmetric = ReadBool(source, top.Required("symmetric"), "symmetric");
  }
}

// goal.wrt and the tolerance box on the goal grasp's pose error. Returns goal.wrt's node,
// whose line the checks of the WRT it names point at.
YAML::Node ReadGoal(const Source& source, const MapReader& top, ObjectModel* object) {
  const MapReader goal(source, top.Required("goal"), "goal", {"wrt", "tolerance"});
  const YAML::Node goal_wrt_node = goal.Required("wrt");
  object->goal_wrt = ReadName(source, goal_wrt_node, goal.Path("wrt"));
  const MapReader tolerance(source, goal.Required("tolerance"), goal.Path("tolerance"),
                            {"x", "y", "theta_deg"});
  object->goal_region.x_m = ReadPositive(source, tolerance.Required("x"), tolerance.Path("x"));
  object->goal_region.y_m = ReadPositive(source, tolerance.Required("y"), tolerance.Path("y"));
  if (tolerance.Has("theta_deg") || !object->symmetric) {
    const YAML::Node theta = tolerance.Required("theta_deg");
    const double theta_deg = ReadPositive(source, theta, tolerance.Path("theta_deg"));
    if (theta_deg > 180.0) {
      source.Fail(theta, tolerance.Path("theta_deg") + " must be at most 180, got " +
                             FormatNumber(theta_deg));
    }
    object->goal_region.theta_rad = DegToRad(theta_deg);
  } else {
    object->goal_region.theta_rad = kPi;  // Ignored: the object is symmetric.
  }
  return goal_wrt_node;
}

// wrts, with unique names, and exactly one of kind goal: the one goal.wrt names.
void ReadWrts(const Source& source, const MapReader& top, const YAML::Node& goal_wrt_node,
              ObjectModel* object) {
  const YAML::Node wrts = top.Required("wrts");
  if (!wrts.IsSequence() || wrts.size() == 0) {
    source.Fail(wrts, "wrts must be a list of at least one WRT");
  }
  std::map<std::string, size_t> index_of;
  std::vector<std::string> goal_kind;
  for (size_t i = 0; i < wrts.size(); ++i) {
    const std::string path = "wrts[" + std::to_string(i) + "]";
    Wrt wrt = ReadWrt(source, wrts[i], path);
    if (!index_of.emplace(wrt.name, i).second) {
      source.Fail(wrts[i], path + ".name '" + wrt.name + "' is already used by wrts[" +
                               std::to_string(index_of[wrt.name]) + "]; names must be unique");
    }
    if (wrt.kind == WrtKind::kGoal) goal_kind.push_back(wrt.name);
    object->wrts.push_back(std::move(wrt));
  }
  const auto goal_it = index_of.find(object->goal_wrt);
  if (goal_it == index_of.end()) {
    std::vector<std::string> names;
    for (const Wrt& wrt : object->wrts) names.push_back(wrt.name);
    source.Fail(goal_wrt_node,
                "goal.wrt names no WRT: '" + object->goal_wrt + "'; valid: " + JoinNames(names));
  }
  const Wrt& goal_wrt = object->wrts[goal_it->second];
  if (goal_wrt.kind != WrtKind::kGoal) {
    source.Fail(goal_wrt_node, "goal.wrt '" + object->goal_wrt + "' has kind " +
                                   std::string(WrtKindName(goal_wrt.kind)) +
                                   "; the goal WRT must have kind goal");
  }
  if (goal_kind.size() != 1) {
    source.Fail(wrts, "exactly one WRT must have kind goal (the one goal.wrt names), found " +
                          std::to_string(goal_kind.size()) + ": " + JoinNames(goal_kind));
  }
}

// mesh and convex_parts, relative to the object's folder, both turned by mesh_rotation_deg
// and moved by mesh_offset_m.
void LoadMeshes(const Source& source, const MapReader& top,
                const std::filesystem::path& directory, ObjectModel* object) {
  object->mesh =
      LoadNamedMesh(source, top.Required("mesh"), "mesh", directory,
                    [](const std::filesystem::path& file) { return geometry::LoadMesh(file); });
  object->convex_parts = LoadNamedMesh(
      source, top.Required("convex_parts"), "convex_parts", directory,
      [](const std::filesystem::path& file) { return geometry::LoadMeshParts(file); });
  if (object->convex_parts.empty()) {
    source.Fail(top.Required("convex_parts"), "convex_parts: the file holds no parts");
  }
  // A mesh made in another frame (a scan) is turned, then moved, into the object frame as a
  // whole: x, then y, then z, each about the file's own axis (R = Rz Ry Rx), keeping the
  // faces' winding.
  if (top.Has("mesh_rotation_deg")) {
    const Eigen::Vector3d degrees =
        ReadVector3(source, top.Required("mesh_rotation_deg"), "mesh_rotation_deg");
    const Eigen::Matrix3d rotation =
        (Eigen::AngleAxisd(geometry::DegToRad(degrees.z()), Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(geometry::DegToRad(degrees.y()), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(geometry::DegToRad(degrees.x()), Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    Rotate(&object->mesh, rotation);
    for (auto& part : object->convex_parts) Rotate(&part, rotation);
  }
  if (top.Has("mesh_offset_m")) {
    const Eigen::Vector3d offset =
        ReadVector3(source, top.Required("mesh_offset_m"), "mesh_offset_m");
    Translate(&object->mesh, offset);
    for (auto& part : object->convex_parts) Translate(&part, offset);
  }
}

// The object rests on the table at z = 0: a mesh reaching below it is in another frame (a
// scan's), or rests on another face than the one assumed. A scan's noise of a millimetre is
// tolerated.
void CheckRestsOnTable(const Source& source, const MapReader& top, const ObjectModel& object) {
  constexpr double kBelowTableSlack_m = 0.001;
  if (object.mesh.min_corner().z() < -kBelowTableSlack_m) {
    const double low = object.mesh.min_corner().z();
    source.Fail(top.Required("mesh"),
                "mesh: the object reaches z = " + FormatNumber(low) +
                    " m, below the table (z = 0 is the table top, and the mesh may dip at "
                    "most 1 mm under it); put its resting face on z = 0, or move it up with "
                    "mesh_offset_m: [0, 0, " + FormatNumber(-low) + "]");
  }
}

// The simulator collides the parts and the estimator uses the mesh: they must be the same
// object. Comparing bounds catches another object's parts or a different scale; the
// coverage check, a part left out inside the same bounds (a cup's wall sector, say), which
// would give the simulator a hole the estimator does not know of.
void CheckPartsMatchMesh(const Source& source, const MapReader& top, const ObjectModel& object) {
  constexpr double kBoundsSlack_m = 0.005;
  const Eigen::Vector3d mesh_min = object.mesh.min_corner();
  const Eigen::Vector3d mesh_max = object.mesh.max_corner();
  const Eigen::Vector3d parts_min = MinCorner(object.convex_parts);
  const Eigen::Vector3d parts_max = MaxCorner(object.convex_parts);
  if ((parts_min - mesh_min).cwiseAbs().maxCoeff() > kBoundsSlack_m ||
      (parts_max - mesh_max).cwiseAbs().maxCoeff() > kBoundsSlack_m) {
    source.Fail(top.Required("convex_parts"),
                "convex_parts span " + FormatVector(parts_min) + " to " + FormatVector(parts_max) +
                    " m but the mesh spans " + FormatVector(mesh_min) + " to " +
                    FormatVector(mesh_max) +
                    " m; the parts must cover the same object in the same frame");
  }
  // A part that is not convex would be simulated as its convex hull (MuJoCo), filling its
  // dents; said first, since it also makes the coverage check below fail.
  constexpr double kConvexSlack_m = 0.001;
  for (size_t k = 0; k < object.convex_parts.size(); ++k) {
    const double dent = NonConvexity(object.convex_parts[k], kConvexSlack_m);
    if (dent <= kConvexSlack_m) continue;
    source.Fail(top.Required("convex_parts"),
                "convex_parts: part " + std::to_string(k + 1) + " of " +
                    std::to_string(object.convex_parts.size()) +
                    " is not convex (a vertex lies " + FormatNumber(dent) +
                    " m or more outside the plane of one of its faces); each 'o' or 'g' group "
                    "of the file must be one convex solid, so split the mesh into convex parts "
                    "(docs/objects.md, \"Convex parts for the simulator\")");
  }
  const Coverage coverage = CheckCoverage(object.mesh, object.convex_parts, kBoundsSlack_m);
  if (coverage.uncovered > 0) {
    source.Fail(top.Required("convex_parts"),
                "convex_parts do not cover the mesh: " + std::to_string(coverage.uncovered) +
                    " of " + std::to_string(coverage.samples) +
                    " points sampled on its surface lie more than 5 mm outside every part "
                    "(the farthest, " +
                    FormatVector(coverage.worst) + " m, by " + FormatNumber(coverage.worst_m) +
                    " m or more); each convex part is one `o` group of the file, and "
                    "together they must cover the mesh");
  }
}

// mass_kg over the mesh's enclosed volume must be a density solid objects have.
void CheckDensity(const Source& source, const MapReader& top, const ObjectModel& object) {
  const double volume_m3 = std::abs(object.mesh.Volume());
  const double density = object.mass_kg / volume_m3;
  if (!(density >= kMinDensityKgpm3 && density <= kMaxDensityKgpm3)) {
    source.Fail(top.Required("mass_kg"),
                "mass_kg " + FormatNumber(object.mass_kg) + " kg in the mesh's volume of " +
                    FormatNumber(volume_m3) + " m^3 is a density of " + FormatNumber(density) +
                    " kg/m^3, outside [" + FormatNumber(kMinDensityKgpm3) + ", " +
                    FormatNumber(kMaxDensityKgpm3) +
                    "] kg/m^3 (packaging foam to osmium); is the mass in kilograms, and the "
                    "mesh closed and in metres?");
  }
}

// center_of_mass, within the mesh's bounds, else the mesh's volume centroid.
void ReadCenterOfMass(const Source& source, const MapReader& top, ObjectModel* object) {
  if (!top.Has("center_of_mass")) {
    object->center_of_mass = object->mesh.VolumeCentroid();
    return;
  }
  const YAML::Node com = top.Required("center_of_mass");
  object->center_of_mass = ReadVector3(source, com, "center_of_mass");
  const Eigen::Vector3d mesh_min = object->mesh.min_corner();
  const Eigen::Vector3d mesh_max = object->mesh.max_corner();
  if ((object->center_of_mass.array() < mesh_min.array() - 1e-9).any() ||
      (object->center_of_mass.array() > mesh_max.array() + 1e-9).any()) {
    source.Fail(com, "center_of_mass " + FormatVector(object->center_of_mass) +
                         " m lies outside the mesh's bounds " + FormatVector(mesh_min) + " to " +
                         FormatVector(mesh_max) + " m");
  }
}

// The top-level fields of object.yaml, every one checked: the caller's step `read` gets
// the map. yaml-cpp may still throw on odd input (an alias to nowhere, say); every such
// failure is the file's fault, so it is reported as bad input with its place.
template <typename Steps>
ObjectModel ReadObjectYaml(const std::filesystem::path& directory, Steps steps) {
  const Source source(directory / "object.yaml");
  const YAML::Node root = ReadYamlFile(source);
  try {
    const MapReader top(
        source, root, "",
        {"name", "description", "mesh", "convex_parts", "mesh_rotation_deg", "mesh_offset_m",
         "mass_kg", "friction", "table_friction", "symmetric", "center_of_mass", "goal", "wrts"});
    ObjectModel object;
    object.directory = directory;
    ReadIdentity(source, top, directory, &object);
    ReadPhysics(source, top, &object);
    const YAML::Node goal_wrt_node = ReadGoal(source, top, &object);
    ReadWrts(source, top, goal_wrt_node, &object);
    steps(source, top, &object);
    return object;
  } catch (const YAML::Exception& e) {
    TACTEX_THROW(source.file().string() << Line(e.mark) << ": " << e.msg);
  }
}

}  // namespace

ObjectModel ReadObjectFields(const std::filesystem::path& directory) {
  return ReadObjectYaml(directory, [](const Source&, const MapReader&, ObjectModel*) {});
}

ObjectModel LoadObject(const std::filesystem::path& directory) {
  return ReadObjectYaml(
      directory, [&directory](const Source& source, const MapReader& top, ObjectModel* object) {
        LoadMeshes(source, top, directory, object);
        CheckRestsOnTable(source, top, *object);
        CheckPartsMatchMesh(source, top, *object);
        CheckDensity(source, top, *object);
        ReadCenterOfMass(source, top, object);
      });
}

ObjectLibrary::ObjectLibrary(std::vector<std::filesystem::path> roots) {
  std::map<std::string, std::filesystem::path> found;
  for (const std::filesystem::path& root : roots) {
    std::error_code error;
    if (!std::filesystem::is_directory(root, error)) {
      TACTEX_THROW("object library: '" << root.string() << "' is not a folder");
    }
    std::filesystem::directory_iterator folder(root, error);
    if (error) {
      TACTEX_THROW("object library: cannot list '" << root.string() << "': " << error.message());
    }
    for (const auto& entry : folder) {
      // An entry that cannot be inspected is not an object folder.
      std::error_code ignored;
      if (!entry.is_directory(ignored)) continue;
      if (!std::filesystem::is_regular_file(entry.path() / "object.yaml", ignored)) continue;
      // A later root shadows an earlier one.
      found[entry.path().filename().string()] = entry.path();
    }
  }
  entries_.assign(found.begin(), found.end());  // std::map keeps them sorted by name.
}

ObjectLibrary ObjectLibrary::Default() {
  const std::filesystem::path root = SourceDataDir() / "objects";
  std::error_code error;
  if (!std::filesystem::is_directory(root, error)) {
    TACTEX_THROW("the shipped objects are not at " << root.string()
                                                   << "; load objects with ObjectLibrary(roots)");
  }
  return ObjectLibrary({root});
}

ObjectLibrary ObjectLibrary::InDataDir(const std::filesystem::path& data_dir,
                                       const std::vector<std::filesystem::path>& extra_roots) {
  std::vector<std::filesystem::path> roots = {data_dir / "objects"};
  roots.insert(roots.end(), extra_roots.begin(), extra_roots.end());
  return ObjectLibrary(std::move(roots));
}

std::vector<std::string> ObjectLibrary::names() const {
  std::vector<std::string> names;
  names.reserve(entries_.size());
  for (const auto& [name, path] : entries_) names.push_back(name);
  return names;
}

ObjectModel ObjectLibrary::Load(const std::string& name) const {
  for (const auto& [entry_name, path] : entries_) {
    if (entry_name == name) return LoadObject(path);
  }
  if (entries_.empty()) TACTEX_THROW("unknown object '" << name << "'; the library is empty");
  TACTEX_THROW("unknown object '" << name << "'; valid: " << JoinNames(names()));
}

std::filesystem::path SourceDataDir() { return TACTEX_SOURCE_DATA_DIR; }

std::filesystem::path DefaultDataDir(std::string_view tactex_data_dir) {
  return tactex_data_dir.empty() ? SourceDataDir() : std::filesystem::path(tactex_data_dir);
}

}  // namespace tactex::model
