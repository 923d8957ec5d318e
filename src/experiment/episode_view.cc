#include "tactex/experiment/episode_view.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <tuple>

#include "tactex/common/error.h"
#include "tactex/io/json.h"

namespace tactex::experiment {
namespace {

// Lengths to 10 µm and unit quaternions to 1e-5: far below what a picture shows.
double RoundTo(double value, double step) { return std::round(value / step) * step; }
constexpr double kLengthStepM = 1e-5;
constexpr double kQuaternionStep = 1e-5;

// A belief mass to 4 significant digits; what is below 1e-9 draws as nothing.
double RoundMass(double mass) {
  if (!(mass >= 1e-9)) return 0.0;
  char text[32];
  std::snprintf(text, sizeof(text), "%.4g", mass);
  return std::strtod(text, nullptr);
}

nlohmann::json PointJson(const Eigen::Vector3d& point) {
  return {RoundTo(point.x(), kLengthStepM), RoundTo(point.y(), kLengthStepM),
          RoundTo(point.z(), kLengthStepM)};
}

nlohmann::json DirectionJson(const Eigen::Vector3d& direction) {
  return {RoundTo(direction.x(), kQuaternionStep), RoundTo(direction.y(), kQuaternionStep),
          RoundTo(direction.z(), kQuaternionStep)};
}

// [x, y, z, qw, qx, qy, qz].
nlohmann::json PoseJson(const Eigen::Isometry3d& pose) {
  const Eigen::Quaterniond q(pose.linear());
  const Eigen::Vector3d& t = pose.translation();
  return {RoundTo(t.x(), kLengthStepM),    RoundTo(t.y(), kLengthStepM),
          RoundTo(t.z(), kLengthStepM),    RoundTo(q.w(), kQuaternionStep),
          RoundTo(q.x(), kQuaternionStep), RoundTo(q.y(), kQuaternionStep),
          RoundTo(q.z(), kQuaternionStep)};
}

nlohmann::json MassesJson(const std::vector<double>& masses) {
  nlohmann::json out = nlohmann::json::array();
  for (double mass : masses) out.push_back(RoundMass(mass));
  return out;
}

nlohmann::json BeliefJson(const BeliefView& belief) {
  return {{"grid",
           {{"centre", io::ToJson(belief.centre)},
            {"counts", belief.counts},
            {"cells", {belief.cells[0], belief.cells[1], geometry::RadToDeg(belief.cells[2])}}}},
          {"aim", io::ToJson(belief.aim)},
          {"risk", belief.risk},
          {"entropy", belief.entropy},
          {"xy", MassesJson(belief.xy)},
          {"theta", MassesJson(belief.theta)}};
}

nlohmann::json MeshJson(const geometry::TriangleMesh& mesh, const std::string& source) {
  nlohmann::json vertices = nlohmann::json::array();
  for (const Eigen::Vector3d& v : mesh.vertices) {
    for (int k = 0; k < 3; ++k) vertices.push_back(RoundTo(v[k], kLengthStepM));
  }
  nlohmann::json triangles = nlohmann::json::array();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) triangles.push_back(t[k]);
  }
  return {{"source", source}, {"vertices", vertices}, {"triangles", triangles}};
}

std::string ShapeName(model::GeomShape shape) {
  switch (shape) {
    case model::GeomShape::kBox:
      return "box";
    case model::GeomShape::kSphere:
      return "sphere";
    case model::GeomShape::kCylinder:
      return "cylinder";
    case model::GeomShape::kCapsule:
      return "capsule";
  }
  TACTEX_THROW("unknown geom shape " << static_cast<int>(shape));
}

