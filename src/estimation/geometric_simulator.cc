#include "tactex/estimation/geometric_simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "tactex/common/error.h"
#include "tactex/geometry/rigid_motion.h"

namespace tactex::estimation {
namespace {

using geometry::Interpolate;
using geometry::PerturbDirection;
using geometry::RotationAngle;
using geometry::TablePose;
using model::HandConfiguration;

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Bounding-sphere leaves hold at most this many samples or are at most this big.
constexpr int kLeafSamples = 8;
constexpr double kLeafRadiusM = 0.005;
// Below this lower bound a clearance query descends to the samples; above it a sphere's
// bound is good enough to step by.
constexpr double kExactBelowM = 0.003;

// Surface samples under a binary tree of bounding spheres (node 0 the root), in one frame.
struct PointTree {
  struct Node {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double radius = 0.0;
    int first_child = -1;  // children first_child, first_child + 1; -1 for a leaf
    int begin = 0;
    int end = 0;
    bool has_sensed = false;
  };
  std::vector<Eigen::Vector3d> points;
  std::vector<int> sensors;  // parallel to points; -1 unsensed
  std::vector<Node> nodes;
  double max_norm = 0.0;  // largest |p|: speed bound of a rotation about the frame's origin

  bool empty() const { return points.empty(); }
};

PointTree BuildTree(std::vector<Eigen::Vector3d> points, std::vector<int> sensors) {
  PointTree tree;
  const int n = static_cast<int>(points.size());
  if (n == 0) return tree;
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  tree.nodes.push_back({Eigen::Vector3d::Zero(), 0.0, -1, 0, n, false});
  std::vector<int> pending = {0};
  while (!pending.empty()) {
    const int index = pending.back();
    pending.pop_back();
    const int begin = tree.nodes[index].begin;
    const int end = tree.nodes[index].end;
    Eigen::Vector3d low = points[order[begin]];
    Eigen::Vector3d high = low;
    for (int p = begin; p < end; ++p) {
      low = low.cwiseMin(points[order[p]]);
      high = high.cwiseMax(points[order[p]]);
    }
    const Eigen::Vector3d centre = 0.5 * (low + high);
    double radius = 0.0;
    bool sensed = false;
    for (int p = begin; p < end; ++p) {
      radius = std::max(radius, (points[order[p]] - centre).norm());
      sensed = sensed || sensors[order[p]] >= 0;
    }
    tree.nodes[index].centre = centre;
    tree.nodes[index].radius = radius;
    tree.nodes[index].has_sensed = sensed;
    if (end - begin <= kLeafSamples || radius <= kLeafRadiusM) continue;
    int axis = 0;
    (high - low).maxCoeff(&axis);
    const int middle = begin + (end - begin) / 2;
    std::nth_element(order.begin() + begin, order.begin() + middle, order.begin() + end,
                     [&](int a, int b) { return points[a][axis] < points[b][axis]; });
    const int first_child = static_cast<int>(tree.nodes.size());
    tree.nodes[index].first_child = first_child;
    tree.nodes.push_back({Eigen::Vector3d::Zero(), 0.0, -1, begin, middle, false});
    tree.nodes.push_back({Eigen::Vector3d::Zero(), 0.0, -1, middle, end, false});
    pending.push_back(first_child + 1);
    pending.push_back(first_child);
  }
  tree.points.resize(n);
  tree.sensors.resize(n);
  for (int i = 0; i < n; ++i) {
    tree.points[i] = points[order[i]];
    tree.sensors[i] = sensors[order[i]];
    tree.max_norm = std::max(tree.max_norm, tree.points[i].norm());
  }
  return tree;
}

// The surfaces the hand can meet: the object at one pose (its SDF) and the table.
class Surroundings {
 public:
  Surroundings(const geometry::SignedDistanceField& sdf, const TablePose& object_pose, bool table,
               int* queries)
      : sdf_(sdf),
        world_in_object_(object_pose.ToIsometry().inverse()),
        object_in_world_(object_pose.ToIsometry()),
        table_(table),
        queries_(queries) {}

