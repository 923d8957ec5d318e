#include "tactex/estimation/observation_model.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "tactex/common/config_check.h"
#include "tactex/common/error.h"
#include "tactex/common/parallel_for.h"
#include "tactex/geometry/rigid_motion.h"

namespace tactex::estimation {
namespace {

using geometry::kPi;
using geometry::RotationAngle;
using model::HandConfiguration;

constexpr double kHalfLog2Pi = 0.91893853320467274178;  // log(2π) / 2
constexpr int kCellsPerChunk = 16;
// A link pose that changes by less than this (metres or radians) along a finger motion is
// static: it does not belong to the motion's moving part.
constexpr double kStaticLinkTolerance = 1e-7;

// log G(d; 0, σ²) with σ² = variance.
double LogGaussian(double d, double variance) {
  return -0.5 * d * d / variance - 0.5 * std::log(variance) - kHalfLog2Pi;
}

bool IsFinite(const HandConfiguration& config) {
  return config.hand_in_world.matrix().allFinite() && std::isfinite(config.spread_rad) &&
         std::all_of(config.flex_rad.begin(), config.flex_rad.end(),
                     [](double q) { return std::isfinite(q); });
}

HandConfiguration Interpolate(const HandConfiguration& a, const HandConfiguration& b, double t) {
  HandConfiguration c;
  c.hand_in_world = geometry::Interpolate(a.hand_in_world, b.hand_in_world, t);
  c.spread_rad = (1.0 - t) * a.spread_rad + t * b.spread_rad;
  for (int f = 0; f < model::kNumFingers; ++f) {
    c.flex_rad[f] = (1.0 - t) * a.flex_rad[f] + t * b.flex_rad[f];
  }
  return c;
}

// The object frame of one pose w: p_obj = w⁻¹ p = R(−θ) (p − t).
struct PoseFrame {
  double c = 1.0;
  double s = 0.0;
  double tx = 0.0;
  double ty = 0.0;

  PoseFrame() = default;
  explicit PoseFrame(const geometry::TablePose& pose)
      : c(std::cos(pose.theta_rad)), s(std::sin(pose.theta_rad)), tx(pose.x_m), ty(pose.y_m) {}

