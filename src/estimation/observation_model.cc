#include "tactex/estimation/observation_model.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <tuple>
#include <utility>

#include "estimation/parallel_for.h"
#include "tactex/common/error.h"

namespace tactex::estimation {
namespace {

using geometry::kPi;
using model::HandConfiguration;

constexpr double kHalfLog2Pi = 0.91893853320467274178;  // log(2π) / 2
constexpr int kCellsPerChunk = 16;
// A leaf of a path tree bounds this many consecutive instances of a link one by one.
constexpr int kInstancesPerPathLeaf = 4;
// A link pose that changes by less than this (metres or radians) along a finger motion is
// static: it does not belong to the motion's moving part.
constexpr double kStaticLinkTolerance = 1e-7;

double RotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double cosine = std::clamp(0.5 * ((a.transpose() * b).trace() - 1.0), -1.0, 1.0);
  return std::acos(cosine);
}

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
  const Eigen::Quaterniond qa(a.hand_in_world.linear());
  const Eigen::Quaterniond qb(b.hand_in_world.linear());
  c.hand_in_world.linear() = qa.slerp(t, qb).toRotationMatrix();
  c.hand_in_world.translation() =
      (1.0 - t) * a.hand_in_world.translation() + t * b.hand_in_world.translation();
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
  // R(−θ) as a matrix.
  Eigen::Matrix3d Rotation() const {
    Eigen::Matrix3d r;
    r << c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0;
    return r;
  }
};

}  // namespace

// One moving link at one checked configuration, in the world.
struct PreparedInstance {
  int link = 0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // link_in_world
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre_world = Eigen::Vector3d::Zero();  // of the link's root sphere
};

// A sphere bounding the root spheres of instances [begin, end) of one link, consecutive along
// the path; an inner node has two children (first_child, first_child + 1), a leaf one
// instance (begin).
struct PathNode {
  Eigen::Vector3d centre_world = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
  int first_child = -1;
  int begin = 0;
  int end = 0;
};

struct PreparedPath {
  int term = 0;
  std::vector<PreparedInstance> instances;
  std::vector<PathNode> nodes;
  std::vector<int> roots;  // one per moving link
};

struct PreparedContact {
  int term = 0;
  Eigen::Vector3d location_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_world = Eigen::Vector3d::UnitZ();
  double sigma_location_m = 0.0;
  double sigma_normal_rad = 0.0;
};

struct ObservationModel::Prepared {
  std::vector<TermValues> terms;  // metadata only; the values are filled per pose
  std::vector<PreparedPath> paths;
  std::vector<PreparedContact> contacts;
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

void ValidateConfig(const ObservationModelConfig& c) {
  const auto positive = [](double value, const char* name) {
    if (!std::isfinite(value) || value <= 0.0) {
      TACTEX_THROW("ObservationModelConfig: " << name << " must be finite and > 0, got " << value);
    }
  };
  const auto non_negative = [](double value, const char* name) {
    if (!std::isfinite(value) || value < 0.0) {
      TACTEX_THROW("ObservationModelConfig: " << name << " must be finite and >= 0, got " << value);
    }
  };
  positive(c.sigma_penetration_m, "sigma_penetration_m");
  non_negative(c.arm_tail_m, "arm_tail_m");
  non_negative(c.finger_tail_rad, "finger_tail_rad");
  non_negative(c.finger_head_rad, "finger_head_rad");
  non_negative(c.arm_metres_per_radian, "arm_metres_per_radian");
  positive(c.path_spacing_m, "path_spacing_m");
  positive(c.path_spacing_rad, "path_spacing_rad");
  non_negative(c.penetration_sample_spacing_m, "penetration_sample_spacing_m");
  positive(c.leaf_radius_m, "leaf_radius_m");
  non_negative(c.penetration_tolerance_m, "penetration_tolerance_m");
  non_negative(c.penetration_tolerance_fraction, "penetration_tolerance_fraction");
  non_negative(c.bound_slack_voxels, "bound_slack_voxels");
  positive(c.max_penetration_sigmas, "max_penetration_sigmas");
  if (c.num_threads < 1) {
    TACTEX_THROW("ObservationModelConfig: num_threads must be >= 1, got " << c.num_threads);
  }
}

}  // namespace