  double Distance(const Eigen::Vector3d& p_world) const {
    return std::min(ObjectDistance(p_world), TableDistance(p_world));
  }
  double ObjectDistance(const Eigen::Vector3d& p_world) const {
    ++*queries_;
    return sdf_.Distance(world_in_object_ * p_world);
  }
  double TableDistance(const Eigen::Vector3d& p_world) const {
    return table_ ? p_world.z() : kInfinity;
  }

  // The closest surface point to `p_world` and its outward normal, both in the world.
  void Nearest(const Eigen::Vector3d& p_world, Eigen::Vector3d* location,
               Eigen::Vector3d* normal) const {
    ++*queries_;
    const Eigen::Vector3d p = world_in_object_ * p_world;
    Eigen::Vector3d gradient;
    const double d = sdf_.DistanceAndGradient(p, &gradient);
    if (table_ && p_world.z() < d) {
      *location = Eigen::Vector3d(p_world.x(), p_world.y(), 0.0);
      *normal = Eigen::Vector3d::UnitZ();
      return;
    }
    const double norm = gradient.norm();
    const Eigen::Vector3d n =
        norm > 1e-12 ? Eigen::Vector3d(gradient / norm) : Eigen::Vector3d::UnitZ();
    *location = object_in_world_ * (p - d * n);
    *normal = object_in_world_.linear() * n;
  }