  Eigen::Vector3d Point(const Eigen::Vector3d& p) const {
    const double dx = p.x() - tx;
    const double dy = p.y() - ty;
    return {c * dx + s * dy, -s * dx + c * dy, p.z()};
  }
  Eigen::Vector3d Vector(const Eigen::Vector3d& v) const {
    return {c * v.x() + s * v.y(), -s * v.x() + c * v.y(), v.z()};
  }
};

}  // namespace

bool ObservationModelConfig::IsValid(std::string* error) const {
  return CheckPositive(sigma_penetration_m, "sigma_penetration_m", error) &&
         CheckPositive(sigma_fingertip_location_m, "sigma_fingertip_location_m", error) &&
         CheckPositive(sigma_fingertip_normal_rad, "sigma_fingertip_normal_rad", error) &&
         Require(fingertip_normal_outlier_weight >= 0.0 && fingertip_normal_outlier_weight < 1.0,
                 "fingertip_normal_outlier_weight", "in [0, 1)", fingertip_normal_outlier_weight,
                 error) &&
         CheckPositive(sigma_pad_location_m, "sigma_pad_location_m", error) &&
         CheckPositive(sigma_pad_normal_rad, "sigma_pad_normal_rad", error) &&
         CheckNonNegative(arm_tail_m, "arm_tail_m", error) &&
         CheckNonNegative(finger_tail_rad, "finger_tail_rad", error) &&
         CheckNonNegative(finger_head_rad, "finger_head_rad", error) &&
         CheckNonNegative(arm_metres_per_radian, "arm_metres_per_radian", error) &&
         CheckPositive(path_spacing_m, "path_spacing_m", error) &&
         CheckPositive(path_spacing_rad, "path_spacing_rad", error) &&
         CheckNonNegative(penetration_sample_spacing_m, "penetration_sample_spacing_m", error) &&
         CheckPositive(leaf_radius_m, "leaf_radius_m", error) &&
         CheckNonNegative(penetration_tolerance_m, "penetration_tolerance_m", error) &&
         CheckNonNegative(penetration_tolerance_fraction, "penetration_tolerance_fraction",
                          error) &&
         CheckNonNegative(bound_slack_voxels, "bound_slack_voxels", error) &&
         CheckPositive(max_penetration_sigmas, "max_penetration_sigmas", error) &&
         CheckPositive(sigma_felt_m, "sigma_felt_m", error) &&
         CheckAtLeast(num_threads, 1, "num_threads", error);
}

// The swept points of one motion (every checked configuration of its moving part, every
// surface sample), in the world, under a binary tree of boxes. Node 0 is the root; an inner
// node has two children (first_child, first_child + 1); a node holds the points
// [begin, end).
struct SweptNode {
  Eigen::Vector3d centre_world = Eigen::Vector3d::Zero();  // of the points' box
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();
  double radius_m = 0.0;  // no point is farther than this from centre_world
  int first_child = -1;
  int begin = 0;
  int end = 0;
  int configuration = -1;  // of all its points, or -1 when they span several (diagnostics)
};

// What the search reads of a SweptNode, in 32 bytes: the box and radius rounded outward
// to floats, and the first child (0 for a leaf) with bit 31 set when the node's points
// span several configurations.
struct SearchNode {
  float centre[3];
  float radius_m;
  float half_extents_m[3];
  uint32_t children;
};
constexpr uint32_t kSeveralConfigurations = 1u << 31;

struct PreparedPath {
  int term = 0;
  std::vector<Eigen::Vector3d> points_world;  // in the tree's order
  std::vector<SweptNode> nodes;  // empty when no point is within the object's heights
  std::vector<SearchNode> search_nodes;  // parallel to nodes
};

struct PreparedContact {
  int term = 0;
  Eigen::Vector3d location_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_world = Eigen::Vector3d::UnitZ();
  double sigma_location_m = 0.0;
  double sigma_normal_rad = 0.0;
  /// w of the normal term's uniform component (ObservationModelConfig).
  double normal_outlier_weight = 0.0;
  /// A pad read on its face (ObservationModelConfig::pad_contact_on_face): its site box's
  /// in-plane axes in the world and half extents (x, y along them, z the half thickness).
  /// `on_face` false for a fingertip or a pad read at its centre.
  bool on_face = false;
  Eigen::Vector3d face_u_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d face_v_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d face_half_size_m = Eigen::Vector3d::Zero();
};

// One reading's factor as EvaluateContact needs it (`term` left for the caller), checked;
// `what` names the reading in the error.
PreparedContact PrepareContact(const ContactReading& reading, const model::HandModel& hand,
                               const ObservationModelConfig& config, const std::string& what) {
  if (reading.sensor < 0 || reading.sensor >= static_cast<int>(hand.sensors().size())) {
    TACTEX_THROW("Observation: " << what << " names sensor " << reading.sensor << "; the hand has "
                                 << hand.sensors().size() << " sensors");
  }
  if (!reading.location_world.allFinite() || !reading.normal_world.allFinite() ||
      reading.normal_world.norm() < 1e-9) {
    TACTEX_THROW("Observation: " << what
                                 << " needs a finite location and a finite non-zero normal");
  }
  const model::SensorInfo& sensor = hand.sensors()[reading.sensor];
  PreparedContact contact;
  contact.location_world = reading.location_world;
  contact.normal_world = reading.normal_world.normalized();
  contact.sigma_location_m = config.SigmaLocation(sensor.kind);
  contact.sigma_normal_rad = config.SigmaNormal(sensor.kind);
  if (sensor.kind == model::SensorKind::kFingertip) {
    contact.normal_outlier_weight = config.fingertip_normal_outlier_weight;
  } else if (config.pad_contact_on_face) {
    const Eigen::Vector3d& normal = contact.normal_world;
    Eigen::Vector3d u = reading.pad_axis_world - reading.pad_axis_world.dot(normal) * normal;
    if (!u.allFinite() || u.norm() < 0.5) {
      TACTEX_THROW("Observation: " << what << " is a pad's and needs the pad's axis "
                                   << "(pad_axis_world), a unit vector across its normal");
    }
    u.normalize();
    contact.on_face = true;
    contact.face_u_world = u;
    contact.face_v_world = (-normal).cross(u);
    contact.face_half_size_m = sensor.half_size_m;
  }
  return contact;
}

// The hand at an arm stop the wrist felt: its points in a tree (PreparedPath's, one
// configuration), and how far its lowest point is above the table.
struct PreparedFelt {
  int term = 0;
  PreparedPath hand;
  double table_gap_m = 0.0;
};

struct ObservationModel::Prepared {
  std::vector<TermValues> terms;  // metadata only; the values are filled per pose
  std::vector<PreparedPath> paths;
  std::vector<PreparedContact> contacts;
  std::vector<PreparedFelt> felts;
};

namespace {

// A path configuration with the motion's travel from its start.
struct PathPoint {
  HandConfiguration config;
  double travel = 0.0;
};

// Steps of the configured spacing between two configurations (the largest over the DOFs).
double Steps(const HandConfiguration& a, const HandConfiguration& b,
             const ObservationModelConfig& config) {
  double steps = (b.hand_in_world.translation() - a.hand_in_world.translation()).norm() /
                 config.path_spacing_m;
  steps = std::max(steps, RotationAngle(a.hand_in_world.linear(), b.hand_in_world.linear()) /
                              config.path_spacing_rad);
  steps = std::max(steps, std::abs(b.spread_rad - a.spread_rad) / config.path_spacing_rad);
  for (int f = 0; f < model::kNumFingers; ++f) {
    steps = std::max(steps, std::abs(b.flex_rad[f] - a.flex_rad[f]) / config.path_spacing_rad);
  }
  return steps;
}

// The motion's own measure of travel: arm travel for the arm, proximal flexion for a finger.
double Travel(const HandConfiguration& a, const HandConfiguration& b, Motion motion,
              const ObservationModelConfig& config) {
  if (motion == Motion::kArm) {
    return (b.hand_in_world.translation() - a.hand_in_world.translation()).norm() +
           config.arm_metres_per_radian *
               RotationAngle(a.hand_in_world.linear(), b.hand_in_world.linear());
  }
  const int f = static_cast<int>(motion) - 1;
  return std::abs(b.flex_rad[f] - a.flex_rad[f]);
}

// The part of a path whose travel from its start lies in [from, to], with interpolated
// configurations at both ends.
std::vector<HandConfiguration> TrimPath(const std::vector<HandConfiguration>& path, Motion motion,
                                        double from, double to,
                                        const ObservationModelConfig& config) {
  std::vector<HandConfiguration> trimmed;
  if (path.empty() || to < from) return trimmed;
  double travel = 0.0;
  if (from <= 0.0) trimmed.push_back(path.front());
  for (size_t seg = 1; seg < path.size(); ++seg) {
    const double length = Travel(path[seg - 1], path[seg], motion, config);
    const double next = travel + length;
    // Travel grows linearly along a segment (straight line, slerp, linear joints).
    if (from > travel && from <= next && length > 0.0) {
      trimmed.push_back(Interpolate(path[seg - 1], path[seg], (from - travel) / length));
    }
    if (to >= travel && to < next && length > 0.0) {
      if (to > from)
        trimmed.push_back(Interpolate(path[seg - 1], path[seg], (to - travel) / length));
      return trimmed;
    }
    if (next > from && next <= to) trimmed.push_back(path[seg]);
    travel = next;
  }
  return trimmed;
}

// The path at about the configured spacing: interpolated where sparse, thinned where dense;
// the first and last configurations are kept.
std::vector<PathPoint> ResamplePath(const std::vector<HandConfiguration>& path, Motion motion,
                                    const ObservationModelConfig& config) {
  std::vector<PathPoint> points;
  if (path.empty()) return points;
  points.push_back({path.front(), 0.0});
  HandConfiguration previous = path.front();
  size_t last_kept = 0;
  double travel = 0.0;
  for (size_t seg = 1; seg < path.size(); ++seg) {
    const HandConfiguration& a = path[seg - 1];
    const HandConfiguration& b = path[seg];
    const int steps = std::max(1, static_cast<int>(std::ceil(Steps(a, b, config) - 1e-9)));
    for (int step = 1; step <= steps; ++step) {
      const HandConfiguration c =
          step == steps ? b : Interpolate(a, b, static_cast<double>(step) / steps);
      travel += Travel(previous, c, motion, config);
      previous = c;
      const bool last = seg + 1 == path.size() && step == steps;
      if (last || Steps(points[last_kept].config, c, config) >= 1.0 - 1e-9) {
        points.push_back({c, travel});
        last_kept = points.size() - 1;
      }
    }
  }
  return points;
}

// The tree of PreparedPath over `points` (world) and the checked configuration of each:
// a node's points are split at the middle of their box's longest side, so that a node holds
// points close together whichever configurations they come from, until at most
// kLeafPoints remain or the box's half-diagonal is at most `leaf_radius_m`. The split runs
// on float copies of the points (16 bytes each, for the cache); boxes and radii are then
// computed exactly from the points, bottom up.
void BuildSweptTree(const std::vector<Eigen::Vector3d>& points,
                    const std::vector<int>& configurations, double leaf_radius_m,
                    PreparedPath* path) {
  constexpr int kLeafPoints = 24;
  path->points_world.clear();
  path->nodes.clear();
  path->search_nodes.clear();
  const int n = static_cast<int>(points.size());
  if (n == 0) return;
  // Two copies of the points as floats (16 bytes each, for the cache): a node's points are
  // in copy `side[node]`, [begin, end), and its split writes its children's into the other.
  struct Item {
    float x[3];
    int index;
  };
  std::vector<Item> copies[2] = {std::vector<Item>(n), std::vector<Item>(n)};
  for (int i = 0; i < n; ++i) {
    copies[0][i] = {{static_cast<float>(points[i].x()), static_cast<float>(points[i].y()),
                     static_cast<float>(points[i].z())},
                    i};
  }
  std::vector<SweptNode>& nodes = path->nodes;
  nodes.reserve(4 * (n / kLeafPoints) + 16);
  nodes.emplace_back();
  nodes[0].end = n;
  std::vector<uint8_t> side = {0};
  std::vector<int> pending = {0};
  while (!pending.empty()) {
    const int index = pending.back();
    pending.pop_back();
    const int begin = nodes[index].begin;
    const int end = nodes[index].end;
    if (end - begin <= kLeafPoints) continue;
    const Item* from = copies[side[index]].data();
    Item* to = copies[1 - side[index]].data();
    // The box, two points at a time (for the latency of min and max).
    float low[2][3], high[2][3];
    for (int lane = 0; lane < 2; ++lane) {
      for (int a = 0; a < 3; ++a) low[lane][a] = high[lane][a] = from[begin].x[a];
    }
    int i = begin;
    for (; i + 2 <= end; i += 2) {
      for (int lane = 0; lane < 2; ++lane) {
        for (int a = 0; a < 3; ++a) {
          low[lane][a] = std::min(low[lane][a], from[i + lane].x[a]);
          high[lane][a] = std::max(high[lane][a], from[i + lane].x[a]);
        }
      }
    }
    for (; i < end; ++i) {
      for (int a = 0; a < 3; ++a) {
        low[0][a] = std::min(low[0][a], from[i].x[a]);
        high[0][a] = std::max(high[0][a], from[i].x[a]);
      }
    }
    int axis = 0;
    double half_diagonal2 = 0.0;
    float extent[3];
    for (int a = 0; a < 3; ++a) {
      low[0][a] = std::min(low[0][a], low[1][a]);
      high[0][a] = std::max(high[0][a], high[1][a]);
      extent[a] = high[0][a] - low[0][a];
      const double half = 0.5 * (static_cast<double>(high[0][a]) - low[0][a]);
      half_diagonal2 += half * half;
      if (extent[a] > extent[axis]) axis = a;
    }
    if (half_diagonal2 <= leaf_radius_m * leaf_radius_m) continue;
    const float split = 0.5f * (low[0][axis] + high[0][axis]);
    // Without branches: each point is written at both ends of its range in the other copy,
    // and the end it belongs to advances.
    int left = begin, right = end - 1;
    for (int k = begin; k < end; ++k) {
      const Item item = from[k];
      const bool below = item.x[axis] < split;
      to[left] = item;
      to[right] = item;
      left += below;
      right -= !below;
    }
    int middle = left;
    if (middle == begin || middle == end) middle = begin + (end - begin) / 2;  // coincident
    const int first_child = static_cast<int>(nodes.size());
    nodes[index].first_child = first_child;
    nodes.emplace_back();
    nodes.emplace_back();
    nodes[first_child].begin = begin;
    nodes[first_child].end = middle;
    nodes[first_child + 1].begin = middle;
    nodes[first_child + 1].end = end;
    side.push_back(static_cast<uint8_t>(1 - side[index]));
    side.push_back(static_cast<uint8_t>(1 - side[index]));
    pending.push_back(first_child + 1);
    pending.push_back(first_child);
  }
  // The points in tree order: each leaf's from the copy they ended in.
  std::vector<int> order(n);
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].first_child >= 0) continue;
    for (int k = nodes[i].begin; k < nodes[i].end; ++k) order[k] = copies[side[i]][k].index;
  }

  path->points_world.resize(n);
  std::vector<int> point_configuration(n);
  for (int i = 0; i < n; ++i) {
    path->points_world[i] = points[order[i]];
    point_configuration[i] = configurations[order[i]];
  }
  const std::vector<Eigen::Vector3d>& sorted = path->points_world;
  // Children come after their parent: in reverse, every node after its children.
  for (int index = static_cast<int>(nodes.size()) - 1; index >= 0; --index) {
    SweptNode& node = nodes[index];
    Eigen::Vector3d box_low, box_high;
    if (node.first_child < 0) {
      box_low = box_high = sorted[node.begin];
      node.configuration = point_configuration[node.begin];
      for (int i = node.begin; i < node.end; ++i) {
        box_low = box_low.cwiseMin(sorted[i]);
        box_high = box_high.cwiseMax(sorted[i]);
        if (point_configuration[i] != node.configuration) node.configuration = -1;
      }
    } else {
      const SweptNode& a = nodes[node.first_child];
      const SweptNode& b = nodes[node.first_child + 1];
      box_low = (a.centre_world - a.half_extents_m).cwiseMin(b.centre_world - b.half_extents_m);
      box_high = (a.centre_world + a.half_extents_m).cwiseMax(b.centre_world + b.half_extents_m);
      node.configuration = a.configuration == b.configuration ? a.configuration : -1;
    }
    node.centre_world = 0.5 * (box_low + box_high);
    node.half_extents_m = 0.5 * (box_high - box_low);
    double radius = node.half_extents_m.norm();
    if (node.first_child < 0) {
      radius = 0.0;
      for (int i = node.begin; i < node.end; ++i) {
        radius = std::max(radius, (sorted[i] - node.centre_world).norm());
      }
    } else {
      double through_children = 0.0;
      for (int child = node.first_child; child < node.first_child + 2; ++child) {
        through_children =
            std::max(through_children, (nodes[child].centre_world - node.centre_world).norm() +
                                           nodes[child].radius_m);
      }
      radius = std::min(radius, through_children);
    }
    node.radius_m = radius;
  }

  // The search's copy in floats: the box and sphere about the rounded centre grow by the
  // rounding and are rounded up.
  const auto round_up = [](double value) {
    return std::nextafter(static_cast<float>(value), std::numeric_limits<float>::infinity());
  };
  path->search_nodes.resize(nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i) {
    const SweptNode& node = nodes[i];
    SearchNode& out = path->search_nodes[i];
    Eigen::Vector3d moved;
    for (int a = 0; a < 3; ++a) {
      out.centre[a] = static_cast<float>(node.centre_world[a]);
      moved[a] = std::abs(static_cast<double>(out.centre[a]) - node.centre_world[a]);
      out.half_extents_m[a] = round_up(node.half_extents_m[a] + moved[a]);
    }
    out.radius_m = round_up(node.radius_m + moved.norm());
    out.children = node.first_child < 0 ? 0u : static_cast<uint32_t>(node.first_child);
    if (node.configuration < 0) out.children |= kSeveralConfigurations;
  }
}

}  // namespace