ObservationModel::ObservationModel(const model::HandModel& hand, const model::ObjectModel& object,
                                   const geometry::SignedDistanceField& sdf,
                                   ObservationModelConfig config)
    : hand_(hand), object_(object), sdf_(sdf), config_(config) {
  ValidateConfig(config_);
  if (object.mesh.vertices.empty()) {
    TACTEX_THROW("ObservationModel: object '" << object.name << "' has an empty mesh");
  }
  // The object's bounding sphere about its box's centre, and its horizontal radius.
  object_centre_ = 0.5 * (object.mesh.min_corner() + object.mesh.max_corner());
  for (const Eigen::Vector3d& v : object.mesh.vertices) {
    object_radius_m_ = std::max(object_radius_m_, (v - object_centre_).norm());
    object_horizontal_radius_m_ = std::max(object_horizontal_radius_m_, std::hypot(v.x(), v.y()));
  }

  // Each link's samples, thinned to one per cube of the configured edge.
  links_.resize(hand.links().size());
  std::vector<std::map<std::tuple<long, long, long>, bool>> occupied(hand.links().size());
  for (const model::SurfaceSample& sample : hand.surface_samples()) {
    TACTEX_CHECK(sample.link >= 0 && sample.link < static_cast<int>(links_.size()));
    if (config_.penetration_sample_spacing_m > 0.0) {
      const Eigen::Vector3d cube = sample.point_in_link / config_.penetration_sample_spacing_m;
      const auto key = std::make_tuple(static_cast<long>(std::floor(cube.x())),
                                       static_cast<long>(std::floor(cube.y())),
                                       static_cast<long>(std::floor(cube.z())));
      if (!occupied[sample.link].emplace(key, true).second) continue;
    }
    links_[sample.link].points_in_link.push_back(sample.point_in_link);
  }

  // A tree of bounding spheres per link, by median splits along the longest side.
  constexpr int kLeafSamples = 8;
  for (LinkGeometry& link : links_) {
    std::vector<Eigen::Vector3d>& points = link.points_in_link;
    if (points.empty()) continue;
    link.nodes.push_back({Eigen::Vector3d::Zero(), 0.0, -1, 0, static_cast<int>(points.size())});
    std::vector<int> pending = {0};
    while (!pending.empty()) {
      const int index = pending.back();
      pending.pop_back();
      const int begin = link.nodes[index].begin;
      const int end = link.nodes[index].end;
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      Eigen::Vector3d low = points[begin];
      Eigen::Vector3d high = points[begin];
      for (int p = begin; p < end; ++p) {
        centre += points[p];
        low = low.cwiseMin(points[p]);
        high = high.cwiseMax(points[p]);
      }
      centre /= (end - begin);
      double radius = 0.0;
      for (int p = begin; p < end; ++p) radius = std::max(radius, (points[p] - centre).norm());
      link.nodes[index].centre_in_link = centre;
      link.nodes[index].radius_m = radius;
      // The samples' box along their principal axes, for the tangent-plane bound.
      Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
      for (int p = begin; p < end; ++p) {
        covariance += (points[p] - centre) * (points[p] - centre).transpose();
      }
      const Eigen::Matrix3d axes =
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance).eigenvectors();
      Eigen::Vector3d box_low = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
      Eigen::Vector3d box_high = -box_low;
      for (int p = begin; p < end; ++p) {
        const Eigen::Vector3d local = axes.transpose() * (points[p] - centre);
        box_low = box_low.cwiseMin(local);
        box_high = box_high.cwiseMax(local);
      }
      link.nodes[index].box_axes_in_link = axes;
      link.nodes[index].box_centre_in_link = centre + axes * (0.5 * (box_low + box_high));
      link.nodes[index].box_half_extents_m = 0.5 * (box_high - box_low);
      if (end - begin <= kLeafSamples || radius <= config_.leaf_radius_m) continue;
      int axis = 0;
      (high - low).maxCoeff(&axis);
      const int middle = begin + (end - begin) / 2;
      std::nth_element(
          points.begin() + begin, points.begin() + middle, points.begin() + end,
          [axis](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a[axis] < b[axis]; });
      const int first_child = static_cast<int>(link.nodes.size());
      link.nodes[index].first_child = first_child;
      link.nodes.push_back({Eigen::Vector3d::Zero(), 0.0, -1, begin, middle});
      link.nodes.push_back({Eigen::Vector3d::Zero(), 0.0, -1, middle, end});
      pending.push_back(first_child + 1);
      pending.push_back(first_child);
    }
  }
}