 private:
  const geometry::SignedDistanceField& sdf_;
  Eigen::Isometry3d world_in_object_;
  Eigen::Isometry3d object_in_world_;
  bool table_;
  int* queries_;
};

// The smallest signed distances of the tree's samples (sensed ones only, when asked) placed by
// `tree_in_world`, to the object and to the table apart (they move at different speeds):
// exact when below kExactBelowM, otherwise lower bounds (a sphere's).
struct Clearances {
  double object = kInfinity;
  double table = kInfinity;
  double min() const { return std::min(object, table); }
};

// Visits the tree depth first (a node's first child before its second), skipping subtrees
// without a sensed sample when `sensed_only`: `descend(node)` says whether to go below a
// node, and a leaf's samples (the sensed ones, when `sensed_only`) go to `sample(index)`.
template <typename Descend, typename Sample>
void Traverse(const PointTree& tree, bool sensed_only, Descend descend, Sample sample) {
  if (tree.empty()) return;
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const PointTree::Node& node = tree.nodes[stack[--top]];
    if (sensed_only && !node.has_sensed) continue;
    if (!descend(node)) continue;
    if (node.first_child < 0) {
      for (int p = node.begin; p < node.end; ++p) {
        if (sensed_only && tree.sensors[p] < 0) continue;
        sample(p);
      }
      continue;
    }
    stack[top++] = node.first_child + 1;
    stack[top++] = node.first_child;
  }
}

Clearances Clearance(const PointTree& tree, const Eigen::Isometry3d& tree_in_world,
                     const Surroundings& env, bool sensed_only) {
  Clearances best;
  // Which bounds the current node leaves open, for its samples.
  bool object_open = false;
  bool refine_table = false;
  const auto descend = [&](const PointTree::Node& node) {
    const Eigen::Vector3d centre = tree_in_world * node.centre;
    const double table_bound = env.TableDistance(centre) - node.radius;
    const bool table_open = table_bound < best.table;
    if (table_open && table_bound >= kExactBelowM) {
      best.table = table_bound;
    }
    const double object_bound = env.ObjectDistance(centre) - node.radius;
    object_open = object_bound < best.object;
    if (object_open && object_bound >= kExactBelowM) {
      best.object = object_bound;
      object_open = false;
    }
    refine_table = table_open && table_bound < kExactBelowM;
    return object_open || refine_table;
  };
  const auto sample = [&](int p) {
    const Eigen::Vector3d point = tree_in_world * tree.points[p];
    if (object_open) best.object = std::min(best.object, env.ObjectDistance(point));
    if (refine_table) best.table = std::min(best.table, env.TableDistance(point));
  };
  Traverse(tree, sensed_only, descend, sample);
  return best;
}

struct Touch {
  int point = 0;
  double distance = 0.0;
};

// The samples within `threshold` of a surface.
std::vector<Touch> Touching(const PointTree& tree, const Eigen::Isometry3d& tree_in_world,
                            const Surroundings& env, double threshold, bool sensed_only) {
  std::vector<Touch> touching;
  Traverse(
      tree, sensed_only,
      [&](const PointTree::Node& node) {
        return !(env.Distance(tree_in_world * node.centre) - node.radius > threshold);
      },
      [&](int p) {
        const double d = env.Distance(tree_in_world * tree.points[p]);
        if (d <= threshold) touching.push_back({p, d});
      });
  return touching;
}

void ValidateOptions(const GeometricSimulatorOptions& o) {
  const auto positive = [](double value, const char* name) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      TACTEX_THROW("GeometricSimulatorOptions: " << name << " must be finite and > 0, got "
                                                 << value);
    }
  };
  const auto non_negative = [](double value, const char* name) {
    if (!(value >= 0.0) || !std::isfinite(value)) {
      TACTEX_THROW("GeometricSimulatorOptions: " << name << " must be finite and >= 0, got "
                                                 << value);
    }
  };
  if (!o.motion.start_position_m.allFinite()) {
    TACTEX_THROW("GeometricSimulatorOptions: motion.start_position_m must be finite");
  }
  if (!std::isfinite(o.motion.transit_height_m)) {
    TACTEX_THROW("GeometricSimulatorOptions: motion.transit_height_m must be finite");
  }
  if (!std::isfinite(o.contact_tolerance_m)) {
    TACTEX_THROW("GeometricSimulatorOptions: contact_tolerance_m must be finite");
  }
  non_negative(o.simultaneous_contact_m, "simultaneous_contact_m");
  positive(o.arm_resolution_m, "arm_resolution_m");
  positive(o.finger_resolution_rad, "finger_resolution_rad");
  positive(o.min_step_m, "min_step_m");
  positive(o.motion.path_sample_spacing_m, "motion.path_sample_spacing_m");
  positive(o.motion.path_sample_spacing_rad, "motion.path_sample_spacing_rad");
  positive(o.motion.finger_sample_spacing_rad, "motion.finger_sample_spacing_rad");
  non_negative(o.fingertip_location_noise_m, "fingertip_location_noise_m");
  non_negative(o.fingertip_normal_noise_rad, "fingertip_normal_noise_rad");
}

}  // namespace

// Per link: its samples in the link frame.
struct GeometricSimulator::Impl {
  std::vector<PointTree> link_trees;
  // Per finger: the links that flexion moves, and a bound on how fast any of their samples
  // moves per radian of proximal flexion.
  std::array<std::vector<int>, model::kNumFingers> moving_links;
  std::array<double, model::kNumFingers> finger_speed_m_per_rad{};
  // Per finger: the link its flexion moves relative to (the knuckle), and spheres in that
  // link's frame bounding everything the moving links sweep over flexion intervals
  // [k, k + 1) · kFlexIntervalRad: a closing finger skips an interval its sphere keeps clear.
  std::array<int, model::kNumFingers> knuckle_link{};
  std::array<std::vector<std::pair<Eigen::Vector3d, double>>, model::kNumFingers> swept_spheres;
};

namespace {
constexpr double kFlexIntervalRad = 0.1;
}  // namespace

struct PreparedWrt::Data {
  model::Wrt wrt;
  PointTree hand;  // every sample in the hand frame at the WRT's spread and preshape
  std::vector<Eigen::Isometry3d> link_in_hand;
};

PreparedWrt::PreparedWrt(std::unique_ptr<Data> data) : data_(std::move(data)) {}
PreparedWrt::PreparedWrt(PreparedWrt&&) noexcept = default;
PreparedWrt& PreparedWrt::operator=(PreparedWrt&&) noexcept = default;
PreparedWrt::~PreparedWrt() = default;
const model::Wrt& PreparedWrt::wrt() const { return data_->wrt; }