ObservationModel::ObservationModel(const model::HandModel& hand, const model::ObjectModel& object,
                                   const geometry::SignedDistanceField& sdf,
                                   ExecutionContext& context, ObservationModelConfig config)
    : hand_(hand), object_(object), sdf_(sdf), context_(context), config_(config) {
  ThrowIfInvalid(config_, "ObservationModelConfig");
  if (object.mesh.vertices.empty()) {
    TACTEX_THROW("ObservationModel: object '" << object.name << "' has an empty mesh");
  }
  // The object's horizontal radius (for the cell-size inflation).
  for (const Eigen::Vector3d& v : object.mesh.vertices) {
    object_horizontal_radius_m_ = std::max(object_horizontal_radius_m_, std::hypot(v.x(), v.y()));
  }

  // Each link's samples, thinned to one per cube of the configured edge.
  link_points_.resize(hand.links().size());
  std::vector<std::map<std::tuple<long, long, long>, bool>> occupied(hand.links().size());
  for (const model::SurfaceSample& sample : hand.surface_samples()) {
    TACTEX_CHECK(sample.link >= 0 && sample.link < static_cast<int>(link_points_.size()));
    if (config_.penetration_sample_spacing_m > 0.0) {
      const Eigen::Vector3d cube = sample.point_in_link / config_.penetration_sample_spacing_m;
      const auto key = std::make_tuple(static_cast<long>(std::floor(cube.x())),
                                       static_cast<long>(std::floor(cube.y())),
                                       static_cast<long>(std::floor(cube.z())));
      if (!occupied[sample.link].emplace(key, true).second) continue;
    }
    link_points_[sample.link].push_back(sample.point_in_link);
  }

  BuildInterior();
}

void ObservationModel::BuildInterior() {
  // The nodes with a negative value, and the cells with such a corner: the trilinear
  // interpolant is negative nowhere else, so no point outside these cells penetrates.
  const Eigen::Vector3i& dims = sdf_.dims();
  Eigen::Vector3i low = dims, high = -Eigen::Vector3i::Ones();
  for (int k = 0; k < dims.z(); ++k) {
    for (int j = 0; j < dims.y(); ++j) {
      for (int i = 0; i < dims.x(); ++i) {
        if (!(sdf_.node(i, j, k) < 0.0f)) continue;
        low = low.cwiseMin(Eigen::Vector3i(i, j, k));
        high = high.cwiseMax(Eigen::Vector3i(i, j, k));
      }
    }
  }
  if ((low.array() > high.array()).any()) {
    // Nothing inside: every point is clear. An empty box.
    interior_low_ = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    interior_high_ = -interior_low_;
    return;
  }
  // The box of those cells (the nodes' box grown by a voxel).
  const double h = sdf_.resolution_m();
  interior_low_ = sdf_.origin() + h * (low.cast<double>() - Eigen::Vector3d::Ones());
  interior_high_ = sdf_.origin() + h * (high.cast<double>() + Eigen::Vector3d::Ones());
}