int ObservationModel::num_penetration_samples() const {
  int n = 0;
  for (const LinkGeometry& link : links_) n += static_cast<int>(link.points_in_link.size());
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
  const MotionObservation& arm = observation.motions[static_cast<int>(Motion::kArm)];
  const bool arm_contact = !arm.contacts.empty();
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
    const double tail = motion.contacts.empty()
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
    std::erase_if(moving, [&](int l) { return links_[l].nodes.empty(); });
    if (!points.empty() && !moving.empty()) {
      std::vector<std::vector<Eigen::Isometry3d>> poses;
      poses.reserve(points.size());
      for (const PathPoint& point : points) poses.push_back(hand_.LinkPoses(point.config));
      PreparedPath path;
      path.term = static_cast<int>(prepared.terms.size());
      for (int l : moving) {
        const SphereNode& root = links_[l].nodes.front();
        const int begin = static_cast<int>(path.instances.size());
        for (size_t k = 0; k < points.size(); ++k) {
          PreparedInstance instance;
          instance.link = l;
          instance.rotation = poses[k][l].linear();
          instance.translation = poses[k][l].translation();
          instance.centre_world = poses[k][l] * root.centre_in_link;
          path.instances.push_back(instance);
        }
        // A binary tree over the link's instances in path order.
        path.roots.push_back(static_cast<int>(path.nodes.size()));
        path.nodes.push_back(
            {Eigen::Vector3d::Zero(), 0.0, -1, begin, static_cast<int>(path.instances.size())});
        std::vector<int> pending = {path.roots.back()};
        while (!pending.empty()) {
          const int index = pending.back();
          pending.pop_back();
          const int first = path.nodes[index].begin;
          const int last = path.nodes[index].end;
          Eigen::Vector3d centre = Eigen::Vector3d::Zero();
          for (int i = first; i < last; ++i) centre += path.instances[i].centre_world;
          centre /= (last - first);
          double radius = 0.0;
          for (int i = first; i < last; ++i) {
            radius = std::max(radius, (path.instances[i].centre_world - centre).norm());
          }
          path.nodes[index].centre_world = centre;
          path.nodes[index].radius_m = radius + root.radius_m;
          if (last - first <= kInstancesPerPathLeaf) continue;
          const int middle = first + (last - first) / 2;
          const int first_child = static_cast<int>(path.nodes.size());
          path.nodes[index].first_child = first_child;
          path.nodes.push_back({Eigen::Vector3d::Zero(), 0.0, -1, first, middle});
          path.nodes.push_back({Eigen::Vector3d::Zero(), 0.0, -1, middle, last});
          pending.push_back(first_child + 1);
          pending.push_back(first_child);
        }
      }
      TermValues term;
      term.kind = TermKind::kSweptPath;
      term.motion = kind;
      prepared.terms.push_back(std::move(term));
      prepared.paths.push_back(std::move(path));
    }

    // One factor per contact reading.
    for (size_t c = 0; c < motion.contacts.size(); ++c) {
      const ContactReading& reading = motion.contacts[c];
      if (reading.sensor < 0 || reading.sensor >= static_cast<int>(hand_.sensors().size())) {
        TACTEX_THROW("Observation: " << MotionName(kind) << " contact " << c << " names sensor "
                                     << reading.sensor << "; the hand has "
                                     << hand_.sensors().size() << " sensors");
      }
      if (!reading.location_world.allFinite() || !reading.normal_world.allFinite() ||
          reading.normal_world.norm() < 1e-9) {
        TACTEX_THROW("Observation: " << MotionName(kind) << " contact " << c
                                     << " needs a finite location and a finite non-zero normal");
      }
      const model::SensorInfo& sensor = hand_.sensors()[reading.sensor];
      PreparedContact contact;
      contact.term = static_cast<int>(prepared.terms.size());
      contact.location_world = reading.location_world;
      contact.normal_world = reading.normal_world.normalized();
      contact.sigma_location_m = sensor.sigma_location_m;
      contact.sigma_normal_rad = sensor.sigma_normal_rad;
      if (!(contact.sigma_location_m > 0.0) || !(contact.sigma_normal_rad > 0.0)) {
        TACTEX_THROW("hand sensor '" << sensor.name << "' has no positive model sigma");
      }
      TermValues term;
      term.kind = TermKind::kContact;
      term.motion = kind;
      term.contact = static_cast<int>(c);
      term.sensor = reading.sensor;
      prepared.terms.push_back(std::move(term));
      prepared.contacts.push_back(contact);
    }
  }
  return prepared;
}

