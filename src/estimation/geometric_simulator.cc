#include "tactex/estimation/geometric_simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "tactex/common/config_check.h"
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

}  // namespace

bool GeometricSimulatorOptions::IsValid(std::string* error) const {
  return CheckNested(motion, "motion", error) &&
         Require(std::isfinite(contact_tolerance_m), "contact_tolerance_m", "finite",
                 contact_tolerance_m, error) &&
         CheckNonNegative(simultaneous_contact_m, "simultaneous_contact_m", error) &&
         CheckPositive(arm_resolution_m, "arm_resolution_m", error) &&
         CheckPositive(finger_resolution_rad, "finger_resolution_rad", error) &&
         CheckPositive(min_step_m, "min_step_m", error) &&
         CheckNonNegative(fingertip_location_noise_m, "fingertip_location_noise_m", error) &&
         CheckNonNegative(fingertip_normal_noise_rad, "fingertip_normal_noise_rad", error);
}

namespace {

constexpr double kFlexIntervalRad = 0.1;

// What one finger's flexion moves.
struct FingerGeometry {
  // The links that flexion moves, and a bound on how fast any of their samples moves per
  // radian of proximal flexion.
  std::vector<int> moving_links;
  double speed_m_per_rad = 0.0;
  // The link its flexion moves relative to (the knuckle), and spheres in that link's frame
  // bounding everything the moving links sweep over flexion intervals
  // [k, k + 1) · kFlexIntervalRad: a closing finger skips an interval its sphere keeps clear.
  int knuckle_link = 0;
  std::vector<std::pair<Eigen::Vector3d, double>> swept_spheres;
};

}  // namespace