int ObservationModel::num_penetration_samples() const {
  int n = 0;
  for (const std::vector<Eigen::Vector3d>& points : link_points_) {
    n += static_cast<int>(points.size());
  }
  return n;
}

double TermValues::min_residual_sigmas() const {
  double best = std::numeric_limits<double>::infinity();
  for (double z : residual_sigmas) best = std::min(best, z);
  return best;
}

std::vector<double> ObservationLikelihood::Total(const std::vector<bool>& keep) const {
  TACTEX_CHECK(keep.empty() || keep.size() == terms.size());
  std::vector<double> total(num_poses, 0.0);
  for (size_t t = 0; t < terms.size(); ++t) {
    if (!keep.empty() && !keep[t]) continue;
    for (int n = 0; n < num_poses; ++n) total[n] += terms[t].log_likelihood[n];
  }
  return total;
}

ObservationModel::Prepared ObservationModel::Prepare(const Observation& observation) const {
  Prepared prepared;
  // Per swept-path factor, its swept points (world) and the checked configuration of each.
  std::vector<std::vector<Eigen::Vector3d>> swept_points;
  std::vector<std::vector<int>> swept_configurations;
  std::vector<std::vector<Eigen::Vector3d>> felt_points;  // per felt factor, the hand's points
  const MotionObservation& arm = observation.motions[static_cast<int>(Motion::kArm)];
  // The arm stopped on a touch: a tactile reading, or one the wrist felt.
  const bool arm_contact = !arm.contacts.empty() || arm.felt;
  if (arm.felt && !arm.contacts.empty()) {
    TACTEX_THROW("Observation: the arm motion is felt at the wrist and has contacts; a felt stop "
                 "has no tactile reading");
  }
  for (int m = 0; m < kNumMotions; ++m) {
    const MotionObservation& motion = observation.motions[m];
    const Motion kind = static_cast<Motion>(m);
    if (motion.motion != kind) {
      TACTEX_THROW("Observation: motions[" << m << "] is labelled " << MotionName(motion.motion)
                                           << ", expected " << MotionName(kind));
    }
    for (const HandConfiguration& config : motion.swept_path) {
      if (!IsFinite(config)) {
        TACTEX_THROW("Observation: the " << MotionName(kind)
                                         << " swept path holds a non-finite configuration");
      }
    }

    // The swept-path factor: checked configurations of the moving part, on [ψ] (the path
    // less its tail when the motion made contact, less its head after an arm contact).
    double total = 0.0;
    for (size_t i = 1; i < motion.swept_path.size(); ++i) {
      total += Travel(motion.swept_path[i - 1], motion.swept_path[i], kind, config_);
    }
    if (motion.felt && kind != Motion::kArm) {
      TACTEX_THROW("Observation: the " << MotionName(kind)
                                       << " motion is felt; only the arm's can be");
    }
    const double tail = motion.contacts.empty() && !motion.felt
                            ? 0.0
                            : (kind == Motion::kArm ? config_.arm_tail_m : config_.finger_tail_rad);
    const double head = kind != Motion::kArm && arm_contact ? config_.finger_head_rad : 0.0;
    // A contact motion shorter than its tail leaves nothing to check.
    const bool trimmed_away = tail > 0.0 && total - tail < head;
    const std::vector<PathPoint> points =
        trimmed_away ? std::vector<PathPoint>{}
                     : ResamplePath(TrimPath(motion.swept_path, kind, head, total - tail, config_),
                                    kind, config_);
    // The moving part: the whole hand, or the finger's links that move along the path.
    std::vector<int> moving;
    if (kind == Motion::kArm) {
      for (size_t l = 0; l < hand_.links().size(); ++l) moving.push_back(static_cast<int>(l));
    } else if (!points.empty()) {
      const int finger = m - 1;
      const std::vector<Eigen::Isometry3d> first = hand_.LinkPoses(motion.swept_path.front());
      std::vector<bool> moves(hand_.links().size(), false);
      for (const HandConfiguration& config : motion.swept_path) {
        const std::vector<Eigen::Isometry3d> poses = hand_.LinkPoses(config);
        for (size_t l = 0; l < poses.size(); ++l) {
          if (hand_.links()[l].finger != finger) continue;
          if ((poses[l].translation() - first[l].translation()).norm() > kStaticLinkTolerance ||
              RotationAngle(poses[l].linear(), first[l].linear()) > kStaticLinkTolerance) {
            moves[l] = true;
          }
        }
      }
      for (size_t l = 0; l < moves.size(); ++l) {
        if (moves[l]) moving.push_back(static_cast<int>(l));
      }
    }
    std::erase_if(moving, [&](int l) { return link_points_[l].empty(); });
    if (!points.empty() && !moving.empty()) {
      // Every sample of the moving part at every checked configuration, less those outside
      // the interior box's heights (which poses on the table do not change).
      std::vector<Eigen::Vector3d>& world = swept_points.emplace_back();
      std::vector<int>& configurations = swept_configurations.emplace_back();
      for (size_t k = 0; k < points.size(); ++k) {
        const std::vector<Eigen::Isometry3d> poses = hand_.LinkPoses(points[k].config);
        for (int l : moving) {
          for (const Eigen::Vector3d& sample : link_points_[l]) {
            const Eigen::Vector3d p = poses[l] * sample;
            if (p.z() < interior_low_.z() || p.z() > interior_high_.z()) continue;
            world.push_back(p);
            configurations.push_back(static_cast<int>(k));
          }
        }
      }
      PreparedPath path;
      path.term = static_cast<int>(prepared.terms.size());
      prepared.terms.push_back({.kind = TermKind::kSweptPath, .motion = kind});
      prepared.paths.push_back(std::move(path));
    }

    // One factor per contact reading.
    for (size_t c = 0; c < motion.contacts.size(); ++c) {
      const ContactReading& reading = motion.contacts[c];
      std::ostringstream what;
      what << MotionName(kind) << " contact " << c;
      PreparedContact contact = PrepareContact(reading, hand_, config_, what.str());
      contact.term = static_cast<int>(prepared.terms.size());
      prepared.terms.push_back({.kind = TermKind::kContact,
                                .motion = kind,
                                .contact = static_cast<int>(c),
                                .sensor = reading.sensor});
      prepared.contacts.push_back(contact);
    }

    // The felt factor: the whole hand at the stop.
    if (motion.felt) {
      if (!IsFinite(motion.stop)) {
        TACTEX_THROW("Observation: the felt arm stop is not a finite configuration");
      }
      std::vector<Eigen::Vector3d>& world = felt_points.emplace_back();
      const std::vector<Eigen::Isometry3d> poses = hand_.LinkPoses(motion.stop);
      PreparedFelt felt;
      felt.term = static_cast<int>(prepared.terms.size());
      felt.table_gap_m = std::numeric_limits<double>::infinity();
      for (size_t l = 0; l < poses.size(); ++l) {
        for (const Eigen::Vector3d& sample : link_points_[l]) {
          world.push_back(poses[l] * sample);
          felt.table_gap_m = std::min(felt.table_gap_m, world.back().z());
        }
      }
      felt.table_gap_m = std::max(felt.table_gap_m, 0.0);
      prepared.terms.push_back({.kind = TermKind::kFelt, .motion = kind});
      prepared.felts.push_back(std::move(felt));
    }
  }
  for (size_t f = 0; f < prepared.felts.size(); ++f) {
    BuildSweptTree(felt_points[f], std::vector<int>(felt_points[f].size(), 0),
                   config_.leaf_radius_m, &prepared.felts[f].hand);
  }
  // The motions' trees, side by side (each depends only on its points).
  ParallelFor(context_, static_cast<int>(prepared.paths.size()), config_.num_threads, 1,
              [&](int begin, int end, int) {
                for (int p = begin; p < end; ++p) {
                  BuildSweptTree(swept_points[p], swept_configurations[p], config_.leaf_radius_m,
                                 &prepared.paths[p]);
                }
              });
  return prepared;
}