namespace {

// A sphere on the branch-and-bound queue: a node of a path tree (node < 0, `index` the path
// node) or a node of one instance's sphere tree (`index` the instance).
struct QueueEntry {
  double upper_bound = 0.0;
  int index = 0;
  int node = -1;
};

bool operator<(const QueueEntry& a, const QueueEntry& b) { return a.upper_bound < b.upper_bound; }

// p_obj = rotation · p_link + translation for one link instance at one pose.
struct LinkTransform {
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
};

// Per-thread work space; `stamp` marks the transforms computed for the current evaluation.
struct Scratch {
  std::vector<QueueEntry> queue;
  std::vector<LinkTransform> transforms;
  std::vector<unsigned> stamp;
  unsigned generation = 0;
  long path_queries = 0;  // SDF queries, for ObservationLikelihood's diagnostics
  long node_queries = 0;
  long sample_queries = 0;
};

}  // namespace

ObservationLikelihood ObservationModel::EvaluateImpl(std::span<const geometry::TablePose> poses,
                                                     const CellSpread& spread,
                                                     const Eigen::Vector2d& reach_centre,
                                                     double reach_radius_m,
                                                     const Observation& observation) const {
  const auto start = std::chrono::steady_clock::now();
  Prepared prepared = Prepare(observation);
  ObservationLikelihood result;
  result.num_poses = static_cast<int>(poses.size());
  result.terms = std::move(prepared.terms);
  for (TermValues& term : result.terms) {
    term.log_likelihood.assign(poses.size(), 0.0);
    term.residual_sigmas.assign(poses.size(), 0.0);
  }

  const double slack = config_.bound_slack_voxels * sdf_.resolution_m();
  // Links whose whole path no pose's object can reach are dropped once, here.
  const double object_offset = std::hypot(object_centre_.x(), object_centre_.y());
  std::vector<std::vector<int>> relevant(prepared.paths.size());
  size_t max_instances = 0;
  for (size_t p = 0; p < prepared.paths.size(); ++p) {
    max_instances = std::max(max_instances, prepared.paths[p].instances.size());
    for (int root : prepared.paths[p].roots) {
      const PathNode& node = prepared.paths[p].nodes[root];
      const double reach = node.radius_m + object_radius_m_ + slack;
      const double horizontal = (node.centre_world.head<2>() - reach_centre).norm();
      if (horizontal > reach_radius_m + object_offset + reach) continue;
      if (std::abs(node.centre_world.z() - object_centre_.z()) > reach) continue;
      relevant[p].push_back(root);
    }
  }

  const double penetration_variance =
      config_.sigma_penetration_m * config_.sigma_penetration_m + spread.position_variance_m2 +
      object_horizontal_radius_m_ * object_horizontal_radius_m_ * spread.rotation_variance_rad2;
  const double penetration_sigma = std::sqrt(penetration_variance);
  const double log_normalizer = LogGaussian(0.0, penetration_variance);
  const double cap = config_.max_penetration_sigmas * penetration_sigma;
  const double tolerance = config_.penetration_tolerance_m;
  const double tolerance_fraction = config_.penetration_tolerance_fraction;
  // The tangent-plane bound's allowance for curved level sets: r² / (2 R), R = 2 cm.
  constexpr double kInverseTwiceCurvatureRadius = 1.0 / (2.0 * 0.02);

  // The deepest penetration of one path at one pose: best-first branch and bound. A sphere
  // of radius r whose centre is at signed distance d holds no point deeper than −d + r
  // (+ slack), and some sample at least −d − r deep.
  const auto penetration = [&](const PreparedPath& path, const std::vector<int>& roots,
                               const PoseFrame& frame, Scratch& scratch) -> double {
    if (++scratch.generation == 0) {
      std::fill(scratch.stamp.begin(), scratch.stamp.end(), 0u);
      scratch.generation = 1;
    }
    std::vector<QueueEntry>& queue = scratch.queue;
    queue.clear();
    const Eigen::Matrix3d to_object = frame.Rotation();
    double best = 0.0;
    const auto worth = [&](double upper) {
      return upper > best + tolerance + tolerance_fraction * best;
    };
    const auto push = [&](double upper, int index, int node) {
      if (!worth(upper)) return;
      queue.push_back({upper, index, node});
      std::push_heap(queue.begin(), queue.end());
    };
    const auto near_object = [&](const Eigen::Vector3d& centre_object, double radius) {
      return (centre_object - object_centre_).norm() <= radius + object_radius_m_ + slack;
    };
    // Bounds a path node's sphere; false when it certainly holds a sample `cap` deep.
    const auto bound_path_node = [&](int index) {
      const PathNode& node = path.nodes[index];
      const Eigen::Vector3d centre = frame.Point(node.centre_world);
      if (!near_object(centre, node.radius_m)) return true;
      const double d = sdf_.Distance(centre);
      ++scratch.path_queries;
      if (-d - node.radius_m - slack >= cap) return false;
      push(-d + node.radius_m + slack, index, -1);
      return true;
    };
    // The children of node `n` of instance `i`'s sample tree, or its samples for a leaf;
    // false when the cap is reached.
    const auto expand_link_node = [&](int i, int n) {
      const PreparedInstance& instance = path.instances[i];
      LinkTransform& transform = scratch.transforms[i];
      if (scratch.stamp[i] != scratch.generation) {
        transform.rotation = to_object * instance.rotation;
        transform.translation = frame.Point(instance.translation);
        scratch.stamp[i] = scratch.generation;
      }
      const LinkGeometry& geometry = links_[instance.link];
      const SphereNode& node = geometry.nodes[n];
      if (node.first_child < 0) {
        scratch.sample_queries += node.end - node.begin;
        for (int p = node.begin; p < node.end; ++p) {
          const double depth = -sdf_.Distance(transform.rotation * geometry.points_in_link[p] +
                                              transform.translation);
          if (depth > best) {
            best = depth;
            if (best >= cap) return false;
          }
        }
        return true;
      }
      for (int child = node.first_child; child < node.first_child + 2; ++child) {
        const SphereNode& sphere = geometry.nodes[child];
        const Eigen::Vector3d centre =
            transform.rotation * sphere.centre_in_link + transform.translation;
        Eigen::Vector3d gradient;
        const double d = config_.oriented_bounds ? sdf_.DistanceAndGradient(centre, &gradient)
                                                 : sdf_.Distance(centre);
        ++scratch.node_queries;
        if (-d - sphere.radius_m - slack >= cap) return false;
        double upper = -d + sphere.radius_m + slack;
        if (config_.oriented_bounds && gradient.allFinite()) {
          // Depth rises along −∇SDF; the samples' box reaches this far along it.
          const Eigen::Vector3d rise = -(transform.rotation.transpose() * gradient);
          const double reach = rise.dot(sphere.box_centre_in_link - sphere.centre_in_link) +
                               (sphere.box_axes_in_link.transpose() * rise)
                                   .cwiseAbs()
                                   .dot(sphere.box_half_extents_m);
          upper =
              std::min(upper, -d + reach + slack +
                                  sphere.radius_m * sphere.radius_m * kInverseTwiceCurvatureRadius);
        }
        push(upper, i, child);
      }
      return true;
    };
    for (int root : roots) {
      if (!bound_path_node(root)) return cap;
    }
    while (!queue.empty()) {
      std::pop_heap(queue.begin(), queue.end());
      const QueueEntry entry = queue.back();
      queue.pop_back();
      if (!worth(entry.upper_bound)) break;
      if (entry.node >= 0) {
        if (!expand_link_node(entry.index, entry.node)) return cap;
        continue;
      }
      const PathNode& node = path.nodes[entry.index];
      if (node.first_child < 0) {
        if (node.end - node.begin == 1) {
          // One instance: its sphere is its sample tree's root.
          if (!expand_link_node(node.begin, 0)) return cap;
          continue;
        }
        for (int i = node.begin; i < node.end; ++i) {
          const PreparedInstance& instance = path.instances[i];
          const double radius = links_[instance.link].nodes.front().radius_m;
          const Eigen::Vector3d centre = frame.Point(instance.centre_world);
          if (!near_object(centre, radius)) continue;
          const double d = sdf_.Distance(centre);
          ++scratch.path_queries;
          if (-d - radius - slack >= cap) return cap;
          push(-d + radius + slack, i, 0);
        }
        continue;
      }
      for (int child = node.first_child; child < node.first_child + 2; ++child) {
        if (!bound_path_node(child)) return cap;
      }
    }
    return best;
  };

  std::vector<Scratch> scratch(config_.num_threads);
  for (Scratch& space : scratch) {
    space.transforms.resize(max_instances);
    space.stamp.assign(max_instances, 0u);
  }
  internal::ParallelFor(
      static_cast<int>(poses.size()), config_.num_threads, kCellsPerChunk,
      [&](int begin, int end, int worker) {
        for (int n = begin; n < end; ++n) {
          const PoseFrame frame(poses[n]);
          for (size_t p = 0; p < prepared.paths.size(); ++p) {
            const double depth =
                penetration(prepared.paths[p], relevant[p], frame, scratch[worker]);
            TermValues& term = result.terms[prepared.paths[p].term];
            term.log_likelihood[n] = -0.5 * depth * depth / penetration_variance + log_normalizer;
            term.residual_sigmas[n] = depth / penetration_sigma;
          }
          for (const PreparedContact& contact : prepared.contacts) {
            const Eigen::Vector3d location = frame.Point(contact.location_world);
            const Eigen::Vector3d normal = frame.Vector(contact.normal_world);
            Eigen::Vector3d gradient;
            const double distance = std::abs(sdf_.DistanceAndGradient(location, &gradient));
            const double gradient_norm = gradient.norm();
            const double angle =
                gradient_norm > 1e-12
                    ? std::acos(std::clamp(normal.dot(gradient) / gradient_norm, -1.0, 1.0))
                    : 0.5 * kPi;
            const double radius2 = location.x() * location.x() + location.y() * location.y();
            const double location_variance = contact.sigma_location_m * contact.sigma_location_m +
                                             spread.position_variance_m2 +
                                             radius2 * spread.rotation_variance_rad2;
            const double normal_variance = contact.sigma_normal_rad * contact.sigma_normal_rad;
            TermValues& term = result.terms[contact.term];
            term.log_likelihood[n] =
                LogGaussian(distance, location_variance) + LogGaussian(angle, normal_variance);
            term.residual_sigmas[n] =
                std::max(distance / std::sqrt(location_variance), angle / contact.sigma_normal_rad);
          }
        }
      });
  for (const Scratch& space : scratch) {
    result.path_queries += space.path_queries;
    result.node_queries += space.node_queries;
    result.sample_queries += space.sample_queries;
  }
  result.evaluate_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

ObservationLikelihood ObservationModel::Evaluate(const belief::PoseGrid& grid,
                                                 std::span<const int> cells,
                                                 const Observation& observation) const {
  std::vector<geometry::TablePose> poses;
  poses.reserve(cells.size());
  for (int cell : cells) poses.push_back(grid.CanonicalPose(cell));
  CellSpread spread;
  if (config_.inflate_for_cell_size) {
    const double dx = grid.cell_size(belief::Axis::kX);
    const double dy = grid.cell_size(belief::Axis::kY);
    const double dt = grid.cell_size(belief::Axis::kTheta);
    spread.position_variance_m2 = (dx * dx + dy * dy) / 24.0;
    spread.rotation_variance_rad2 = dt * dt / 24.0;
  }
  const Eigen::Vector2d centre(grid.centre().x_m, grid.centre().y_m);
  const double reach =
      std::hypot(grid.half_span(belief::Axis::kX), grid.half_span(belief::Axis::kY));
  ObservationLikelihood result = EvaluateImpl(poses, spread, centre, reach, observation);
  result.cells.assign(cells.begin(), cells.end());
  return result;
}

ObservationLikelihood ObservationModel::EvaluatePoses(std::span<const geometry::TablePose> poses,
                                                      const Observation& observation) const {
  Eigen::Vector2d low(std::numeric_limits<double>::infinity(),
                      std::numeric_limits<double>::infinity());
  Eigen::Vector2d high = -low;
  for (const geometry::TablePose& pose : poses) {
    if (!pose.IsFinite()) TACTEX_THROW("ObservationModel: a pose is not finite");
    low = low.cwiseMin(Eigen::Vector2d(pose.x_m, pose.y_m));
    high = high.cwiseMax(Eigen::Vector2d(pose.x_m, pose.y_m));
  }
  const Eigen::Vector2d centre =
      poses.empty() ? Eigen::Vector2d::Zero() : Eigen::Vector2d(0.5 * (low + high));
  const double reach = poses.empty() ? 0.0 : 0.5 * (high - low).norm();
  return EvaluateImpl(poses, CellSpread{}, centre, reach, observation);
}

double ObservationModel::LogLikelihood(const geometry::TablePose& pose,
                                       const Observation& observation) const {
  const ObservationLikelihood likelihood =
      EvaluatePoses(std::span<const geometry::TablePose>(&pose, 1), observation);
  return likelihood.Total()[0];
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
