#include "tactex/estimation/observation_model.h"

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

// One checked configuration of a moving link, in the world.
struct PreparedLink {
  int link = 0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // link_in_world
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre_world = Eigen::Vector3d::Zero();  // of the link's bounding sphere
};

// One checked configuration of a motion's moving part: its bounding sphere and its links.
struct PreparedConfig {
  Eigen::Vector3d centre_world = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
  int begin = 0;  // into PreparedPath::links
  int end = 0;
};

struct PreparedPath {
  int term = 0;
  std::vector<PreparedConfig> configs;
  std::vector<PreparedLink> links;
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
      if (to > from) trimmed.push_back(Interpolate(path[seg - 1], path[seg], (to - travel) / length));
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
      TACTEX_THROW("ObservationModelConfig: " << name << " must be finite and > 0, got "
                                              << value);
    }
  };
  const auto non_negative = [](double value, const char* name) {
    if (!std::isfinite(value) || value < 0.0) {
      TACTEX_THROW("ObservationModelConfig: " << name << " must be finite and >= 0, got "
                                              << value);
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
  positive(c.cluster_radius_m, "cluster_radius_m");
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

  // Clusters by recursive median splits along the longest side until small enough.
  for (LinkGeometry& link : links_) {
    std::vector<Eigen::Vector3d>& points = link.points_in_link;
    if (points.empty()) continue;
    const auto sphere = [&points](int begin, int end) {
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (int p = begin; p < end; ++p) centre += points[p];
      centre /= (end - begin);
      double radius = 0.0;
      for (int p = begin; p < end; ++p) radius = std::max(radius, (points[p] - centre).norm());
      return std::make_pair(centre, radius);
    };
    std::vector<std::pair<int, int>> pending = {{0, static_cast<int>(points.size())}};
    while (!pending.empty()) {
      const auto [begin, end] = pending.back();
      pending.pop_back();
      const auto [centre, radius] = sphere(begin, end);
      if (radius <= config_.cluster_radius_m || end - begin <= 4) {
        link.clusters.push_back({centre, radius, begin, end});
        continue;
      }
      Eigen::Vector3d low = points[begin];
      Eigen::Vector3d high = points[begin];
      for (int p = begin; p < end; ++p) {
        low = low.cwiseMin(points[p]);
        high = high.cwiseMax(points[p]);
      }
      int axis = 0;
      (high - low).maxCoeff(&axis);
      const int middle = begin + (end - begin) / 2;
      std::nth_element(points.begin() + begin, points.begin() + middle, points.begin() + end,
                       [axis](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
                         return a[axis] < b[axis];
                       });
      pending.push_back({middle, end});
      pending.push_back({begin, middle});
    }
    std::tie(link.centre_in_link, link.radius_m) = sphere(0, static_cast<int>(points.size()));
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
      TACTEX_THROW("Observation: motions[" << m << "] is labelled "
                                           << MotionName(motion.motion) << ", expected "
                                           << MotionName(kind));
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
    std::erase_if(moving, [&](int l) { return links_[l].points_in_link.empty(); });
    if (!points.empty() && !moving.empty()) {
      PreparedPath path;
      path.term = static_cast<int>(prepared.terms.size());
      for (const PathPoint& point : points) {
        const std::vector<Eigen::Isometry3d> poses = hand_.LinkPoses(point.config);
        PreparedConfig config;
        config.begin = static_cast<int>(path.links.size());
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (int l : moving) {
          PreparedLink link;
          link.link = l;
          link.rotation = poses[l].linear();
          link.translation = poses[l].translation();
          link.centre_world = poses[l] * links_[l].centre_in_link;
          sum += link.centre_world;
          path.links.push_back(link);
        }
        config.end = static_cast<int>(path.links.size());
        config.centre_world = sum / static_cast<double>(moving.size());
        for (int i = config.begin; i < config.end; ++i) {
          config.radius_m =
              std::max(config.radius_m, (path.links[i].centre_world - config.centre_world).norm() +
                                            links_[path.links[i].link].radius_m);
        }
        path.configs.push_back(config);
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

// A cluster whose samples might penetrate more than the best found so far.
struct Candidate {
  double upper_bound = 0.0;
  int transform = 0;  // into Scratch::transforms
  int cluster = 0;
};

// p_obj = rotation · p_link + translation for one link at one configuration and pose.
struct LinkTransform {
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  int link = 0;
};

struct Scratch {
  std::vector<Candidate> candidates;
  std::vector<LinkTransform> transforms;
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

  const double slack = sdf_.resolution_m();
  // Configurations that no pose's object can reach are dropped once, here.
  const double object_offset = std::hypot(object_centre_.x(), object_centre_.y());
  std::vector<std::vector<int>> relevant(prepared.paths.size());
  for (size_t p = 0; p < prepared.paths.size(); ++p) {
    for (size_t k = 0; k < prepared.paths[p].configs.size(); ++k) {
      const PreparedConfig& config = prepared.paths[p].configs[k];
      const double reach = config.radius_m + object_radius_m_ + slack;
      const double horizontal = (config.centre_world.head<2>() - reach_centre).norm();
      if (horizontal > reach_radius_m + object_offset + reach) continue;
      if (std::abs(config.centre_world.z() - object_centre_.z()) > reach) continue;
      relevant[p].push_back(static_cast<int>(k));
    }
  }

  const double penetration_variance = config_.sigma_penetration_m * config_.sigma_penetration_m +
                                      spread.position_variance_m2 +
                                      object_horizontal_radius_m_ * object_horizontal_radius_m_ *
                                          spread.rotation_variance_rad2;
  const double penetration_sigma = std::sqrt(penetration_variance);
  const double cap = config_.max_penetration_sigmas * penetration_sigma;

  // The deepest penetration of one path at one pose, by branch and bound.
  const auto penetration = [&](const PreparedPath& path, const std::vector<int>& configs,
                               const PoseFrame& frame, Scratch& scratch) -> double {
    scratch.candidates.clear();
    scratch.transforms.clear();
    const Eigen::Matrix3d to_object = frame.Rotation();
    for (int k : configs) {
      const PreparedConfig& config = path.configs[k];
      if ((frame.Point(config.centre_world) - object_centre_).norm() >
          config.radius_m + object_radius_m_ + slack) {
        continue;
      }
      for (int l = config.begin; l < config.end; ++l) {
        const PreparedLink& link = path.links[l];
        const LinkGeometry& geometry = links_[link.link];
        const Eigen::Vector3d centre = frame.Point(link.centre_world);
        if ((centre - object_centre_).norm() > geometry.radius_m + object_radius_m_ + slack) {
          continue;
        }
        const double distance = sdf_.Distance(centre);
        if (distance >= geometry.radius_m + slack) continue;
        if (-distance - geometry.radius_m - slack >= cap) return cap;
        LinkTransform transform;
        transform.rotation = to_object * link.rotation;
        transform.translation = frame.Point(link.translation);
        transform.link = link.link;
        const int t = static_cast<int>(scratch.transforms.size());
        scratch.transforms.push_back(transform);
        for (int c = 0; c < static_cast<int>(geometry.clusters.size()); ++c) {
          const Cluster& cluster = geometry.clusters[c];
          const double d =
              sdf_.Distance(transform.rotation * cluster.centre_in_link + transform.translation);
          const double upper = -d + cluster.radius_m + slack;
          if (upper <= 0.0) continue;
          if (-d - cluster.radius_m - slack >= cap) return cap;
          scratch.candidates.push_back({upper, t, c});
        }
      }
    }
    // Deepest-looking clusters first; stop when no remaining one can beat the best.
    std::sort(scratch.candidates.begin(), scratch.candidates.end(),
              [](const Candidate& a, const Candidate& b) {
                return a.upper_bound > b.upper_bound ||
                       (a.upper_bound == b.upper_bound &&
                        std::tie(a.transform, a.cluster) < std::tie(b.transform, b.cluster));
              });
    double best = 0.0;
    for (const Candidate& candidate : scratch.candidates) {
      if (candidate.upper_bound <= best) break;
      const LinkTransform& transform = scratch.transforms[candidate.transform];
      const LinkGeometry& geometry = links_[transform.link];
      const Cluster& cluster = geometry.clusters[candidate.cluster];
      for (int p = cluster.begin; p < cluster.end; ++p) {
        const double depth = -sdf_.Distance(transform.rotation * geometry.points_in_link[p] +
                                            transform.translation);
        if (depth > best) {
          best = depth;
          if (best >= cap) return cap;
        }
      }
    }
    return best;
  };

  std::vector<Scratch> scratch(config_.num_threads);
  internal::ParallelFor(
      static_cast<int>(poses.size()), config_.num_threads, kCellsPerChunk,
      [&](int begin, int end, int worker) {
        for (int n = begin; n < end; ++n) {
          const PoseFrame frame(poses[n]);
          for (size_t p = 0; p < prepared.paths.size(); ++p) {
            const double depth =
                penetration(prepared.paths[p], relevant[p], frame, scratch[worker]);
            TermValues& term = result.terms[prepared.paths[p].term];
            term.log_likelihood[n] = LogGaussian(depth, penetration_variance);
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
            const double location_variance =
                contact.sigma_location_m * contact.sigma_location_m +
                spread.position_variance_m2 + radius2 * spread.rotation_variance_rad2;
            const double normal_variance = contact.sigma_normal_rad * contact.sigma_normal_rad;
            TermValues& term = result.terms[contact.term];
            term.log_likelihood[n] =
                LogGaussian(distance, location_variance) + LogGaussian(angle, normal_variance);
            term.residual_sigmas[n] = std::max(distance / std::sqrt(location_variance),
                                               angle / contact.sigma_normal_rad);
          }
        }
      });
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
  const double reach = std::hypot(grid.half_span(belief::Axis::kX), grid.half_span(belief::Axis::kY));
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
  const Eigen::Vector2d centre = poses.empty() ? Eigen::Vector2d::Zero() : Eigen::Vector2d(0.5 * (low + high));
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