namespace {

// SignedDistanceField::DistanceAndGradient inlined for the search: the same interpolant of
// the same values, but for the coordinates scaled by the inverse resolution rather than
// divided by it (a few ulps apart; the search's slack covers far more).
class FieldLookup {
 public:
  explicit FieldLookup(const geometry::SignedDistanceField& sdf)
      : values_(sdf.values().data()),
        origin_(sdf.origin()),
        high_(sdf.max_corner()),
        dims_(sdf.dims()),
        row_(dims_.x()),
        slice_(static_cast<size_t>(dims_.x()) * dims_.y()),
        inverse_resolution_(1.0 / sdf.resolution_m()) {}

  // The field at (x, y, z) (object frame), and with kGradient its gradient.
  template <bool kGradient>
  double Value(double x, double y, double z, double* gx = nullptr, double* gy = nullptr,
               double* gz = nullptr) const {
    const double cx = std::clamp(x, origin_.x(), high_.x());
    const double cy = std::clamp(y, origin_.y(), high_.y());
    const double cz = std::clamp(z, origin_.z(), high_.z());
    const double ux = (cx - origin_.x()) * inverse_resolution_;
    const double uy = (cy - origin_.y()) * inverse_resolution_;
    const double uz = (cz - origin_.z()) * inverse_resolution_;
    const int i = std::min(static_cast<int>(ux), dims_.x() - 2);
    const int j = std::min(static_cast<int>(uy), dims_.y() - 2);
    const int k = std::min(static_cast<int>(uz), dims_.z() - 2);
    const double tx = ux - i, ty = uy - j, tz = uz - k;
    // The cell's eight nodes (SignedDistanceField::node's layout), from one index.
    const float* const v = values_ + (static_cast<size_t>(k) * dims_.y() + j) * dims_.x() + i;
    const double c000 = v[0], c100 = v[1];
    const double c010 = v[row_], c110 = v[row_ + 1];
    const double c001 = v[slice_], c101 = v[slice_ + 1];
    const double c011 = v[slice_ + row_], c111 = v[slice_ + row_ + 1];
    // As SignedDistanceField: along x, then y, then z.
    const double c00 = c000 + tx * (c100 - c000);
    const double c10 = c010 + tx * (c110 - c010);
    const double c01 = c001 + tx * (c101 - c001);
    const double c11 = c011 + tx * (c111 - c011);
    const double c0 = c00 + ty * (c10 - c00);
    const double c1 = c01 + ty * (c11 - c01);
    if constexpr (kGradient) {
      const double dx0 = (c100 - c000) + ty * ((c110 - c010) - (c100 - c000));
      const double dx1 = (c101 - c001) + ty * ((c111 - c011) - (c101 - c001));
      *gx = (dx0 + tz * (dx1 - dx0)) * inverse_resolution_;
      *gy = ((c10 - c00) + tz * ((c11 - c01) - (c10 - c00))) * inverse_resolution_;
      *gz = (c1 - c0) * inverse_resolution_;
    }
    const double value = c0 + tz * (c1 - c0);
    const double ox = x - cx, oy = y - cy, oz = z - cz;
    const double outside2 = ox * ox + oy * oy + oz * oz;
    if (outside2 == 0.0) return value;
    // Beyond the grid the field grows with the distance to its box.
    const double outside = std::sqrt(outside2);
    if constexpr (kGradient) {
      if (ox != 0.0) *gx = ox / outside;
      if (oy != 0.0) *gy = oy / outside;
      if (oz != 0.0) *gz = oz / outside;
    }
    return value + outside;
  }

 private:
  const float* values_;
  Eigen::Vector3d origin_;
  Eigen::Vector3d high_;
  Eigen::Vector3i dims_;
  size_t row_;    // node (i, j + 1, k) − node (i, j, k)
  size_t slice_;  // node (i, j, k + 1) − node (i, j, k)
  double inverse_resolution_;
};

// A node of a swept-point tree on the branch-and-bound queue.
struct QueueEntry {
  double upper_bound = 0.0;
  int node = 0;
};

bool operator<(const QueueEntry& a, const QueueEntry& b) { return a.upper_bound < b.upper_bound; }

// Per-thread work space, a cache line of its own: the counters change with every query, and
// two threads writing to one line would stall each other.
struct alignas(64) Scratch {
  std::vector<QueueEntry> queue;
  long path_queries = 0;  // SDF queries, for ObservationLikelihood's diagnostics
  long node_queries = 0;
  long sample_queries = 0;
};

// The swept-path factor G(d*; 0, σ²) for one cell spread: σp² plus the spread of the
// object's outline over the cell, and the depth from which a pose counts as ruled out.
struct PenetrationGaussian {
  double variance = 0.0;
  double sigma = 0.0;
  double log_normalizer = 0.0;
  double cap_m = 0.0;  // max_penetration_sigmas · σ
};

PenetrationGaussian MakePenetrationGaussian(const ObservationModelConfig& config,
                                            double position_variance_m2,
                                            double rotation_variance_rad2,
                                            double object_horizontal_radius_m) {
  PenetrationGaussian g;
  g.variance = config.sigma_penetration_m * config.sigma_penetration_m + position_variance_m2 +
               object_horizontal_radius_m * object_horizontal_radius_m * rotation_variance_rad2;
  g.sigma = std::sqrt(g.variance);
  g.log_normalizer = LogGaussian(0.0, g.variance);
  g.cap_m = config.max_penetration_sigmas * g.sigma;
  return g;
}

// The deepest penetration of one motion's swept points at one pose: best-first branch and
// bound over its tree. A box of points within r of its centre, at signed distance d, holds
// no point deeper than −d + r (+ slack), and none shallower than −d − r. Found to within the
// configured tolerance, and capped at `cap_m`.
class PenetrationSearch {
 public:
  // `interior_low` and `interior_high` bound (object frame) where the SDF is negative.
  PenetrationSearch(const geometry::SignedDistanceField& sdf, const ObservationModelConfig& config,
                    const Eigen::Vector3d& interior_low, const Eigen::Vector3d& interior_high,
                    double cap_m)
      : field_(sdf),
        slack_(config.bound_slack_voxels * sdf.resolution_m()),
        cap_(cap_m),
        tolerance_(config.penetration_tolerance_m),
        tolerance_fraction_(config.penetration_tolerance_fraction),
        oriented_(config.oriented_bounds),
        low_x_(interior_low.x()),
        low_y_(interior_low.y()),
        low_z_(interior_low.z()),
        high_x_(interior_high.x()),
        high_y_(interior_high.y()),
        high_z_(interior_high.z()),
        interior_centre_x_(0.5 * (low_x_ + high_x_)),
        interior_centre_y_(0.5 * (low_y_ + high_y_)),
        interior_half_x_(0.5 * (high_x_ - low_x_)),
        interior_half_y_(0.5 * (high_y_ - low_y_)) {}