nlohmann::json HandJson(const EpisodeView& view) {
  nlohmann::json geoms = nlohmann::json::array();
  for (const model::HandGeom& geom : view.hand_geoms) {
    const Eigen::Quaterniond q(geom.geom_in_link.linear());
    geoms.push_back({{"name", geom.name},
                     {"link", geom.link},
                     {"shape", ShapeName(geom.shape)},
                     {"size", PointJson(geom.size)},
                     {"pose", PoseJson(geom.geom_in_link)},
                     {"rgba", geom.rgba}});
  }
  nlohmann::json sensors = nlohmann::json::array();
  for (const model::SensorInfo& sensor : view.sensors) {
    sensors.push_back({{"name", sensor.name},
                       {"kind", sensor.kind == model::SensorKind::kFingertip ? "fingertip" : "pad"},
                       {"link", sensor.link}});
  }
  return {{"links", view.link_names}, {"geoms", geoms}, {"sensors", sensors}};
}

nlohmann::json MotionJson(const MotionView& motion) {
  nlohmann::json links = nlohmann::json::array();
  for (const Eigen::Isometry3d& link : motion.stop_links) links.push_back(PoseJson(link));
  nlohmann::json path = nlohmann::json::array();
  for (const Eigen::Vector3d& point : motion.path) path.push_back(PointJson(point));
  nlohmann::json contacts = nlohmann::json::array();
  for (const estimation::ContactReading& contact : motion.contacts) {
    contacts.push_back({{"sensor", contact.sensor},
                        {"location", PointJson(contact.location_world)},
                        {"normal", DirectionJson(contact.normal_world)},
                        {"normal_measured", contact.normal_measured}});
  }
  return {{"motion", std::string(estimation::MotionName(motion.motion))},
          {"stop_links", links},
          {"path", path},
          {"contacts", contacts},
          {"felt", motion.felt}};
}

// At most `max_points` of `count` indices, evenly spread, the first and the last kept.
std::vector<size_t> EvenSample(size_t count, int max_points) {
  std::vector<size_t> indices;
  if (count <= static_cast<size_t>(max_points)) {
    for (size_t i = 0; i < count; ++i) indices.push_back(i);
    return indices;
  }
  for (int i = 0; i < max_points; ++i) {
    indices.push_back(static_cast<size_t>(
        std::llround(static_cast<double>(i) * static_cast<double>(count - 1) / (max_points - 1))));
  }
  return indices;
}

// The mesh with its vertices merged per cell of a grid `cells` across its longest side (each
// cell's vertices replaced by their mean), and triangles that collapse dropped.
geometry::TriangleMesh ClusterVertices(const geometry::TriangleMesh& mesh, int cells) {
  const Eigen::Vector3d low = mesh.min_corner();
  const double size = (mesh.max_corner() - low).maxCoeff() / cells;
  std::map<std::tuple<int, int, int>, int> cluster_of_cell;
  std::vector<int> cluster_of_vertex(mesh.vertices.size());
  std::vector<Eigen::Vector3d> sums;
  std::vector<int> counts;
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Eigen::Vector3d cell = ((mesh.vertices[v] - low) / size).array().floor();
    const auto key = std::make_tuple(static_cast<int>(cell.x()), static_cast<int>(cell.y()),
                                     static_cast<int>(cell.z()));
    const auto [it, inserted] = cluster_of_cell.try_emplace(key, static_cast<int>(sums.size()));
    if (inserted) {
      sums.push_back(Eigen::Vector3d::Zero());
      counts.push_back(0);
    }
    cluster_of_vertex[v] = it->second;
    sums[it->second] += mesh.vertices[v];
    ++counts[it->second];
  }
  geometry::TriangleMesh out;
  for (size_t c = 0; c < sums.size(); ++c) out.vertices.push_back(sums[c] / counts[c]);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3i merged(cluster_of_vertex[t[0]], cluster_of_vertex[t[1]],
                                 cluster_of_vertex[t[2]]);
    if (merged[0] == merged[1] || merged[1] == merged[2] || merged[0] == merged[2]) continue;
    out.triangles.push_back(merged);
  }
  return out;
}

}  // namespace