GeometricSimulator::GeometricSimulator(const model::HandModel& hand,
                                       const model::ObjectModel& object,
                                       const geometry::SignedDistanceField& sdf,
                                       GeometricSimulatorOptions options)
    : hand_(hand), object_(object), sdf_(sdf), options_(options), impl_(std::make_unique<Impl>()) {
  ValidateOptions(options_);
  if (hand.surface_samples().empty()) {
    TACTEX_THROW("GeometricSimulator: the hand " << hand.mjcf_path().string()
                                                 << " has no surface samples");
  }
  const int num_links = static_cast<int>(hand.links().size());
  std::vector<std::vector<Eigen::Vector3d>> points(num_links);
  std::vector<std::vector<int>> sensors(num_links);
  for (const model::SurfaceSample& sample : hand.surface_samples()) {
    TACTEX_CHECK(sample.link >= 0 && sample.link < num_links);
    points[sample.link].push_back(sample.point_in_link);
    sensors[sample.link].push_back(sample.sensor);
  }
  for (int link = 0; link < num_links; ++link) {
    impl_->link_trees.push_back(BuildTree(std::move(points[link]), std::move(sensors[link])));
  }

  // Which links each finger's flexion moves, found by moving it; and how fast their samples
  // go (the largest finite-difference speed over the range, with a margin).
  HandConfiguration open;
  const std::vector<Eigen::Isometry3d> rest = hand.LinkPoses(open);
  constexpr double kProbeRad = 0.3;
  constexpr double kMargin = 1.25;
  for (int f = 0; f < model::kNumFingers; ++f) {
    HandConfiguration bent = open;
    bent.flex_rad[f] = kProbeRad;
    const std::vector<Eigen::Isometry3d> moved = hand.LinkPoses(bent);
    for (int link = 0; link < num_links; ++link) {
      if (!(moved[link].matrix() - rest[link].matrix()).isZero(1e-9)) {
        impl_->moving_links[f].push_back(link);
      }
    }
    double speed = 0.0;
    constexpr int kProbes = 16;
    constexpr double kStep = 1e-3;
    for (int i = 0; i <= kProbes; ++i) {
      HandConfiguration a = open;
      a.flex_rad[f] = hand.max_flex_rad() * i / kProbes;
      HandConfiguration b = a;
      b.flex_rad[f] += kStep;
      const std::vector<Eigen::Isometry3d> pa = hand.LinkPoses(a);
      const std::vector<Eigen::Isometry3d> pb = hand.LinkPoses(b);
      for (int link : impl_->moving_links[f]) {
        for (const Eigen::Vector3d& p : impl_->link_trees[link].points) {
          speed = std::max(speed, (pb[link] * p - pa[link] * p).norm() / kStep);
        }
      }
    }
    impl_->finger_speed_m_per_rad[f] = std::max(kMargin * speed, 1e-3);

    // The knuckle: the finger's link that flexion does not move and its moving links hang from.
    int knuckle = -1;
    for (int link = 0; link < num_links; ++link) {
      if (hand.links()[link].finger == f &&
          std::find(impl_->moving_links[f].begin(), impl_->moving_links[f].end(), link) ==
              impl_->moving_links[f].end()) {
        knuckle = link;
      }
    }
    TACTEX_CHECK(knuckle >= 0);
    impl_->knuckle_link[f] = knuckle;
    const int intervals = static_cast<int>(std::ceil(hand.max_flex_rad() / kFlexIntervalRad));
    constexpr int kSamplesPerInterval = 10;
    for (int k = 0; k < intervals; ++k) {
      std::vector<Eigen::Vector3d> swept;
      for (int i = 0; i <= kSamplesPerInterval; ++i) {
        HandConfiguration c = open;
        c.flex_rad[f] =
            std::min(hand.max_flex_rad(),
                     kFlexIntervalRad * (k + static_cast<double>(i) / kSamplesPerInterval));
        const std::vector<Eigen::Isometry3d> poses = hand.LinkPoses(c);
        const Eigen::Isometry3d in_knuckle = poses[knuckle].inverse();
        for (int link : impl_->moving_links[f]) {
          for (const Eigen::Vector3d& p : impl_->link_trees[link].points) {
            swept.push_back(in_knuckle * (poses[link] * p));
          }
        }
      }
      Eigen::Vector3d low = swept.front();
      Eigen::Vector3d high = low;
      for (const Eigen::Vector3d& p : swept) {
        low = low.cwiseMin(p);
        high = high.cwiseMax(p);
      }
      const Eigen::Vector3d centre = 0.5 * (low + high);
      double radius = 0.0;
      for (const Eigen::Vector3d& p : swept) radius = std::max(radius, (p - centre).norm());
      // Between samples a point moves at most speed · half a sample's flexion.
      radius += impl_->finger_speed_m_per_rad[f] * 0.5 * kFlexIntervalRad / kSamplesPerInterval;
      impl_->swept_spheres[f].emplace_back(centre, radius);
    }
  }
}