  double Deepest(const PreparedPath& path, const PoseFrame& frame, Scratch& scratch) const {
    if (path.nodes.empty()) return 0.0;
    const SearchNode* nodes = path.search_nodes.data();
    const auto bound = [&](uint32_t index) { return Bound(nodes[index], frame, scratch); };

    std::vector<QueueEntry>& queue = scratch.queue;
    queue.clear();
    double best = 0.0;
    double threshold = tolerance_;  // what a node's bound must exceed to be worth opening
    // Best-first: the node with the highest bound is opened next. A child that is at least
    // as high as every queued node would be popped next, so it is opened at once.
    int current = 0;
    const double root = bound(0);
    if (root == kCapped) return cap_;
    if (!(root > threshold)) return best;
    while (true) {
      if (current < 0) {
        if (queue.empty() || !(queue.front().upper_bound > threshold)) break;
        current = queue.front().node;
        std::pop_heap(queue.begin(), queue.end());
        queue.pop_back();
      }
      const uint32_t children = nodes[current].children & ~kSeveralConfigurations;
      if (children != 0) {
        double high = bound(children), low = bound(children + 1);
        if (high == kCapped || low == kCapped) return cap_;
        uint32_t high_index = children, low_index = children + 1;
        if (low > high) {
          std::swap(high, low);
          std::swap(high_index, low_index);
        }
        current = -1;
        if (high > threshold) {
          if (queue.empty() || high >= queue.front().upper_bound) {
            current = static_cast<int>(high_index);
          } else {
            Push(high, high_index, queue);
          }
          if (low > threshold) Push(low, low_index, queue);
        }
        continue;
      }
      const SweptNode& leaf = path.nodes[current];
      current = -1;
      scratch.sample_queries += leaf.end - leaf.begin;
      for (int i = leaf.begin; i < leaf.end; ++i) {
        const Eigen::Vector3d p = frame.Point(path.points_world[i]);
        // Outside the interior box the field is not negative.
        // (One branch for the six tests: which one fails is unpredictable.)
        if ((p.x() < low_x_) | (p.x() > high_x_) | (p.y() < low_y_) | (p.y() > high_y_) |
            (p.z() < low_z_) | (p.z() > high_z_)) {
          continue;
        }
        const double depth = -field_.Value<false>(p.x(), p.y(), p.z());
        if (depth > best) {
          best = depth;
          if (best >= cap_) return cap_;
          threshold = best + tolerance_ + tolerance_fraction_ * best;
        }
      }
    }
    return best;
  }

 private:
  // The tangent-plane bound's allowance for curved level sets: r² / (2 R), R = 2 cm.
  static constexpr double kInverseTwiceCurvatureRadius = 1.0 / (2.0 * 0.02);
  // Bound's values for a node that holds no penetrating point, and for one that holds only
  // points cap_ deep.
  static constexpr double kClear = -std::numeric_limits<double>::infinity();
  static constexpr double kCapped = std::numeric_limits<double>::infinity();

  static void Push(double upper, uint32_t index, std::vector<QueueEntry>& queue) {
    queue.push_back({upper, static_cast<int>(index)});
    std::push_heap(queue.begin(), queue.end());
  }

  // An upper bound on the depth of the node's points at the pose `frame`: kClear when no
  // point penetrates, kCapped when every point is cap_ deep.
  double Bound(const SearchNode& node, const PoseFrame& frame, Scratch& scratch) const {
    const double wx = node.centre[0] - frame.tx, wy = node.centre[1] - frame.ty;
    const double x = frame.c * wx + frame.s * wy;
    const double y = -frame.s * wx + frame.c * wy;
    const double z = node.centre[2];
    const double r = node.radius_m;
    // A node whose box (axis-aligned around its rotated box) or sphere is clear of the
    // interior box holds no penetrating point.
    const double hx = node.half_extents_m[0], hy = node.half_extents_m[1];
    const double hz = node.half_extents_m[2];
    const double ac = std::abs(frame.c), as = std::abs(frame.s);
    const double bx = ac * hx + as * hy, by = as * hx + ac * hy, bz = hz;
    const double ex = std::max({low_x_ - x, x - high_x_, 0.0});
    const double ey = std::max({low_y_ - y, y - high_y_, 0.0});
    const double ez = std::max({low_z_ - z, z - high_z_, 0.0});
    // ... or separated along the world's x or y axis (the node box's own sides). (One
    // branch for all the tests.)
    const double dx = x - interior_centre_x_, dy = y - interior_centre_y_;
    if ((ex > bx) | (ey > by) | (ez > bz) | (ex * ex + ey * ey + ez * ez > r * r) |
        (std::abs(frame.c * dx - frame.s * dy) >
         hx + ac * interior_half_x_ + as * interior_half_y_) |
        (std::abs(frame.s * dx + frame.c * dy) >
         hy + as * interior_half_x_ + ac * interior_half_y_)) {
      return kClear;
    }
    double gx, gy, gz;
    const double d = field_.Value<true>(x, y, z, &gx, &gy, &gz);
    if (node.children & kSeveralConfigurations) {
      ++scratch.path_queries;
    } else {
      ++scratch.node_queries;
    }
    if (-d - r - slack_ >= cap_) return kCapped;
    double upper = -d + r + slack_;
    if (oriented_) {
      // Depth rises along −∇SDF (object frame); the box (world) reaches this far along it.
      const double rise_x = frame.c * gx - frame.s * gy;
      const double rise_y = frame.s * gx + frame.c * gy;
      const double reach = std::abs(rise_x) * hx + std::abs(rise_y) * hy + std::abs(gz) * hz;
      upper = std::min(upper, -d + reach + slack_ + r * r * kInverseTwiceCurvatureRadius);
    }
    return upper;
  }