geometry::TriangleMesh ViewMesh(const model::ObjectModel& object, int max_triangles,
                                std::string* source) {
  const auto fits = [max_triangles](const geometry::TriangleMesh& mesh) {
    return !mesh.triangles.empty() && static_cast<int>(mesh.triangles.size()) <= max_triangles;
  };
  if (fits(object.mesh)) {
    *source = "mesh";
    return object.mesh;
  }
  const geometry::TriangleMesh parts = geometry::MergeParts(object.convex_parts);
  if (fits(parts)) {
    *source = "convex parts";
    return parts;
  }
  *source = "decimated mesh";
  geometry::TriangleMesh decimated;
  for (int cells = 256; cells >= 4; cells = cells * 3 / 4) {
    decimated = ClusterVertices(object.mesh, cells);
    if (fits(decimated)) break;
  }
  return decimated;
}

BeliefView ViewOf(const model::ObjectModel& object, const belief::Belief& belief,
                  planning::AimRule rule) {
  const belief::PoseGrid& grid = belief.grid();
  BeliefView view;
  view.centre = grid.centre();
  view.counts = grid.counts();
  for (int a = 0; a < belief::kNumAxes; ++a) {
    view.cells[a] = grid.cell_size(static_cast<belief::Axis>(a));
  }
  view.aim = planning::Aim(object, belief, rule);
  view.risk = planning::RiskAt(belief, object.goal_region, object.symmetric, view.aim);
  view.entropy = belief.Entropy();
  const int nx = grid.count(belief::Axis::kX);
  const int ny = grid.count(belief::Axis::kY);
  view.xy.assign(static_cast<size_t>(nx) * ny, 0.0);
  view.theta.assign(grid.count(belief::Axis::kTheta), 0.0);
  // Index = (k · n_y + j) · n_x + i: the x–y cell is index mod n_x·n_y, θ the quotient.
  const std::span<const double> p = belief.probabilities();
  for (size_t index = 0; index < p.size(); ++index) {
    view.xy[index % view.xy.size()] += p[index];
    view.theta[index / view.xy.size()] += p[index];
  }
  return view;
}

std::vector<MotionView> ViewOf(const model::HandModel& hand,
                               const estimation::Observation& observation) {
  std::vector<MotionView> motions;
  if (!observation.feasible) return motions;
  for (const estimation::MotionObservation& motion : observation.motions) {
    MotionView view;
    view.motion = motion.motion;
    view.stop_links = hand.LinkPoses(motion.stop);
    for (size_t i : EvenSample(motion.swept_path.size(), kMaxViewPathPoints)) {
      const model::HandConfiguration& config = motion.swept_path[i];
      view.path.push_back(
          motion.motion == estimation::Motion::kArm
              ? Eigen::Vector3d(config.hand_in_world.translation())
              : hand.FingertipPosition(
                    config, static_cast<model::Finger>(static_cast<int>(motion.motion) - 1)));
    }
    view.contacts = motion.contacts;
    view.felt = motion.felt;
    motions.push_back(std::move(view));
  }
  return motions;
}

EpisodeView StartView(const model::ObjectModel& object, const model::HandModel& hand,
                      const belief::Belief& prior, planning::AimRule aim) {
  EpisodeView view;
  view.object_mesh = ViewMesh(object, kMaxViewTriangles, &view.object_mesh_source);
  view.object = io::ToJson(object);
  for (const model::HandLink& link : hand.links()) view.link_names.push_back(link.name);
  view.hand_geoms = hand.geoms();
  view.sensors = hand.sensors();
  view.prior = ViewOf(object, prior, aim);
  return view;
}

nlohmann::json ToJson(const EpisodeView& view) {
  nlohmann::json steps = nlohmann::json::array();
  for (const StepView& step : view.steps) {
    nlohmann::json motions = nlohmann::json::array();
    for (const MotionView& motion : step.motions) motions.push_back(MotionJson(motion));
    steps.push_back({{"motions", motions}, {"belief", BeliefJson(step.belief)}});
  }
  return {{"object", view.object},
          {"object_mesh", MeshJson(view.object_mesh, view.object_mesh_source)},
          {"hand", HandJson(view)},
          {"prior", BeliefJson(view.prior)},
          {"steps", steps}};
}

}  // namespace tactex::experiment