GeometricSimulator::~GeometricSimulator() = default;

PreparedWrt GeometricSimulator::Prepare(const model::Wrt& wrt) const {
  if (wrt.waypoints.empty()) TACTEX_THROW("WRT '" << wrt.name << "' has no waypoints");
  if (!(wrt.spread_rad >= 0.0 && wrt.spread_rad <= hand_.max_spread_rad() + 1e-6)) {
    TACTEX_THROW("WRT '" << wrt.name << "': spread " << wrt.spread_rad << " rad outside 0.."
                         << hand_.max_spread_rad());
  }
  if (!(wrt.preshape_flex_rad >= 0.0 && wrt.preshape_flex_rad <= hand_.max_flex_rad() + 1e-6)) {
    TACTEX_THROW("WRT '" << wrt.name << "': preshape flexion " << wrt.preshape_flex_rad
                         << " rad outside 0.." << hand_.max_flex_rad());
  }
  auto data = std::make_unique<PreparedWrt::Data>();
  data->wrt = wrt;
  HandConfiguration config;
  config.spread_rad = wrt.spread_rad;
  config.flex_rad.fill(wrt.preshape_flex_rad);
  data->link_in_hand = hand_.LinkPoses(config);
  std::vector<Eigen::Vector3d> points;
  std::vector<int> sensors;
  for (size_t link = 0; link < impl_->link_trees.size(); ++link) {
    const PointTree& tree = impl_->link_trees[link];
    for (size_t p = 0; p < tree.points.size(); ++p) {
      points.push_back(data->link_in_hand[link] * tree.points[p]);
      sensors.push_back(tree.sensors[p]);
    }
  }
  data->hand = BuildTree(std::move(points), std::move(sensors));
  return PreparedWrt(std::move(data));
}