  const FieldLookup field_;
  const double slack_;
  const double cap_;
  const double tolerance_;
  const double tolerance_fraction_;
  const bool oriented_;
  const double low_x_, low_y_, low_z_;
  const double high_x_, high_y_, high_z_;
  const double interior_centre_x_, interior_centre_y_;
  const double interior_half_x_, interior_half_y_;
};

// The felt factor G(g; 0, σ²) for one cell spread: σf² plus the spread of the object's
// outline over the cell, as the swept-path factor's.
PenetrationGaussian MakeFeltGaussian(const ObservationModelConfig& config,
                                     double position_variance_m2, double rotation_variance_rad2,
                                     double object_horizontal_radius_m) {
  ObservationModelConfig felt = config;
  felt.sigma_penetration_m = config.sigma_felt_m;
  return MakePenetrationGaussian(felt, position_variance_m2, rotation_variance_rad2,
                                 object_horizontal_radius_m);
}

// The gap between the hand's points at a felt stop and the object at one pose: the least
// signed distance of any point (0 when one penetrates), by best-first branch and bound over
// their tree. A node of points within r of its centre, at signed distance d, holds no point
// nearer than d − r (− slack). Found to within `tolerance_m`, and capped at `cap_m`.
double NearestGap(const PreparedPath& hand, const PoseFrame& frame, const FieldLookup& field,
                  double slack_m, double tolerance_m, double cap_m, Scratch& scratch) {
  if (hand.nodes.empty()) return cap_m;
  std::vector<QueueEntry>& queue = scratch.queue;  // upper_bound holds −(lower bound)
  queue.clear();
  double best = cap_m;
  const auto push = [&](int index) {
    const SweptNode& node = hand.nodes[index];
    const Eigen::Vector3d c = frame.Point(node.centre_world);
    ++scratch.node_queries;
    const double lower = field.Value<false>(c.x(), c.y(), c.z()) - node.radius_m - slack_m;
    if (lower < best - tolerance_m) {
      queue.push_back({-lower, index});
      std::push_heap(queue.begin(), queue.end());
    }
  };
  push(0);
  while (!queue.empty()) {
    const QueueEntry entry = queue.front();
    if (!(-entry.upper_bound < best - tolerance_m)) break;
    std::pop_heap(queue.begin(), queue.end());
    queue.pop_back();
    const SweptNode& node = hand.nodes[entry.node];
    if (node.first_child >= 0) {
      push(node.first_child);
      push(node.first_child + 1);
      continue;
    }
    scratch.sample_queries += node.end - node.begin;
    for (int i = node.begin; i < node.end; ++i) {
      const Eigen::Vector3d p = frame.Point(hand.points_world[i]);
      best = std::min(best, field.Value<false>(p.x(), p.y(), p.z()));
      if (best <= 0.0) return 0.0;
    }
  }
  return best;
}

// d_l and d_n of a reading at `location` with unit `normal`, both in the object frame.
ContactResiduals ResidualsInObjectFrame(const Eigen::Vector3d& location,
                                        const Eigen::Vector3d& normal, const FieldLookup& field) {
  Eigen::Vector3d gradient;
  const double distance = std::abs(field.Value<true>(location.x(), location.y(), location.z(),
                                                     &gradient.x(), &gradient.y(), &gradient.z()));
  const double gradient_norm = gradient.norm();
  const double angle = gradient_norm > 1e-12
                           ? std::acos(std::clamp(normal.dot(gradient) / gradient_norm, -1.0, 1.0))
                           : 0.5 * kPi;
  return {distance, angle};
}

// One contact reading's factor G(d_l; 0, σl²) · N(d_n) at one pose (N the normal's Gaussian,
// mixed with a uniform angle when the reading's outlier weight is > 0), σl² inflated by the
// cell's spread at the reading's radius: its log and its standardized residual.
struct ContactFactor {
  double log_likelihood = 0.0;
  double residual_sigmas = 0.0;
};

// d_l and d_n of a pad read on its face, in the object frame: the least |SDF| over the
// site box's mid-plane rectangle, less the half thickness (0 once the surface is within it),
// and the angle where it is least. The least is found by alternating projections between
// the rectangle and the surface (each point's nearest surface point, p − SDF(p) ∇SDF(p),
// clamped back into the rectangle), from the best of the centre and the four corners:
// exact for a plane at any tilt, a local minimum elsewhere; at most nine lookups.
ContactResiduals FaceResidualsInObjectFrame(const PreparedContact& contact,
                                            const Eigen::Vector3d& centre,
                                            const Eigen::Vector3d& normal, const PoseFrame& frame,
                                            const FieldLookup& field) {
  constexpr int kProjections = 4;
  constexpr double kConverged = 2e-4;  // metres of in-plane motion
  const Eigen::Vector3d u = frame.Vector(contact.face_u_world);
  const Eigen::Vector3d v = frame.Vector(contact.face_v_world);
  const Eigen::Vector3d& half = contact.face_half_size_m;
  struct Probe {
    double a = 0.0, b = 0.0;  // in-plane coordinates along u and v
    double value = 0.0;       // SDF, signed
    Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
  };
  const auto probe = [&](double a, double b) {
    Probe p{.a = a, .b = b};
    const Eigen::Vector3d x = centre + a * u + b * v;
    p.value =
        field.Value<true>(x.x(), x.y(), x.z(), &p.gradient.x(), &p.gradient.y(), &p.gradient.z());
    return p;
  };
  Probe best = probe(0.0, 0.0);
  for (const auto& [a, b] : {std::pair{-1.0, -1.0}, {-1.0, 1.0}, {1.0, -1.0}, {1.0, 1.0}}) {
    if (std::abs(best.value) <= half.z()) break;
    const Probe corner = probe(a * half.x(), b * half.y());
    if (std::abs(corner.value) < std::abs(best.value)) best = corner;
  }
  for (int i = 0; i < kProjections && std::abs(best.value) > half.z(); ++i) {
    const double gradient_norm = best.gradient.norm();
    if (gradient_norm < 1e-12) break;
    // The nearest surface point, in the rectangle's coordinates, clamped into it.
    const Eigen::Vector3d step = -best.value / gradient_norm * (best.gradient / gradient_norm);
    const double a = std::clamp(best.a + step.dot(u), -half.x(), half.x());
    const double b = std::clamp(best.b + step.dot(v), -half.y(), half.y());
    if (std::abs(a - best.a) + std::abs(b - best.b) < kConverged) break;
    const Probe next = probe(a, b);
    if (std::abs(next.value) >= std::abs(best.value)) break;
    best = next;
  }
  const double gradient_norm = best.gradient.norm();
  const double angle =
      gradient_norm > 1e-12
          ? std::acos(std::clamp(normal.dot(best.gradient) / gradient_norm, -1.0, 1.0))
          : 0.5 * kPi;
  return {std::max(0.0, std::abs(best.value) - half.z()), angle};
}

ContactFactor EvaluateContact(const PreparedContact& contact, const PoseFrame& frame,
                              const FieldLookup& field, double position_variance_m2,
                              double rotation_variance_rad2) {
  const Eigen::Vector3d location = frame.Point(contact.location_world);
  const Eigen::Vector3d normal = frame.Vector(contact.normal_world);
  const auto [distance, angle] =
      contact.on_face ? FaceResidualsInObjectFrame(contact, location, normal, frame, field)
                      : ResidualsInObjectFrame(location, normal, field);
  const double radius2 = location.x() * location.x() + location.y() * location.y();
  const double location_variance = contact.sigma_location_m * contact.sigma_location_m +
                                   position_variance_m2 + radius2 * rotation_variance_rad2;
  const double normal_variance = contact.sigma_normal_rad * contact.sigma_normal_rad;
  const double location_residual = distance / std::sqrt(location_variance);
  const double w = contact.normal_outlier_weight;
  if (w == 0.0) {
    return {LogGaussian(distance, location_variance) + LogGaussian(angle, normal_variance),
            std::max(location_residual, angle / contact.sigma_normal_rad)};
  }
  // log((1 − w) G(d_n; 0, σn²) + w / π), and no residual for the normal: the uniform
  // component explains any.
  const double inlier = std::log1p(-w) + LogGaussian(angle, normal_variance);
  const double outlier = std::log(w / kPi);
  const double top = std::max(inlier, outlier);
  return {LogGaussian(distance, location_variance) + top +
              std::log(std::exp(inlier - top) + std::exp(outlier - top)),
          location_residual};
}

// The factors of one prepared observation at any pose, for one cell spread.
class FactorEvaluator {
 public:
  // `interior_low` and `interior_high` as PenetrationSearch's.
  FactorEvaluator(std::span<const PreparedPath> paths, std::span<const PreparedContact> contacts,
                  std::span<const PreparedFelt> felts, const geometry::SignedDistanceField& sdf,
                  const ObservationModelConfig& config, const Eigen::Vector3d& interior_low,
                  const Eigen::Vector3d& interior_high, double object_horizontal_radius_m,
                  double position_variance_m2, double rotation_variance_rad2)
      : paths_(paths),
        contacts_(contacts),
        felts_(felts),
        field_(sdf),
        slack_m_(config.bound_slack_voxels * sdf.resolution_m()),
        tolerance_m_(config.penetration_tolerance_m),
        position_variance_m2_(position_variance_m2),
        rotation_variance_rad2_(rotation_variance_rad2),
        gaussian_(MakePenetrationGaussian(config, position_variance_m2, rotation_variance_rad2,
                                          object_horizontal_radius_m)),
        felt_gaussian_(MakeFeltGaussian(config, position_variance_m2, rotation_variance_rad2,
                                        object_horizontal_radius_m)),
        search_(sdf, config, interior_low, interior_high, gaussian_.cap_m) {}