struct GeometricSimulator::Impl {
  std::vector<PointTree> link_trees;  // per link: its samples in the link frame
  std::array<FingerGeometry, model::kNumFingers> fingers;
};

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
  ThrowIfInvalid(options_, "GeometricSimulatorOptions");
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
    FingerGeometry& finger = impl_->fingers[f];
    HandConfiguration bent = open;
    bent.flex_rad[f] = kProbeRad;
    const std::vector<Eigen::Isometry3d> moved = hand.LinkPoses(bent);
    for (int link = 0; link < num_links; ++link) {
      if (!(moved[link].matrix() - rest[link].matrix()).isZero(1e-9)) {
        finger.moving_links.push_back(link);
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
      for (int link : finger.moving_links) {
        for (const Eigen::Vector3d& p : impl_->link_trees[link].points) {
          speed = std::max(speed, (pb[link] * p - pa[link] * p).norm() / kStep);
        }
      }
    }
    finger.speed_m_per_rad = std::max(kMargin * speed, 1e-3);

    // The knuckle: the finger's link that flexion does not move and its moving links hang from.
    int knuckle = -1;
    for (int link = 0; link < num_links; ++link) {
      if (hand.links()[link].finger == f &&
          std::find(finger.moving_links.begin(), finger.moving_links.end(), link) ==
              finger.moving_links.end()) {
        knuckle = link;
      }
    }
    TACTEX_CHECK(knuckle >= 0);
    finger.knuckle_link = knuckle;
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
        for (int link : finger.moving_links) {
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
      radius += finger.speed_m_per_rad * 0.5 * kFlexIntervalRad / kSamplesPerInterval;
      finger.swept_spheres.emplace_back(centre, radius);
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
    reading.pad_axis_world = site.linear().col(0);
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

// What the steps of one Simulate call share: the hand, the options, the surroundings at the
// object's pose, and what the call records (its trace, and the noise it draws).
struct SimulationRun {
  const model::HandModel& hand;
  const GeometricSimulatorOptions& options;
  const Surroundings& env;
  GeometricTrace& trace;
  std::mt19937_64* rng;
};

// Narrows [*free, *hit] of a motion's parameter (clear at *free, touching at *hit) by
// bisection until it spans at most `resolution` of travel, `travel_per_unit` per unit.
template <typename TouchesAt>
void BisectFirstTouch(double travel_per_unit, double resolution, const TouchesAt& touches_at,
                      double* free, double* hit) {
  double lo = *free;
  while ((*hit - lo) * travel_per_unit > resolution) {
    const double mid = 0.5 * (lo + *hit);
    if (touches_at(mid)) {
      *hit = mid;
    } else {
      lo = mid;
    }
  }
  *free = lo;
}

// The first parameter at which a guarded move touches (within the contact tolerance), and
// the last one found clear before it (−1 when it touched at its start).
struct FirstTouch {
  double hit = 0.0;
  double free = -1.0;
};

// The arm's path: the start (when the options include the transit), above the first
// waypoint, down to it, then the WRT's waypoints at `at` (model::PlanArmPath).
std::vector<Eigen::Isometry3d> ArmPath(const model::Wrt& wrt, const TablePose& at,
                                       const GeometricSimulatorOptions& options) {
  const model::MotionPlanOptions& motion_plan = options.motion;
  return model::PlanArmPath(
             options.include_transit ? std::optional(model::StartPose(motion_plan)) : std::nullopt,
             wrt.Instantiate(at), motion_plan)
      .poses;
}

// Bounds on how fast any sample of `tree` moves per unit of t from a to b: in all, and
// vertically (toward the table).
struct SampleSpeed {
  double any = 0.0;
  double vertical = 0.0;
};

SampleSpeed SpeedAlong(const PointTree& tree, const Eigen::Isometry3d& a,
                       const Eigen::Isometry3d& b) {
  const double turn = RotationAngle(a.linear(), b.linear()) * tree.max_norm;
  return {(b.translation() - a.translation()).norm() + turn,
          std::abs(b.translation().z() - a.translation().z()) + turn};
}

// Conservative advancement of the hand from a to b: steps as far as the clearance to the
// object and to the table allows (at least min_step_m of sample travel), until a pose is
// within the tolerance; nullopt when it reaches b clear.
std::optional<FirstTouch> AdvanceArm(const SimulationRun& run, const PointTree& hand_tree,
                                     const Eigen::Isometry3d& a, const Eigen::Isometry3d& b,
                                     const SampleSpeed& speed, bool sensed_only) {
  const double tolerance = run.options.contact_tolerance_m;
  double t = 0.0;
  double t_free = -1.0;
  while (true) {
    const Clearances clearances = Clearance(hand_tree, Interpolate(a, b, t), run.env, sensed_only);
    if (clearances.min() <= tolerance) return FirstTouch{t, t_free};
    t_free = t;
    if (t >= 1.0 || speed.any <= 0.0) return std::nullopt;
    double advance = std::max(clearances.object - tolerance, run.options.min_step_m) / speed.any;
    if (speed.vertical > 0.0) {
      advance = std::min(
          advance, std::max(clearances.table - tolerance, run.options.min_step_m) / speed.vertical);
    }
    t = std::min(1.0, t + advance);
  }
}

// Where the arm's guarded move stopped: on which segment of its path, how far along it,
// the hand's pose there, and the readings of the sensors that stopped it.
struct ArmStop {
  bool blocked = false;  // an unsensed surface stopped it (kStop)
  int segment = 0;
  double t = 1.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::vector<ContactReading> readings;
};

// The arm's stop at a touch on segment `segment` (a to b): the touch located by bisection;
// the deepest touching sample of each sensed surface gives a reading, and without any (only
// unsensed surfaces touch) the arm is blocked just short of them.
ArmStop StopArmAt(const SimulationRun& run, const PointTree& hand_tree,
                  const std::vector<Eigen::Isometry3d>& link_in_hand, int segment,
                  const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, const SampleSpeed& speed,
                  FirstTouch touch, bool sensed_only) {
  const GeometricSimulatorOptions& options = run.options;
  const double tolerance = options.contact_tolerance_m;
  if (touch.free >= 0.0) {
    BisectFirstTouch(
        speed.any, options.arm_resolution_m,
        [&](double t) {
          return Clearance(hand_tree, Interpolate(a, b, t), run.env, sensed_only).min() <=
                 tolerance;
        },
        &touch.free, &touch.hit);
  }
  const Eigen::Isometry3d hit_pose = Interpolate(a, b, touch.hit);
  const std::vector<Touch> touches = Touching(
      hand_tree, hit_pose, run.env, tolerance + options.simultaneous_contact_m, sensed_only);
  const auto deepest = DeepestPerSensor(touches, hand_tree.sensors);
  ArmStop stop;
  stop.segment = segment;
  if (deepest.empty()) {
    run.trace.arm_blocked = true;
    stop.blocked = true;
    stop.t = std::max(touch.free, 0.0);
    stop.pose = Interpolate(a, b, stop.t);
    return stop;
  }
  run.trace.arm_contact = true;
  stop.t = touch.hit;
  stop.pose = hit_pose;
  for (const auto& [s, index] : deepest) {
    const int link = run.hand.sensors()[s].link;
    stop.readings.push_back(MakeReading(run.hand, s, hit_pose * link_in_hand[link],
                                        hit_pose * hand_tree.points[touches[index].point], run.env,
                                        options, run.rng));
  }
  return stop;
}

// The guarded move along `path` (a single pose: the hand placed there), stopped at the first
// touch; at the path's end when nothing touched.
ArmStop MoveArm(const SimulationRun& run, const PointTree& hand_tree,
                const std::vector<Eigen::Isometry3d>& link_in_hand,
                const std::vector<Eigen::Isometry3d>& path) {
  const bool sensed_only = run.options.arm_unsensed == UnsensedContact::kIgnore;
  const bool placed = path.size() == 1;
  for (size_t seg = 0; seg + 1 < path.size() || (placed && seg == 0); ++seg) {
    const Eigen::Isometry3d& a = path[seg];
    const Eigen::Isometry3d& b = placed ? path[0] : path[seg + 1];
    const SampleSpeed speed = SpeedAlong(hand_tree, a, b);
    const std::optional<FirstTouch> touch = AdvanceArm(run, hand_tree, a, b, speed, sensed_only);
    if (touch.has_value()) {
      return StopArmAt(run, hand_tree, link_in_hand, static_cast<int>(seg), a, b, speed, *touch,
                       sensed_only);
    }
    if (placed) break;
  }
  ArmStop end;
  end.segment = placed ? 0 : static_cast<int>(path.size()) - 2;
  end.t = placed ? 0.0 : 1.0;
  end.pose = path.back();
  return end;
}

// The arm's swept path: its configurations along `path` up to the stop, at the motion
// plan's sample spacing, ending with the stop (recorded twice, as every world does).
std::vector<HandConfiguration> ArmSweptPath(const std::vector<Eigen::Isometry3d>& path,
                                            const ArmStop& stop,
                                            const HandConfiguration& stop_config,
                                            const model::MotionPlanOptions& motion_plan) {
  std::vector<HandConfiguration> swept;
  for (int seg = 0; seg <= stop.segment && seg + 1 < static_cast<int>(path.size()); ++seg) {
    const Eigen::Isometry3d& a = path[seg];
    const Eigen::Isometry3d& b = path[seg + 1];
    const double end_t = seg == stop.segment ? stop.t : 1.0;
    const int steps = model::ArmSampleSteps(a, b, end_t, motion_plan);
    for (int i = seg == 0 ? 0 : 1; i <= steps; ++i) {
      HandConfiguration c = stop_config;
      c.hand_in_world = Interpolate(a, b, end_t * i / steps);
      swept.push_back(c);
    }
  }
  if (swept.empty()) swept.push_back(stop_config);
  swept.push_back(stop_config);
  return swept;
}

// One finger closing from the arm's stop: its configurations, its moving links' clearance.
class ClosingFinger {
 public:
  ClosingFinger(const SimulationRun& run, const std::vector<PointTree>& link_trees,
                const FingerGeometry& geometry, int finger, const HandConfiguration& arm_stop)
      : run_(run),
        link_trees_(link_trees),
        geometry_(geometry),
        finger_(finger),
        arm_stop_(arm_stop) {}

  HandConfiguration ConfigAt(double flex_rad) const {
    HandConfiguration c = arm_stop_;
    c.flex_rad[finger_] = flex_rad;
    return c;
  }

  // Closes the finger from flexion `q0` until it touches, stalls or is fully closed; returns
  // where it stopped, with its readings added to `readings`.
  double Close(double q0, std::vector<ContactReading>* readings) const {
    const std::optional<FirstTouch> touch = Advance(q0);
    if (touch.has_value()) return StopAt(*touch, q0, readings);
    run_.trace.finger_closed[finger_] = true;
    return run_.hand.max_flex_rad();
  }

  // Its swept path from `q0` to `q_stop` at the motion plan's sample spacing, ending with
  // the stop (recorded twice, as every world does).
  std::vector<HandConfiguration> SweptPath(double q0, double q_stop) const {
    std::vector<HandConfiguration> swept;
    const int steps = model::FingerSampleSteps(q0, q_stop, run_.options.motion);
    for (int i = 0; i <= steps; ++i) swept.push_back(ConfigAt(q0 + (q_stop - q0) * i / steps));
    swept.push_back(ConfigAt(q_stop));
    return swept;
  }

 private:
  // The deepest touching sample of one sensor (world).
  struct SensorTouch {
    int sensor = -1;
    Eigen::Vector3d point_world = Eigen::Vector3d::Zero();
    double distance = 0.0;
  };

  // The smallest clearance of the moving links' samples at link poses `poses`.
  double ClearanceAt(const std::vector<Eigen::Isometry3d>& poses) const {
    double d = kInfinity;
    for (int link : geometry_.moving_links) {
      d = std::min(d, Clearance(link_trees_[link], poses[link], run_.env, false).min());
    }
    return d;
  }

  // Conservative advancement in flexion from `q0`: skips the intervals whose swept sphere
  // stays clear, then steps as far as the clearance allows (at least min_step_m of sample
  // travel), until the finger is within the tolerance; nullopt when it closes fully.
  std::optional<FirstTouch> Advance(double q0) const {
    const double tolerance = run_.options.contact_tolerance_m;
    const double max_flex = run_.hand.max_flex_rad();
    const Eigen::Isometry3d knuckle_in_world =
        run_.hand.LinkPoses(arm_stop_)[geometry_.knuckle_link];
    const auto& spheres = geometry_.swept_spheres;
    double q = q0;
    double q_free = -1.0;
    while (true) {
      for (int k = static_cast<int>(q / kFlexIntervalRad);
           k < static_cast<int>(spheres.size()) && q < max_flex; ++k) {
        const auto& [centre, radius] = spheres[k];
        if (run_.env.Distance(knuckle_in_world * centre) - radius <= tolerance) break;
        q = std::min(max_flex, kFlexIntervalRad * (k + 1));
        q_free = q;
      }
      const double d = ClearanceAt(run_.hand.LinkPoses(ConfigAt(q)));
      if (d <= tolerance) return FirstTouch{q, q_free};
      q_free = q;
      if (q >= max_flex) return std::nullopt;
      q = std::min(max_flex, q + std::max(d - tolerance, run_.options.min_step_m) /
                                     geometry_.speed_m_per_rad);
    }
  }

  // The finger's stop at a touch, located by bisection, with a reading of each of its
  // sensors that touches (the deepest sample of each, over the moving links); without any
  // (only unsensed surfaces touch) it stalls just short of them, never before `q0`.
  double StopAt(FirstTouch touch, double q0, std::vector<ContactReading>* readings) const {
    const GeometricSimulatorOptions& options = run_.options;
    const double tolerance = options.contact_tolerance_m;
    if (touch.free >= 0.0) {
      BisectFirstTouch(
          1.0, options.finger_resolution_rad,
          [&](double q) { return ClearanceAt(run_.hand.LinkPoses(ConfigAt(q))) <= tolerance; },
          &touch.free, &touch.hit);
    }
    const std::vector<Eigen::Isometry3d> hit_poses = run_.hand.LinkPoses(ConfigAt(touch.hit));
    const std::vector<SensorTouch> deepest = DeepestOfFinger(hit_poses);
    if (deepest.empty()) {
      run_.trace.finger_blocked[finger_] = true;
      return std::max(touch.free, q0);
    }
    run_.trace.finger_contact[finger_] = true;
    for (const SensorTouch& touched : deepest) {
      const int link = run_.hand.sensors()[touched.sensor].link;
      readings->push_back(MakeReading(run_.hand, touched.sensor, hit_poses[link],
                                      touched.point_world, run_.env, options, run_.rng));
    }
    return touch.hit;
  }

  // The deepest touching sample of each of the finger's sensors, over its moving links at
  // `poses`, by sensor.
  std::vector<SensorTouch> DeepestOfFinger(const std::vector<Eigen::Isometry3d>& poses) const {
    const double threshold = run_.options.contact_tolerance_m + run_.options.simultaneous_contact_m;
    std::vector<SensorTouch> deepest;
    for (int link : geometry_.moving_links) {
      const PointTree& tree = link_trees_[link];
      const std::vector<Touch> touches = Touching(tree, poses[link], run_.env, threshold, false);
      for (const auto& [s, index] : DeepestPerSensor(touches, tree.sensors)) {
        if (run_.hand.sensors()[s].finger != finger_) continue;
        const Eigen::Vector3d p = poses[link] * tree.points[touches[index].point];
        // Clang before 16 cannot capture a structured binding: capture a copy.
        auto it = std::find_if(deepest.begin(), deepest.end(),
                               [sensor = s](const SensorTouch& e) { return e.sensor == sensor; });
        if (it == deepest.end()) {
          deepest.push_back({s, p, touches[index].distance});
        } else if (touches[index].distance < it->distance) {
          *it = {s, p, touches[index].distance};
        }
      }
    }
    std::sort(deepest.begin(), deepest.end(),
              [](const SensorTouch& x, const SensorTouch& y) { return x.sensor < y.sensor; });
    return deepest;
  }

  const SimulationRun& run_;
  const std::vector<PointTree>& link_trees_;
  const FingerGeometry& geometry_;
  int finger_;
  const HandConfiguration& arm_stop_;
};

// Whether the arm's readings include one of finger `f`'s sensors.
bool TouchesFinger(const model::HandModel& hand, const std::vector<ContactReading>& readings,
                   int f) {
  return std::any_of(readings.begin(), readings.end(),
                     [&](const ContactReading& r) { return hand.sensors()[r.sensor].finger == f; });
}

}  // namespace

Observation GeometricSimulator::Simulate(const PreparedWrt& prepared, const TablePose& at,
                                         const TablePose& object_pose, GeometricTrace* trace_out,
                                         std::mt19937_64* rng) const {
  const PreparedWrt::Data& data = *prepared.data_;
  const model::Wrt& wrt = data.wrt;
  GeometricTrace trace;
  const Surroundings env(sdf_, object_pose, options_.table, &trace.distance_queries);
  const SimulationRun run{hand_, options_, env, trace, rng};
  Observation observation = LabelledObservation();

  // The arm: a guarded move along its path, stopped by the first touch.
  const std::vector<Eigen::Isometry3d> path = ArmPath(wrt, at, options_);
  const ArmStop arm_stop = MoveArm(run, data.hand, data.link_in_hand, path);
  HandConfiguration stop_config;
  stop_config.hand_in_world = arm_stop.pose;
  stop_config.spread_rad = wrt.spread_rad;
  stop_config.flex_rad.fill(wrt.preshape_flex_rad);
  MotionObservation& arm = observation.motions[0];
  arm.contacts = arm_stop.readings;
  arm.felt = arm_stop.blocked && options_.wrist_sensing;
  arm.stop = stop_config;
  if (options_.record_swept_paths) {
    arm.swept_path = ArmSweptPath(path, arm_stop, stop_config, options_.motion);
  }
  trace.arm_distance_queries = trace.distance_queries;

  // Each finger closes on its own from the arm's stop, unless the arm's contact is on it
  // or the WRT keeps the fingers at their preshape.
  const double q0 = wrt.preshape_flex_rad;
  for (int f = 0; f < model::kNumFingers; ++f) {
    MotionObservation& motion = observation.motions[f + 1];
    const ClosingFinger finger(run, impl_->link_trees, impl_->fingers[f], f, stop_config);
    const bool stays = !wrt.close_fingers || TouchesFinger(hand_, arm_stop.readings, f);
    const double q_stop = stays ? q0 : finger.Close(q0, &motion.contacts);
    motion.stop = finger.ConfigAt(q_stop);
    if (options_.record_swept_paths) motion.swept_path = finger.SweptPath(q0, q_stop);
  }
  if (trace_out != nullptr) *trace_out = trace;
  return observation;
}

}  // namespace tactex::estimation