namespace {

// A reading of sensor `s` whose touching samples are `touches` (world positions given).
ContactReading MakeReading(const model::HandModel& hand, int s,
                           const Eigen::Isometry3d& link_in_world,
                           const Eigen::Vector3d& deepest_world, const Surroundings& env,
                           const GeometricSimulatorOptions& options, std::mt19937_64* rng) {
  const model::SensorInfo& info = hand.sensors()[s];
  ContactReading reading;
  reading.sensor = s;
  reading.kind = info.kind;
  if (info.kind == model::SensorKind::kPad) {
    const Eigen::Isometry3d site = link_in_world * info.site_in_link;
    reading.location_world = site.translation();
    reading.normal_world = -site.linear().col(2);
    reading.normal_measured = false;
    return reading;
  }
  env.Nearest(deepest_world, &reading.location_world, &reading.normal_world);
  reading.normal_measured = true;
  if (rng != nullptr && options.fingertip_location_noise_m > 0.0) {
    std::normal_distribution<double> noise(0.0, options.fingertip_location_noise_m);
    reading.location_world += Eigen::Vector3d(noise(*rng), noise(*rng), noise(*rng));
  }
  if (rng != nullptr && options.fingertip_normal_noise_rad > 0.0) {
    reading.normal_world =
        PerturbDirection(reading.normal_world, options.fingertip_normal_noise_rad, *rng);
  }
  return reading;
}

// The deepest touching sample of each sensor, as (sensor, index into touches).
std::vector<std::pair<int, int>> DeepestPerSensor(const std::vector<Touch>& touches,
                                                  const std::vector<int>& sensor_of_point) {
  std::vector<std::pair<int, int>> deepest;
  for (size_t t = 0; t < touches.size(); ++t) {
    const int s = sensor_of_point[touches[t].point];
    if (s < 0) continue;
    auto it = std::find_if(deepest.begin(), deepest.end(),
                           [s](const std::pair<int, int>& d) { return d.first == s; });
    if (it == deepest.end()) {
      deepest.emplace_back(s, static_cast<int>(t));
    } else if (touches[t].distance < touches[it->second].distance) {
      it->second = static_cast<int>(t);
    }
  }
  std::sort(deepest.begin(), deepest.end());
  return deepest;
}

}  // namespace