  // The factors at poses[begin, end) (at most kCellsPerChunk) into `*terms`: motion by
  // motion, so that one tree stays in the cache, then the contacts.
  void EvaluateChunk(std::span<const geometry::TablePose> poses, int begin, int end,
                     std::vector<TermValues>* terms, Scratch& scratch) const {
    std::array<PoseFrame, kCellsPerChunk> frames;
    for (int n = begin; n < end; ++n) {
      // Neighbouring cells mostly share θ (x varies fastest): its cosine and sine once.
      if (n > begin && poses[n].theta_rad == poses[n - 1].theta_rad) {
        frames[n - begin] = frames[n - begin - 1];
        frames[n - begin].tx = poses[n].x_m;
        frames[n - begin].ty = poses[n].y_m;
      } else {
        frames[n - begin] = PoseFrame(poses[n]);
      }
    }
    for (const PreparedPath& path : paths_) {
      TermValues& term = (*terms)[path.term];
      for (int n = begin; n < end; ++n) {
        const double depth = search_.Deepest(path, frames[n - begin], scratch);
        term.log_likelihood[n] =
            -0.5 * depth * depth / gaussian_.variance + gaussian_.log_normalizer;
        term.residual_sigmas[n] = depth / gaussian_.sigma;
      }
    }
    for (int n = begin; n < end; ++n) {
      for (const PreparedContact& contact : contacts_) {
        const ContactFactor factor = EvaluateContact(
            contact, frames[n - begin], field_, position_variance_m2_, rotation_variance_rad2_);
        TermValues& term = (*terms)[contact.term];
        term.log_likelihood[n] = factor.log_likelihood;
        term.residual_sigmas[n] = factor.residual_sigmas;
      }
    }
    for (const PreparedFelt& felt : felts_) {
      TermValues& term = (*terms)[felt.term];
      const double cap = felt_gaussian_.cap_m;
      for (int n = begin; n < end; ++n) {
        const double gap =
            std::min({felt.table_gap_m, cap,
                      NearestGap(felt.hand, frames[n - begin], field_, slack_m_, tolerance_m_,
                                 cap, scratch)});
        term.log_likelihood[n] =
            -0.5 * gap * gap / felt_gaussian_.variance + felt_gaussian_.log_normalizer;
        term.residual_sigmas[n] = gap / felt_gaussian_.sigma;
      }
    }
  }

 private:
  std::span<const PreparedPath> paths_;
  std::span<const PreparedContact> contacts_;
  std::span<const PreparedFelt> felts_;
  const FieldLookup field_;
  double slack_m_;
  double tolerance_m_;
  double position_variance_m2_;
  double rotation_variance_rad2_;
  PenetrationGaussian gaussian_;
  PenetrationGaussian felt_gaussian_;
  PenetrationSearch search_;
};

// The result's factors with room for one value per pose.
ObservationLikelihood EmptyLikelihood(std::vector<TermValues> terms, size_t num_poses) {
  ObservationLikelihood result;
  result.num_poses = static_cast<int>(num_poses);
  result.terms = std::move(terms);
  for (TermValues& term : result.terms) {
    term.log_likelihood.assign(num_poses, 0.0);
    term.residual_sigmas.assign(num_poses, 0.0);
  }
  return result;
}

// The SDF queries of every worker, into the result's diagnostics.
void AddQueryCounts(const std::vector<Scratch>& scratch, ObservationLikelihood* result) {
  for (const Scratch& space : scratch) {
    result->path_queries += space.path_queries;
    result->node_queries += space.node_queries;
    result->sample_queries += space.sample_queries;
  }
}

}  // namespace

ObservationLikelihood ObservationModel::EvaluateImpl(std::span<const geometry::TablePose> poses,
                                                     const CellSpread& spread,
                                                     const Observation& observation) const {
  const auto start = std::chrono::steady_clock::now();
  Prepared prepared = Prepare(observation);
  ObservationLikelihood result = EmptyLikelihood(std::move(prepared.terms), poses.size());
  const FactorEvaluator evaluator(prepared.paths, prepared.contacts, prepared.felts, sdf_,
                                  config_, interior_low_,
                                  interior_high_, object_horizontal_radius_m_,
                                  spread.position_variance_m2, spread.rotation_variance_rad2);
  // Chunks of poses on the context's threads; a pose's values do not depend on which.
  std::vector<Scratch> scratch(config_.num_threads);
  ParallelFor(context_, static_cast<int>(poses.size()), config_.num_threads, kCellsPerChunk,
              [&](int chunk_begin, int chunk_end, int worker) {
                // (One thread gets the whole range as one chunk.)
                for (int begin = chunk_begin; begin < chunk_end; begin += kCellsPerChunk) {
                  evaluator.EvaluateChunk(poses, begin, std::min(chunk_end, begin + kCellsPerChunk),
                                          &result.terms, scratch[worker]);
                }
              });
  AddQueryCounts(scratch, &result);
  result.evaluate_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

ObservationLikelihood ObservationModel::Evaluate(const belief::PoseGrid& grid,
                                                 std::span<const int> cells,
                                                 const Observation& observation) const {
  // The canonical poses, from each axis's values computed once (PoseGrid::CanonicalPose's).
  const std::array<std::vector<double>, belief::kNumAxes> axis_values = {
      grid.AxisValues(belief::Axis::kX), grid.AxisValues(belief::Axis::kY),
      grid.AxisValues(belief::Axis::kTheta)};
  const int nx = grid.count(belief::Axis::kX), ny = grid.count(belief::Axis::kY);
  std::vector<geometry::TablePose> poses;
  poses.reserve(cells.size());
  for (int cell : cells) {
    TACTEX_CHECK(cell >= 0 && cell < grid.num_cells());
    poses.push_back({axis_values[0][cell % nx], axis_values[1][(cell / nx) % ny],
                     axis_values[2][cell / (nx * ny)]});
  }
  CellSpread spread;
  if (config_.inflate_for_cell_size) {
    const double dx = grid.cell_size(belief::Axis::kX);
    const double dy = grid.cell_size(belief::Axis::kY);
    const double dt = grid.cell_size(belief::Axis::kTheta);
    spread.position_variance_m2 = (dx * dx + dy * dy) / 24.0;
    spread.rotation_variance_rad2 = dt * dt / 24.0;
  }
  ObservationLikelihood result = EvaluateImpl(poses, spread, observation);
  result.cells.assign(cells.begin(), cells.end());
  return result;
}

ObservationLikelihood ObservationModel::EvaluatePoses(std::span<const geometry::TablePose> poses,
                                                      const Observation& observation) const {
  for (const geometry::TablePose& pose : poses) {
    if (!pose.IsFinite()) TACTEX_THROW("ObservationModel: a pose is not finite");
  }
  return EvaluateImpl(poses, CellSpread{}, observation);
}

double ObservationModel::LogLikelihood(const geometry::TablePose& pose,
                                       const Observation& observation) const {
  const ObservationLikelihood likelihood =
      EvaluatePoses(std::span<const geometry::TablePose>(&pose, 1), observation);
  return likelihood.Total()[0];
}

ContactResiduals ObservationModel::ContactResidualsAt(const geometry::TablePose& pose,
                                                      const ContactReading& reading) const {
  const PreparedContact contact = PrepareContact(reading, hand_, config_, "the reading");
  const PoseFrame frame(pose);
  const FieldLookup field(sdf_);
  const Eigen::Vector3d location = frame.Point(contact.location_world);
  const Eigen::Vector3d normal = frame.Vector(contact.normal_world);
  return contact.on_face ? FaceResidualsInObjectFrame(contact, location, normal, frame, field)
                         : ResidualsInObjectFrame(location, normal, field);
}

double ObservationModel::Penetration(const geometry::TablePose& pose,
                                     const Observation& observation, Motion motion) const {
  const ObservationLikelihood likelihood =
      EvaluatePoses(std::span<const geometry::TablePose>(&pose, 1), observation);
  for (const TermValues& term : likelihood.terms) {
    if (term.kind == TermKind::kSweptPath && term.motion == motion) {
      return term.residual_sigmas[0] * config_.sigma_penetration_m;
    }
  }
  return 0.0;
}

}  // namespace tactex::estimation