Observation GeometricSimulator::Simulate(const PreparedWrt& prepared, const TablePose& at,
                                         const TablePose& object_pose, GeometricTrace* trace_out,
                                         std::mt19937_64* rng) const {
  const PreparedWrt::Data& data = *prepared.data_;
  const model::Wrt& wrt = data.wrt;
  GeometricTrace trace;
  Observation observation = LabelledObservation();
  const Surroundings env(sdf_, object_pose, options_.table, &trace.distance_queries);
  const double tolerance = options_.contact_tolerance_m;
  const bool arm_sensed_only = options_.arm_unsensed == UnsensedContact::kIgnore;

  // The arm's path: the start, above the first waypoint, down to it, then the waypoints.
  const std::vector<Eigen::Isometry3d> waypoints = wrt.Instantiate(at);
  const model::MotionPlanOptions& motion_plan = options_.motion;
  const model::ArmPath arm_path = model::PlanArmPath(
      options_.include_transit ? std::optional(model::StartPose(motion_plan)) : std::nullopt,
      waypoints, motion_plan);
  const std::vector<Eigen::Isometry3d>& path = arm_path.poses;

  // Guarded move by conservative advancement along each segment; the first touch is
  // bisected to the configured resolution.
  const PointTree& hand_tree = data.hand;
  int stop_segment = static_cast<int>(path.size()) - 2;
  double stop_t = 1.0;
  Eigen::Isometry3d stop_pose = path.back();
  std::vector<ContactReading> arm_readings;
  const auto clearance_at = [&](const Eigen::Isometry3d& pose) {
    return Clearance(hand_tree, pose, env, arm_sensed_only);
  };
  bool stopped = false;
  if (path.size() == 1) {
    stop_segment = 0;
    stop_t = 0.0;
  }
  for (size_t seg = 0; seg + 1 < path.size() || (path.size() == 1 && seg == 0); ++seg) {
    const Eigen::Isometry3d& a = path[seg];
    const Eigen::Isometry3d& b = path.size() == 1 ? path[0] : path[seg + 1];
    // Bounds on how fast any sample moves per unit of t: in all, and vertically (toward the
    // table).
    const double turn = RotationAngle(a.linear(), b.linear()) * hand_tree.max_norm;
    const double speed = (b.translation() - a.translation()).norm() + turn;
    const double vertical_speed = std::abs(b.translation().z() - a.translation().z()) + turn;
    double t = 0.0;
    double t_free = -1.0;
    while (true) {
      const Eigen::Isometry3d pose = Interpolate(a, b, t);
      const Clearances clearances = clearance_at(pose);
      if (clearances.min() <= tolerance) {
        double hit = t;
        if (t_free >= 0.0) {
          double lo = t_free;
          while ((hit - lo) * speed > options_.arm_resolution_m) {
            const double mid = 0.5 * (lo + hit);
            if (clearance_at(Interpolate(a, b, mid)).min() <= tolerance) {
              hit = mid;
            } else {
              lo = mid;
            }
          }
          t_free = lo;
        }
        const Eigen::Isometry3d hit_pose = Interpolate(a, b, hit);
        const std::vector<Touch> touches = Touching(
            hand_tree, hit_pose, env, tolerance + options_.simultaneous_contact_m, arm_sensed_only);
        const auto deepest = DeepestPerSensor(touches, hand_tree.sensors);
        stop_segment = static_cast<int>(seg);
        if (!deepest.empty()) {
          trace.arm_contact = true;
          stop_t = hit;
          stop_pose = hit_pose;
          for (const auto& [s, index] : deepest) {
            const int link = hand_.sensors()[s].link;
            arm_readings.push_back(MakeReading(hand_, s, hit_pose * data.link_in_hand[link],
                                               hit_pose * hand_tree.points[touches[index].point],
                                               env, options_, rng));
          }
        } else {
          // Only unsensed surfaces touch: the arm is blocked just short of them.
          trace.arm_blocked = true;
          stop_t = std::max(t_free, 0.0);
          stop_pose = Interpolate(a, b, stop_t);
        }
        stopped = true;
        break;
      }
      t_free = t;
      if (t >= 1.0 || speed <= 0.0) break;
      double step = std::max(clearances.object - tolerance, options_.min_step_m) / speed;
      if (vertical_speed > 0.0) {
        step = std::min(
            step, std::max(clearances.table - tolerance, options_.min_step_m) / vertical_speed);
      }
      t = std::min(1.0, t + step);
    }
    if (stopped || path.size() == 1) break;
  }

  HandConfiguration stop_config;
  stop_config.hand_in_world = stop_pose;
  stop_config.spread_rad = wrt.spread_rad;
  stop_config.flex_rad.fill(wrt.preshape_flex_rad);
  MotionObservation& arm = observation.motions[0];
  arm.contacts = arm_readings;
  arm.stop = stop_config;
  if (options_.record_swept_paths) {
    for (int seg = 0; seg <= stop_segment && seg + 1 < static_cast<int>(path.size()); ++seg) {
      const Eigen::Isometry3d& a = path[seg];
      const Eigen::Isometry3d& b = path[seg + 1];
      const double end_t = seg == stop_segment ? stop_t : 1.0;
      const int steps = model::ArmSampleSteps(a, b, end_t, motion_plan);
      for (int i = seg == 0 ? 0 : 1; i <= steps; ++i) {
        HandConfiguration c = stop_config;
        c.hand_in_world = Interpolate(a, b, end_t * i / steps);
        arm.swept_path.push_back(c);
      }
    }
    if (arm.swept_path.empty()) arm.swept_path.push_back(stop_config);
    arm.swept_path.push_back(stop_config);
  }

  trace.arm_distance_queries = trace.distance_queries;

  // Each finger closes on its own from the arm's stop.
  const double max_flex = hand_.max_flex_rad();
  for (int f = 0; f < model::kNumFingers; ++f) {
    MotionObservation& motion = observation.motions[f + 1];
    const bool touching_already =
        std::any_of(arm_readings.begin(), arm_readings.end(),
                    [&](const ContactReading& r) { return hand_.sensors()[r.sensor].finger == f; });
    const std::vector<int>& links = impl_->moving_links[f];
    const double speed = impl_->finger_speed_m_per_rad[f];
    const auto config_at = [&](double q) {
      HandConfiguration c = stop_config;
      c.flex_rad[f] = q;
      return c;
    };
    const auto finger_clearance = [&](const std::vector<Eigen::Isometry3d>& poses) {
      double d = kInfinity;
      for (int link : links) {
        d = std::min(d, Clearance(impl_->link_trees[link], poses[link], env, false).min());
      }
      return d;
    };
    const double q0 = wrt.preshape_flex_rad;
    double q_stop = q0;
    if (!touching_already) {
      double q = q0;
      double q_free = -1.0;
      bool done = false;
      const Eigen::Isometry3d knuckle_in_world =
          hand_.LinkPoses(stop_config)[impl_->knuckle_link[f]];
      const auto& spheres = impl_->swept_spheres[f];
      while (!done) {
        // Skip the flexion intervals whose swept sphere stays clear.
        for (int k = static_cast<int>(q / kFlexIntervalRad);
             k < static_cast<int>(spheres.size()) && q < max_flex; ++k) {
          const auto& [centre, radius] = spheres[k];
          if (env.Distance(knuckle_in_world * centre) - radius <= tolerance) break;
          q = std::min(max_flex, kFlexIntervalRad * (k + 1));
          q_free = q;
        }
        const std::vector<Eigen::Isometry3d> poses = hand_.LinkPoses(config_at(q));
        const double d = finger_clearance(poses);
        if (d <= tolerance) {
          double hit = q;
          if (q_free >= 0.0) {
            double lo = q_free;
            while (hit - lo > options_.finger_resolution_rad) {
              const double mid = 0.5 * (lo + hit);
              if (finger_clearance(hand_.LinkPoses(config_at(mid))) <= tolerance) {
                hit = mid;
              } else {
                lo = mid;
              }
            }
            q_free = lo;
          }
          const std::vector<Eigen::Isometry3d> hit_poses = hand_.LinkPoses(config_at(hit));
          std::vector<std::pair<int, std::pair<int, Eigen::Vector3d>>>
              deepest;  // sensor → (link, point)
          std::vector<double> depth;
          for (int link : links) {
            const PointTree& tree = impl_->link_trees[link];
            const std::vector<Touch> touches = Touching(
                tree, hit_poses[link], env, tolerance + options_.simultaneous_contact_m, false);
            for (const auto& [s, index] : DeepestPerSensor(touches, tree.sensors)) {
              if (hand_.sensors()[s].finger != f) continue;
              const Eigen::Vector3d p = hit_poses[link] * tree.points[touches[index].point];
              // Clang before 16 cannot capture a structured binding: capture a copy.
              auto it = std::find_if(deepest.begin(), deepest.end(),
                                     [sensor = s](const auto& e) { return e.first == sensor; });
              if (it == deepest.end()) {
                deepest.push_back({s, {link, p}});
                depth.push_back(touches[index].distance);
              } else if (touches[index].distance < depth[it - deepest.begin()]) {
                *it = {s, {link, p}};
                depth[it - deepest.begin()] = touches[index].distance;
              }
            }
          }
          std::sort(deepest.begin(), deepest.end(),
                    [](const auto& x, const auto& y) { return x.first < y.first; });
          if (!deepest.empty()) {
            trace.finger_contact[f] = true;
            q_stop = hit;
            for (const auto& [s, where] : deepest) {
              const int link = hand_.sensors()[s].link;
              motion.contacts.push_back(
                  MakeReading(hand_, s, hit_poses[link], where.second, env, options_, rng));
            }
          } else {
            trace.finger_blocked[f] = true;
            q_stop = std::max(q_free, q0);
          }
          done = true;
          break;
        }
        q_free = q;
        if (q >= max_flex) {
          trace.finger_closed[f] = true;
          q_stop = max_flex;
          break;
        }
        q = std::min(max_flex, q + std::max(d - tolerance, options_.min_step_m) / speed);
      }
    }
    motion.stop = config_at(q_stop);
    if (options_.record_swept_paths) {
      const int steps = model::FingerSampleSteps(q0, q_stop, motion_plan);
      for (int i = 0; i <= steps; ++i)
        motion.swept_path.push_back(config_at(q0 + (q_stop - q0) * i / steps));
      motion.swept_path.push_back(motion.stop);
    }
  }
  if (trace_out != nullptr) *trace_out = trace;
  return observation;
}

}  // namespace tactex::estimation
