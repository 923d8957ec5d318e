#include "tactex/estimation/transition_model.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "tactex/common/config_check.h"
#include "tactex/common/error.h"

namespace tactex::estimation {
namespace {

using belief::Axis;
using belief::Belief;
using belief::kNumAxes;
using belief::PoseGrid;
using geometry::kPi;
using geometry::TablePose;

// P(a < Z < b), Z standard normal.
double NormalMass(double a, double b) {
  constexpr double kInvSqrt2 = 0.70710678118654752440;
  if (a >= 0.0) return 0.5 * (std::erfc(a * kInvSqrt2) - std::erfc(b * kInvSqrt2));
  if (b <= 0.0) return 0.5 * (std::erfc(-b * kInvSqrt2) - std::erfc(-a * kInvSqrt2));
  return 0.5 * (std::erf(b * kInvSqrt2) - std::erf(a * kInvSqrt2));
}

// Weights for cell offsets −K..K of a Gaussian of `sigma` on cells of `cell_size`: the mass
// of each offset's cell, cut where a cell starts beyond `truncate` σ or `max_reach` cells
// (the axis's count: farther offsets fall off the grid, or wrap once around), normalized.
std::vector<double> Kernel(double sigma, double cell_size, double truncate, int max_reach) {
  if (sigma <= 0.0) return {1.0};
  // In double first: a σ of many cells (a prior of 1e-9 m) overflows an int.
  const int reach = static_cast<int>(
      std::min(std::floor(truncate * sigma / cell_size + 0.5), static_cast<double>(max_reach)));
  std::vector<double> weights(2 * reach + 1);
  for (int o = -reach; o <= reach; ++o) {
    weights[o + reach] = NormalMass((o - 0.5) * cell_size / sigma, (o + 0.5) * cell_size / sigma);
  }
  const double sum = std::accumulate(weights.begin(), weights.end(), 0.0);
  for (double& w : weights) w /= sum;
  return weights;
}

// Convolves a dense distribution over `grid` with a separable kernel, one axis at a time;
// mass pushed past a non-wrapping border is dropped.
std::vector<double> Convolve(std::vector<double> values, const PoseGrid& grid, double sigma_m,
                             const TransitionModelConfig& config) {
  const std::array<int, kNumAxes> counts = grid.counts();
  const std::array<int, kNumAxes> strides = {1, counts[0], counts[0] * counts[1]};
  std::vector<double> out(values.size());
  for (int a = 0; a < kNumAxes; ++a) {
    const Axis axis = static_cast<Axis>(a);
    const double sigma = axis == Axis::kTheta ? sigma_m / config.metres_per_radian : sigma_m;
    const std::vector<double> kernel =
        Kernel(sigma, grid.cell_size(axis), config.truncate_sigmas, counts[a]);
    if (kernel.size() == 1) continue;
    const int reach = static_cast<int>(kernel.size() / 2);
    const bool wraps = axis == Axis::kTheta && grid.theta_wraps();
    const int n = counts[a];
    const int stride = strides[a];
    // Where each cell of a line sends its mass (offset within the line) and with what weight,
    // offsets in increasing order: the same sums, in the same order, for every line.
    std::vector<int> first_target(n + 1, 0);
    std::vector<std::pair<int, double>> targets;
    targets.reserve(static_cast<size_t>(n) * kernel.size());
    for (int c = 0; c < n; ++c) {
      for (int o = -reach; o <= reach; ++o) {
        int d = c + o;
        if (wraps) {
          d = ((d % n) + n) % n;
        } else if (d < 0 || d >= n) {
          continue;
        }
        targets.emplace_back(d * stride, kernel[o + reach]);
      }
      first_target[c + 1] = static_cast<int>(targets.size());
    }
    std::fill(out.begin(), out.end(), 0.0);
    // The lines along the axis start at low + high · stride · n, low < stride.
    const int num_high = static_cast<int>(values.size()) / (stride * n);
    if (stride == 1) {
      for (int high = 0; high < num_high; ++high) {
        const int line = high * n;
        double* const line_out = out.data() + line;
        for (int c = 0; c < n; ++c) {
          const double v = values[line + c];
          if (v == 0.0) continue;
          for (int t = first_target[c]; t < first_target[c + 1]; ++t) {
            line_out[targets[t].first] += v * targets[t].second;
          }
        }
      }
    } else {
      // The `stride` lines of one `high` side by side: each source row (one c) is added to
      // its target rows in a contiguous loop over `low`. Every output cell still takes its
      // terms in the order of c, then of the kernel's offsets, as line by line; the terms of
      // zero cells, which the line-by-line loop skipped, are +0 and leave every sum (of
      // non-negative terms) unchanged, so the result is the same bit for bit. Rows without
      // mass are skipped.
      for (int high = 0; high < num_high; ++high) {
        const double* const block = values.data() + static_cast<size_t>(high) * stride * n;
        double* const block_out = out.data() + static_cast<size_t>(high) * stride * n;
        for (int c = 0; c < n; ++c) {
          const double* const row = block + static_cast<size_t>(c) * stride;
          if (std::all_of(row, row + stride, [](double v) { return v == 0.0; })) continue;
          for (int t = first_target[c]; t < first_target[c + 1]; ++t) {
            double* const row_out = block_out + targets[t].first;
            const double w = targets[t].second;
            for (int low = 0; low < stride; ++low) row_out[low] += row[low] * w;
          }
        }
      }
    }
    std::swap(values, out);
  }
  return values;
}

// Where one axis's coordinate u (PoseGrid::Coordinate) falls: the two cells whose centres
// bracket it and their trilinear weights. False when u is outside a non-wrapping axis.
bool Bracket(double u, int n, bool wraps, std::array<int, 2>* corner,
             std::array<double, 2>* weight) {
  if (!wraps) {
    if (!(u >= -0.5 && u <= n - 0.5)) return false;
    u = std::clamp(u, 0.0, static_cast<double>(n - 1));
  }
  const double floor_u = std::floor(u);
  const double f = u - floor_u;
  int low = static_cast<int>(floor_u);
  int high = low + 1;
  if (wraps) {
    low = ((low % n) + n) % n;
    high = ((high % n) + n) % n;
  } else {
    high = std::min(high, n - 1);
  }
  *corner = {low, high};
  *weight = {1.0 - f, f};
  return true;
}

// Moves each cell's mass to map(canonical pose), shared trilinearly between the cells around
// it; a target outside the grid drops its mass.
template <typename Map>
std::vector<double> Splat(const Belief& belief, const PoseGrid& grid, const Map& map) {
  std::vector<double> out(grid.num_cells(), 0.0);
  const PoseGrid& from = belief.grid();
  const std::array<int, kNumAxes> counts = grid.counts();
  const bool theta_wraps = grid.theta_wraps();
  // The source's axis values, once per axis (each cell's canonical pose is made of them).
  const std::array<std::vector<double>, kNumAxes> axis_values = {
      from.AxisValues(Axis::kX), from.AxisValues(Axis::kY), from.AxisValues(Axis::kTheta)};
  const std::span<const double> probabilities = belief.probabilities();
  int s = -1;  // Index order: x fastest, then y, then θ.
  for (int sk = 0; sk < from.count(Axis::kTheta); ++sk) {
    const double theta = axis_values[2][sk];
    for (int sj = 0; sj < from.count(Axis::kY); ++sj) {
      const double y = axis_values[1][sj];
      for (int si = 0; si < from.count(Axis::kX); ++si) {
        ++s;
        const double p = probabilities[s];
        if (p <= 0.0) continue;
        const TablePose target = map(TablePose{axis_values[0][si], y, theta});
        std::array<std::array<int, 2>, kNumAxes> corner;
        std::array<std::array<double, 2>, kNumAxes> weight;
        if (!Bracket(grid.Coordinate(Axis::kX, target.x_m), counts[0], false, &corner[0],
                     &weight[0]) ||
            !Bracket(grid.Coordinate(Axis::kY, target.y_m), counts[1], false, &corner[1],
                     &weight[1]) ||
            !Bracket(grid.Coordinate(Axis::kTheta, target.theta_rad), counts[2], theta_wraps,
                     &corner[2], &weight[2])) {
          continue;
        }
        for (int ck = 0; ck < 2; ++ck) {
          for (int cj = 0; cj < 2; ++cj) {
            const int row = (corner[2][ck] * counts[1] + corner[1][cj]) * counts[0];
            for (int ci = 0; ci < 2; ++ci) {
              const double w = weight[0][ci] * weight[1][cj] * weight[2][ck];
              if (w == 0.0) continue;
              out[row + corner[0][ci]] += p * w;
            }
          }
        }
      }
    }
  }
  return out;
}

// A re-orientation about the vertical through `pivot` by the turn whose cosine and sine are
// `c` and `s`, `theta_rad` being the turned pose's (wrapped) θ: TransitionModel::Reorient's
// arithmetic.
TablePose TurnAbout(const TablePose& pose, const Eigen::Vector3d& pivot, double c, double s,
                    double theta_rad) {
  const double rx = pose.x_m - pivot.x();
  const double ry = pose.y_m - pivot.y();
  return {pivot.x() + c * rx - s * ry, pivot.y() + s * rx + c * ry, theta_rad};
}

// TransitionModel::Reorient for one WRT, parameterization and fraction, over many poses:
// what does not depend on the pose is computed once (the turn's trigonometry, the pivot at
// the parameterization), and the turned θ once per θ (Splat and CoveringGrid visit the cells
// of a θ slice in a row). The same poses as Reorient, bit for bit.
class ReorientMap {
 public:
  ReorientMap(ReorientPivot pivot, const TablePose& at, const Eigen::Vector3d& center_of_mass,
              double turn_rad)
      : pivot_kind_(pivot),
        center_of_mass_(center_of_mass),
        pivot_(at.ToIsometry() * center_of_mass),
        turn_rad_(turn_rad),
        c_(std::cos(turn_rad)),
        s_(std::sin(turn_rad)) {}

  TablePose operator()(const TablePose& pose) {
    if (!(pose.theta_rad == last_theta_rad_)) {
      last_theta_rad_ = pose.theta_rad;
      last_turned_rad_ = geometry::WrapAngle(pose.theta_rad + turn_rad_);
    }
    if (pivot_kind_ == ReorientPivot::kParameterization) {
      return TurnAbout(pose, pivot_, c_, s_, last_turned_rad_);
    }
    return TurnAbout(pose, pose.ToIsometry() * center_of_mass_, c_, s_, last_turned_rad_);
  }

 private:
  ReorientPivot pivot_kind_;
  Eigen::Vector3d center_of_mass_;
  Eigen::Vector3d pivot_;  // at the parameterization
  double turn_rad_, c_, s_;
  double last_theta_rad_ = std::numeric_limits<double>::quiet_NaN();
  double last_turned_rad_ = 0.0;
};

// A grid with the same counts covering `grid` and every target of the re-orientation modes
// (plus 3σ of each mode's spread).
PoseGrid CoveringGrid(const Belief& belief, std::vector<ReorientMap>& maps,
                      const std::vector<double>& sigmas_m, const TransitionModelConfig& config) {
  const PoseGrid& grid = belief.grid();
  const TablePose centre = grid.centre();
  std::array<double, kNumAxes> low = {-grid.half_span(Axis::kX), -grid.half_span(Axis::kY),
                                      -grid.half_span(Axis::kTheta)};
  std::array<double, kNumAxes> high = {grid.half_span(Axis::kX), grid.half_span(Axis::kY),
                                       grid.half_span(Axis::kTheta)};
  const std::vector<int> support = belief.Support(0.0);
  // Each cell's canonical pose from its axes' values (as PoseGrid::CanonicalPose makes it),
  // and the θ offset once per θ slice.
  const std::array<std::vector<double>, kNumAxes> axis_values = {
      grid.AxisValues(Axis::kX), grid.AxisValues(Axis::kY), grid.AxisValues(Axis::kTheta)};
  const int nx = grid.count(Axis::kX);
  const int ny = grid.count(Axis::kY);
  for (size_t m = 0; m < maps.size(); ++m) {
    const double margin[kNumAxes] = {
        config.truncate_sigmas * sigmas_m[m], config.truncate_sigmas * sigmas_m[m],
        config.truncate_sigmas * sigmas_m[m] / config.metres_per_radian};
    int slice = -1;
    double theta_offset = 0.0;
    for (int s : support) {
      const int k = s / (nx * ny);
      const TablePose source{axis_values[0][s % nx], axis_values[1][(s / nx) % ny],
                             axis_values[2][k]};
      const TablePose target = maps[m](source);
      if (k != slice) {
        slice = k;
        // θ unwrapped about the grid's centre: the source's offset plus the turn.
        theta_offset = geometry::WrapAngle(source.theta_rad - centre.theta_rad) +
                       geometry::WrapAngle(target.theta_rad - source.theta_rad);
      }
      const double offsets[kNumAxes] = {target.x_m - centre.x_m, target.y_m - centre.y_m,
                                        theta_offset};
      for (int a = 0; a < kNumAxes; ++a) {
        low[a] = std::min(low[a], offsets[a] - margin[a]);
        high[a] = std::max(high[a], offsets[a] + margin[a]);
      }
    }
  }
  TablePose new_centre{centre.x_m + 0.5 * (low[0] + high[0]), centre.y_m + 0.5 * (low[1] + high[1]),
                       centre.theta_rad + 0.5 * (low[2] + high[2])};
  std::array<double, kNumAxes> half = {0.5 * (high[0] - low[0]), 0.5 * (high[1] - low[1]),
                                       0.5 * (high[2] - low[2])};
  if (grid.theta_wraps() || half[2] >= kPi) {
    new_centre.theta_rad = centre.theta_rad;
    half[2] = kPi;
  }
  return PoseGrid(new_centre, grid.counts(), half);
}

// The contacts' unit pushes −n_i at l_i: their sum and their moment about the world's
// vertical axis through the origin, Σ (l_i × f_i)_z, from which the torque about any point c
// is Σ ((l_i − c) × f_i)_z = moment − (c × F)_z.
struct NetPush {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  double moment_z = 0.0;
  int contacts = 0;
};

// Whether the hand touched the object: a tactile reading, or a stop the wrist felt (whose
// push has no known direction: its bumped component only spreads, by σb).
bool Touched(const Observation& observation) {
  return observation.num_contacts() > 0 || observation.felt();
}

NetPush SumPushes(const Observation& observation) {
  NetPush push;
  for (const MotionObservation& motion : observation.motions) {
    for (const ContactReading& reading : motion.contacts) {
      const double norm = reading.normal_world.norm();
      if (!(norm > 0.0) || !std::isfinite(norm)) continue;
      const Eigen::Vector3d f = -reading.normal_world / norm;
      push.force += f;
      push.moment_z += reading.location_world.cross(f).z();
      ++push.contacts;
    }
  }
  return push;
}

// The bump of `pose`, whose θ has cosine c and sine s.
TablePose ApplyBump(const TablePose& pose, double c, double s, const NetPush& push,
                    const Eigen::Vector3d& com_in_object, const TransitionModelConfig& config) {
  if (push.contacts == 0) return pose;
  const double com_x = pose.x_m + c * com_in_object.x() - s * com_in_object.y();
  const double com_y = pose.y_m + s * com_in_object.x() + c * com_in_object.y();
  const double torque_z = push.moment_z - (com_x * push.force.y() - com_y * push.force.x());
  const double turn = config.bump_rad_per_unit_torque * torque_z;
  const double ct = std::cos(turn);
  const double st = std::sin(turn);
  // Turn about the centre of mass's vertical, then translate along the horizontal force.
  const double rx = pose.x_m - com_x;
  const double ry = pose.y_m - com_y;
  return {com_x + ct * rx - st * ry + config.bump_m_per_unit_force * push.force.x(),
          com_y + st * rx + ct * ry + config.bump_m_per_unit_force * push.force.y(),
          geometry::WrapAngle(pose.theta_rad + turn)};
}

TablePose ApplyBump(const TablePose& pose, const NetPush& push,
                    const Eigen::Vector3d& com_in_object, const TransitionModelConfig& config) {
  return ApplyBump(pose, std::cos(pose.theta_rad), std::sin(pose.theta_rad), push, com_in_object,
                   config);
}

// Adds `mass` at `pose` to `out`, shared trilinearly between the cells of `grid` around it;
// false (nothing added) when the pose is off the grid.
bool AddTrilinear(const PoseGrid& grid, const TablePose& pose, double mass,
                  std::vector<double>* out) {
  const std::array<int, kNumAxes> counts = grid.counts();
  std::array<std::array<int, 2>, kNumAxes> corner;
  std::array<std::array<double, 2>, kNumAxes> weight;
  if (!Bracket(grid.Coordinate(Axis::kX, pose.x_m), counts[0], false, &corner[0], &weight[0]) ||
      !Bracket(grid.Coordinate(Axis::kY, pose.y_m), counts[1], false, &corner[1], &weight[1]) ||
      !Bracket(grid.Coordinate(Axis::kTheta, pose.theta_rad), counts[2], grid.theta_wraps(),
               &corner[2], &weight[2])) {
    return false;
  }
  for (int ck = 0; ck < 2; ++ck) {
    for (int cj = 0; cj < 2; ++cj) {
      const int row = (corner[2][ck] * counts[1] + corner[1][cj]) * counts[0];
      for (int ci = 0; ci < 2; ++ci) {
        const double w = weight[0][ci] * weight[1][cj] * weight[2][ck];
        if (w != 0.0) (*out)[row + corner[0][ci]] += mass * w;
      }
    }
  }
  return true;
}

// Φ⁻¹(u), the standard normal quantile, by bisection on erfc (a few values, once).
double NormalQuantile(double u) {
  double low = -10.0, high = 10.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (low + high);
    (0.5 * std::erfc(-mid * 0.70710678118654752440) < u ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

// The (friction, c) samples: log-normal about their nominal values, the two quantiles of each
// sample stratified on one axis and spread by the golden ratio on the other, so that a few
// samples cover both distributions without a generator.
std::vector<std::pair<double, double>> PushParameters(double friction, double c_m,
                                                      const TransitionModelConfig& config) {
  std::vector<std::pair<double, double>> samples;
  const int n = config.push_samples;
  for (int k = 0; k < n; ++k) {
    const double u_friction = (k + 0.5) / n;
    const double golden = (k + 0.5) * 0.61803398874989484820;
    const double u_pressure = golden - std::floor(golden);
    const double z_friction = n == 1 ? 0.0 : NormalQuantile(u_friction);
    const double z_pressure = n == 1 ? 0.0 : NormalQuantile(u_pressure);
    samples.emplace_back(friction * std::exp(config.push_friction_log_sigma * z_friction),
                         c_m * std::exp(config.push_pressure_log_sigma * z_pressure));
  }
  return samples;
}

// c = m_max / f_max of a uniform pressure over the object's footprint (the convex hull of the
// mesh's vertices within 3 mm of its lowest point): the mean distance of the footprint's area
// from the centre of mass's vertical (Goyal et al.'s limit surface, as Lynch et al. fit it with
// an ellipsoid). Falls back on 0.6 of the horizontal radius when the footprint is degenerate.
double FootprintLimitSurfaceC(const model::ObjectModel& object) {
  const std::vector<Eigen::Vector3d>& vertices = object.mesh.vertices;
  double radius = 0.0;
  for (const Eigen::Vector3d& v : vertices) radius = std::max(radius, v.head<2>().norm());
  if (vertices.empty()) return 0.05;
  const double min_z = object.mesh.min_corner().z();
  std::vector<Eigen::Vector2d> points;
  for (const Eigen::Vector3d& v : vertices) {
    if (v.z() <= min_z + 0.003) points.push_back(v.head<2>());
  }
  // Andrew's monotone chain.
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (size_t i = points.size(), t = k + 1; i-- > 1;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], points[i - 1]) <= 0) --k;
    hull[k++] = points[i - 1];
  }
  hull.resize(k > 0 ? k - 1 : 0);
  const double fallback = std::max(0.005, 0.6 * radius);
  if (hull.size() < 3) return fallback;
  Eigen::Vector2d low = hull[0], high = hull[0];
  for (const Eigen::Vector2d& h : hull) {
    low = low.cwiseMin(h);
    high = high.cwiseMax(h);
  }
  // The hull's area sampled on a 100 × 100 raster.
  const Eigen::Vector2d com = object.center_of_mass.head<2>();
  const Eigen::Vector2d step = (high - low) / 100.0;
  double sum = 0.0;
  int inside = 0;
  for (int i = 0; i < 100; ++i) {
    for (int j = 0; j < 100; ++j) {
      const Eigen::Vector2d p = low + Eigen::Vector2d((i + 0.5) * step.x(), (j + 0.5) * step.y());
      bool in = true;
      for (size_t h = 0; h < hull.size() && in; ++h) {
        in = cross(hull[h], hull[(h + 1) % hull.size()], p) >= 0.0;
      }
      if (!in) continue;
      sum += (p - com).norm();
      ++inside;
    }
  }
  return inside < 10 ? fallback : std::max(0.005, sum / inside);
}

// How far the hand's farthest point (about `kReach` from the palm) travels between two
// configurations, metres.
double Travel(const model::HandConfiguration& a, const model::HandConfiguration& b) {
  constexpr double kReach = 0.2;
  double flex = std::abs(a.spread_rad - b.spread_rad);
  for (int f = 0; f < model::kNumFingers; ++f) {
    flex = std::max(flex, std::abs(a.flex_rad[f] - b.flex_rad[f]));
  }
  const Eigen::AngleAxisd turn(a.hand_in_world.linear().transpose() * b.hand_in_world.linear());
  return (a.hand_in_world.translation() - b.hand_in_world.translation()).norm() +
         kReach * (std::abs(turn.angle()) + flex);
}

model::HandConfiguration Interpolate(const model::HandConfiguration& a,
                                     const model::HandConfiguration& b, double t) {
  model::HandConfiguration c = a;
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

// The part of one motion's recorded path that may push: the swept path's samples within
// `slack_m` of travel before its guard fired, then its path after contact. Empty when the
// guard never fired.
std::vector<model::HandConfiguration> PushWindow(const MotionObservation& motion, double slack_m) {
  if (motion.path_after_contact.empty()) return {};
  std::vector<model::HandConfiguration> before;
  const model::HandConfiguration& fired = motion.path_after_contact.front();
  // The swept path ends at the stop, which path_after_contact holds.
  const int last = static_cast<int>(motion.swept_path.size()) - 2;
  for (int i = last; i >= 0; --i) {
    if (Travel(motion.swept_path[i], fired) > slack_m) {
      // The configuration at exactly `slack_m` before the guard fired.
      const model::HandConfiguration& next = before.empty() ? fired : before.back();
      const double span = Travel(motion.swept_path[i], next);
      const double done = before.empty() ? 0.0 : Travel(next, fired);
      const double t = span > 0.0 ? std::clamp((slack_m - done) / span, 0.0, 1.0) : 0.0;
      before.push_back(Interpolate(next, motion.swept_path[i], t));
      break;
    }
    before.push_back(motion.swept_path[i]);
  }
  std::vector<model::HandConfiguration> window(before.rbegin(), before.rend());
  window.insert(window.end(), motion.path_after_contact.begin(), motion.path_after_contact.end());
  return window;
}

}  // namespace

bool TransitionModelConfig::IsValid(std::string* error) const {
  const auto probability = [error](double value, const char* name) {
    return Require(value >= 0.0 && value <= 1.0, name, "in [0, 1]", value, error);
  };
  const auto finite = [error](double value, const char* name) {
    return Require(std::isfinite(value), name, "finite", value, error);
  };
  return probability(p_bump, "p_bump") && CheckNonNegative(sigma_stay_m, "sigma_stay_m", error) &&
         CheckNonNegative(sigma_bump_m, "sigma_bump_m", error) &&
         CheckPositive(metres_per_radian, "metres_per_radian", error) &&
         finite(bump_m_per_unit_force, "bump_m_per_unit_force") &&
         finite(bump_rad_per_unit_torque, "bump_rad_per_unit_torque") &&
         CheckPositive(truncate_sigmas, "truncate_sigmas", error) &&
         probability(reorient_failed_weight, "reorient_failed_weight") &&
         probability(reorient_exact_weight, "reorient_exact_weight") &&
         probability(reorient_partial_weight, "reorient_partial_weight") &&
         Require(reorient_failed_weight + reorient_exact_weight + reorient_partial_weight > 0.0,
                 "reorient_failed_weight + reorient_exact_weight + reorient_partial_weight", "> 0",
                 reorient_failed_weight + reorient_exact_weight + reorient_partial_weight, error) &&
         finite(reorient_partial_fraction, "reorient_partial_fraction") &&
         CheckNonNegative(sigma_reorient_failed_m, "sigma_reorient_failed_m", error) &&
         CheckNonNegative(sigma_reorient_exact_m, "sigma_reorient_exact_m", error) &&
         CheckNonNegative(sigma_reorient_partial_m, "sigma_reorient_partial_m", error) &&
         Require(push_samples >= 1 && push_samples <= 64, "push_samples", "in 1..64", push_samples,
                 error) &&
         CheckNonNegative(push_friction_log_sigma, "push_friction_log_sigma", error) &&
         CheckNonNegative(push_pressure_log_sigma, "push_pressure_log_sigma", error) &&
         CheckNonNegative(push_min_depth_m, "push_min_depth_m", error) &&
         CheckNonNegative(push_slack_m, "push_slack_m", error) &&
         CheckPositive(push_step_m, "push_step_m", error) &&
         Require(push_max_cells >= 1, "push_max_cells", ">= 1", push_max_cells, error) &&
         CheckNonNegative(sigma_push_m, "sigma_push_m", error) &&
         CheckNonNegative(sigma_unexplained_m, "sigma_unexplained_m", error);
}

TransitionModel::TransitionModel(const model::ObjectModel& object, TransitionModelConfig config)
    : TransitionModel(object, config, nullptr, nullptr) {}

TransitionModel::TransitionModel(const model::ObjectModel& object, TransitionModelConfig config,
                                 const model::HandModel* hand,
                                 const geometry::SignedDistanceField* sdf)
    : center_of_mass_(object.center_of_mass),
      config_(config),
      hand_(hand),
      sdf_(sdf),
      friction_(object.friction) {
  ThrowIfInvalid(config_, "TransitionModelConfig");
  if (!center_of_mass_.allFinite()) {
    TACTEX_THROW("TransitionModel: object '" << object.name << "' has a non-finite centre of mass");
  }
  if (config_.contact_motion == ContactMotion::kPush && (hand_ == nullptr || sdf_ == nullptr)) {
    TACTEX_THROW("TransitionModel: contact_motion push needs the hand and the object's SDF");
  }
  box_low_ = object.mesh.min_corner();
  box_high_ = object.mesh.max_corner();
  for (const Eigen::Vector3d& v : object.mesh.vertices) {
    bound_radius_m_ = std::max(bound_radius_m_, v.head<2>().norm());
    height_m_ = std::max(height_m_, v.z());
  }
  limit_surface_c_m_ = FootprintLimitSurfaceC(object);
  push_parameters_ = PushParameters(friction_, limit_surface_c_m_, config_);
}

struct TransitionModel::PushPath {
  // points[k][i]: hand surface sample i in the world at step k.
  std::vector<std::vector<Eigen::Vector3d>> points;
  // spheres[k][l]: centre (xyz) and radius (w) bounding link l's samples at step k.
  std::vector<std::vector<Eigen::Vector4d>> spheres;
  // The first step of each phase (the arm's window, the fingers' closing): a penetration
  // there came before the window, not from it.
  std::vector<bool> phase_start;
  std::vector<std::vector<int>> link_samples;
  bool empty() const { return points.empty(); }
};

TransitionModel::PushPath TransitionModel::MakePushPath(const Observation& observation) const {
  PushPath path;
  // The configurations of each phase, already cut into steps of at most push_step_m.
  std::vector<std::vector<model::HandConfiguration>> phases;
  const auto stepped = [this](const std::vector<model::HandConfiguration>& window) {
    std::vector<model::HandConfiguration> steps;
    for (size_t i = 0; i < window.size(); ++i) {
      if (i == 0) {
        steps.push_back(window[0]);
        continue;
      }
      const int n = std::max(
          1, static_cast<int>(std::ceil(Travel(window[i - 1], window[i]) / config_.push_step_m)));
      for (int j = 1; j <= n; ++j) {
        steps.push_back(Interpolate(window[i - 1], window[i], static_cast<double>(j) / n));
      }
    }
    return steps;
  };
  const MotionObservation& arm = observation.motions[static_cast<int>(Motion::kArm)];
  std::vector<model::HandConfiguration> arm_window = PushWindow(arm, config_.push_slack_m);
  if (!arm_window.empty()) phases.push_back(stepped(arm_window));
  // The fingers close together: each follows its own window at the same fraction of it.
  std::array<std::vector<model::HandConfiguration>, model::kNumFingers> finger_windows;
  std::array<std::vector<double>, model::kNumFingers> finger_travel;
  double longest = 0.0;
  for (int f = 0; f < model::kNumFingers; ++f) {
    finger_windows[f] = PushWindow(observation.motions[f + 1], config_.push_slack_m);
    finger_travel[f] = {0.0};
    for (size_t i = 1; i < finger_windows[f].size(); ++i) {
      finger_travel[f].push_back(finger_travel[f].back() +
                                 Travel(finger_windows[f][i - 1], finger_windows[f][i]));
    }
    if (!finger_windows[f].empty()) longest = std::max(longest, finger_travel[f].back());
  }
  if (longest > 0.0) {
    model::HandConfiguration base = arm.stop;
    for (int f = 0; f < model::kNumFingers; ++f) {
      base.flex_rad[f] = observation.motions[f + 1].stop.flex_rad[f];
    }
    const int n = std::max(1, static_cast<int>(std::ceil(longest / config_.push_step_m)));
    std::vector<model::HandConfiguration> closing;
    for (int j = 0; j <= n; ++j) {
      model::HandConfiguration c = base;
      const double u = static_cast<double>(j) / n;
      for (int f = 0; f < model::kNumFingers; ++f) {
        const std::vector<double>& travel = finger_travel[f];
        if (finger_windows[f].empty()) continue;
        const double at = u * travel.back();
        size_t i = 1;
        while (i + 1 < travel.size() && travel[i] < at) ++i;
        if (travel.size() == 1) {
          c.flex_rad[f] = finger_windows[f][0].flex_rad[f];
          continue;
        }
        const double span = travel[i] - travel[i - 1];
        const double t = span > 0.0 ? std::clamp((at - travel[i - 1]) / span, 0.0, 1.0) : 1.0;
        c.flex_rad[f] =
            (1.0 - t) * finger_windows[f][i - 1].flex_rad[f] + t * finger_windows[f][i].flex_rad[f];
      }
      closing.push_back(c);
    }
    phases.push_back(std::move(closing));
  }
  if (phases.empty()) return path;

  const int num_links = static_cast<int>(hand_->links().size());
  path.link_samples.resize(num_links);
  const std::vector<model::SurfaceSample>& samples = hand_->surface_samples();
  for (size_t i = 0; i < samples.size(); ++i) {
    path.link_samples[samples[i].link].push_back(static_cast<int>(i));
  }
  for (const std::vector<model::HandConfiguration>& phase : phases) {
    for (size_t k = 0; k < phase.size(); ++k) {
      const std::vector<Eigen::Isometry3d> links = hand_->LinkPoses(phase[k]);
      std::vector<Eigen::Vector3d> points(samples.size());
      for (size_t i = 0; i < samples.size(); ++i) {
        points[i] = links[samples[i].link] * samples[i].point_in_link;
      }
      std::vector<Eigen::Vector4d> spheres(num_links, Eigen::Vector4d(0, 0, 0, -1));
      for (int l = 0; l < num_links; ++l) {
        if (path.link_samples[l].empty()) continue;
        Eigen::Vector3d low = points[path.link_samples[l][0]], high = low;
        for (int i : path.link_samples[l]) {
          low = low.cwiseMin(points[i]);
          high = high.cwiseMax(points[i]);
        }
        const Eigen::Vector3d centre = 0.5 * (low + high);
        double radius = 0.0;
        for (int i : path.link_samples[l]) radius = std::max(radius, (points[i] - centre).norm());
        spheres[l] << centre, radius;
      }
      path.points.push_back(std::move(points));
      path.spheres.push_back(std::move(spheres));
      path.phase_start.push_back(k == 0);
    }
  }
  return path;
}

namespace {

// The deepest hand sample inside the object at `pose` at one step of a push path.
struct Deepest {
  double depth_m = 0.0;  // > 0 inside
  int sample = -1;
};

}  // namespace

PushOutcome TransitionModel::PushAlong(const TablePose& start, const PushPath& path,
                                       bool integrate) const {
  const double bound = bound_radius_m_;
  const auto deepest = [&](const TablePose& pose, int k) {
    Deepest best;
    const double c = std::cos(pose.theta_rad), s = std::sin(pose.theta_rad);
    const std::vector<Eigen::Vector4d>& spheres = path.spheres[k];
    const std::vector<Eigen::Vector3d>& points = path.points[k];
    for (size_t l = 0; l < spheres.size(); ++l) {
      const Eigen::Vector4d& sphere = spheres[l];
      if (sphere.w() < 0.0) continue;
      const double dx = sphere.x() - pose.x_m, dy = sphere.y() - pose.y_m;
      const double reach = bound + sphere.w();
      if (dx * dx + dy * dy > reach * reach || sphere.z() - sphere.w() > height_m_ ||
          sphere.z() + sphere.w() < 0.0) {
        continue;
      }
      for (int i : path.link_samples[l]) {
        const Eigen::Vector3d& p = points[i];
        const double px = p.x() - pose.x_m, py = p.y() - pose.y_m;
        const Eigen::Vector3d local(c * px + s * py, -s * px + c * py, p.z());
        // Outside the mesh's box the distance is positive: no field lookup.
        if ((local.array() < box_low_.array()).any() || (local.array() > box_high_.array()).any()) {
          continue;
        }
        const double d = -sdf_->Distance(local);
        if (d > best.depth_m) best = {d, i};
      }
    }
    return best;
  };
  PushOutcome outcome;
  const int last = static_cast<int>(path.points.size()) - 1;
  if (deepest(start, last).depth_m <= config_.push_min_depth_m) return outcome;
  // The first step at which the hand meets the object at `start` (none when it already does
  // at the window's start: that contact came before the window).
  if (deepest(start, 0).depth_m > 0.0) return outcome;
  int first = -1;
  for (int k = 1; k <= last; ++k) {
    if (deepest(start, k).depth_m > 0.0) {
      first = k;
      break;
    }
  }
  if (first < 0 || path.phase_start[first]) return outcome;
  if (!integrate) {
    outcome.pushed = true;
    return outcome;
  }

  const Eigen::Vector3d& com_in_object = center_of_mass_;
  for (const auto& [friction, c_m] : push_parameters_) {
    TablePose pose = start;
    bool failed = false;
    for (int k = first; k <= last && !failed; ++k) {
      // A few resolutions per step: turning can bring another sample in.
      for (int iteration = 0; iteration < 4; ++iteration) {
        const Deepest hit = deepest(pose, k);
        if (hit.depth_m <= 1e-5) break;
        const double cs = std::cos(pose.theta_rad), sn = std::sin(pose.theta_rad);
        const Eigen::Vector3d& p = path.points[k][hit.sample];
        const double px = p.x() - pose.x_m, py = p.y() - pose.y_m;
        Eigen::Vector3d gradient;
        sdf_->DistanceAndGradient(Eigen::Vector3d(cs * px + sn * py, -sn * px + cs * py, p.z()),
                                  &gradient);
        // The inward normal in the world's horizontal plane.
        Eigen::Vector2d inward(-(cs * gradient.x() - sn * gradient.y()),
                               -(sn * gradient.x() + cs * gradient.y()));
        const double horizontal = inward.norm();
        // A contact on a top face presses the object into the table: no planar push.
        if (!(horizontal > 0.3 * gradient.norm()) || !(horizontal > 0.0)) break;
        inward /= horizontal;
        Eigen::Vector2d pusher = Eigen::Vector2d::Zero();
        if (!path.phase_start[k]) pusher = (p - path.points[k - 1][hit.sample]).head<2>();
        if (!(pusher.dot(inward) > 0.0)) pusher = inward * hit.depth_m;
        // The lever from the centre of mass to the contact.
        const Eigen::Vector2d com(pose.x_m + cs * com_in_object.x() - sn * com_in_object.y(),
                                  pose.y_m + sn * com_in_object.x() + cs * com_in_object.y());
        const Eigen::Vector2d r = p.head<2>() - com;
        const double c2 = c_m * c_m;
        // Sticking: the contact moves with the pusher (Lynch et al. 1992).
        const double denominator = c2 + r.squaredNorm();
        Eigen::Vector2d force((c2 + r.x() * r.x()) * pusher.x() + r.x() * r.y() * pusher.y(),
                              r.x() * r.y() * pusher.x() + (c2 + r.y() * r.y()) * pusher.y());
        force /= denominator;
        // Outside the friction cone: the force lies on its edge, and the contact slides.
        const Eigen::Vector2d tangent(-inward.y(), inward.x());
        const double normal_part = force.dot(inward);
        const double tangent_part = force.dot(tangent);
        if (!(normal_part > 0.0) || std::abs(tangent_part) > friction * normal_part) {
          const double side = tangent_part != 0.0 ? std::copysign(1.0, tangent_part)
                                                  : std::copysign(1.0, pusher.dot(tangent));
          force = inward + side * friction * tangent;
        }
        // The twist the force gives on the ellipsoidal limit surface, scaled so that the
        // contact point leaves the hand sample by its depth along the normal.
        const double omega_per = (r.x() * force.y() - r.y() * force.x()) / c2;
        const Eigen::Vector2d contact_velocity(force.x() - omega_per * r.y(),
                                               force.y() + omega_per * r.x());
        const double along = contact_velocity.dot(inward);
        if (!(along > 1e-12)) {
          failed = true;
          break;
        }
        const double scale = (hit.depth_m + 1e-4) / along;
        const double turn = omega_per * scale;
        const Eigen::Vector2d shift = force * scale;
        if (!(shift.norm() < 0.02) || !(std::abs(turn) < 0.3)) {
          failed = true;
          break;
        }
        const double ct = std::cos(turn), st = std::sin(turn);
        const Eigen::Vector2d arm(pose.x_m - com.x(), pose.y_m - com.y());
        pose = {com.x() + shift.x() + ct * arm.x() - st * arm.y(),
                com.y() + shift.y() + st * arm.x() + ct * arm.y(),
                geometry::WrapAngle(pose.theta_rad + turn)};
      }
    }
    if (failed) return PushOutcome{};
    outcome.poses.push_back(pose);
  }
  outcome.pushed = true;
  return outcome;
}

PushOutcome TransitionModel::Push(const TablePose& pose, const Observation& observation) const {
  if (hand_ == nullptr || sdf_ == nullptr) {
    TACTEX_THROW("TransitionModel::Push needs the hand and the object's SDF");
  }
  const PushPath path = MakePushPath(observation);
  if (path.empty()) return {};
  return PushAlong(pose, path, /*integrate=*/true);
}

Belief TransitionModel::Spread(const Belief& belief, double sigma_m) const {
  std::vector<double> values(belief.probabilities().begin(), belief.probabilities().end());
  values = Convolve(std::move(values), belief.grid(), sigma_m, config_);
  return Belief(belief.grid(), std::move(values));
}

TablePose TransitionModel::Bump(const TablePose& pose, const Observation& observation) const {
  return ApplyBump(pose, SumPushes(observation), center_of_mass_, config_);
}

TablePose TransitionModel::Reorient(const TablePose& pose, const model::Wrt& wrt,
                                    const TablePose& at, double fraction) const {
  const TablePose& pivot_pose =
      config_.reorient_pivot == ReorientPivot::kParameterization ? at : pose;
  const double turn = fraction * wrt.reorient_rad;
  return TurnAbout(pose, pivot_pose.ToIsometry() * center_of_mass_, std::cos(turn), std::sin(turn),
                   geometry::WrapAngle(pose.theta_rad + turn));
}

void TransitionModel::Reach(const Belief& belief, const model::Wrt& wrt,
                            const Observation& observation, belief::PoseBox* box) const {
  if (!observation.feasible || !Touched(observation) || wrt.kind == model::WrtKind::kReorient) {
    return;
  }
  const double k = config_.truncate_sigmas;
  const auto margin = [&](double sigma_m) {
    return std::array<double, kNumAxes>{k * sigma_m, k * sigma_m,
                                        k * sigma_m / config_.metres_per_radian};
  };
  belief::PoseBox reach = *box;
  if (config_.p_bump < 1.0) reach.Widen(margin(config_.sigma_stay_m));
  if (config_.p_bump > 0.0) {
    // Where the bump sends each cell with mass, widened by its spread.
    const PoseGrid& grid = belief.grid();
    const NetPush push = SumPushes(observation);
    std::optional<belief::PoseBox> bumped;
    for (int s : belief.Support(0.0)) {
      const TablePose target = ApplyBump(grid.CanonicalPose(s), push, center_of_mass_, config_);
      if (!bumped) {
        bumped = belief::PoseBox{.origin = box->origin};
        const double middle = 0.5 * (box->low[2] + box->high[2]);
        const double theta =
            middle + geometry::WrapAngle(target.theta_rad - box->origin.theta_rad - middle);
        bumped->low =
            bumped->high = {target.x_m - box->origin.x_m, target.y_m - box->origin.y_m, theta};
      }
      bumped->Include(target);
    }
    bumped->Widen(margin(config_.sigma_bump_m));
    for (int a = 0; a < kNumAxes; ++a) {
      reach.low[a] = std::min(reach.low[a], bumped->low[a]);
      reach.high[a] = std::max(reach.high[a], bumped->high[a]);
    }
  }
  *box = reach;
}

TransitionResult TransitionModel::Apply(const Belief& belief, const model::Wrt& wrt,
                                        const TablePose& at, const Observation& observation) const {
  if (!observation.feasible || !Touched(observation) || wrt.kind == model::WrtKind::kReorient ||
      config_.contact_motion != ContactMotion::kPush) {
    return ApplyMixture(belief, wrt, at, observation);
  }
  const PushPath path = MakePushPath(observation);
  if (path.empty()) return ApplyMixture(belief, wrt, at, observation);
  // Cells the recorded path pushes, and where; the rest keeps the mixture.
  const PoseGrid& grid = belief.grid();
  std::vector<double> rest(belief.probabilities().begin(), belief.probabilities().end());
  std::vector<double> pushed(grid.num_cells(), 0.0);
  double pushed_mass = 0.0, pushed_kept = 0.0;
  int pushed_cells = 0;
  // The cells the path pushes; the push_max_cells of them with the most mass are integrated,
  // the rest keep the mixture (the cost stays bounded on a wide belief).
  std::vector<int> qualified;
  for (int s : belief.Support(0.0)) {
    if (PushAlong(grid.CanonicalPose(s), path, /*integrate=*/false).pushed) qualified.push_back(s);
  }
  if (static_cast<int>(qualified.size()) > config_.push_max_cells) {
    std::stable_sort(qualified.begin(), qualified.end(),
                     [&](int a, int b) { return rest[a] > rest[b]; });
    qualified.resize(config_.push_max_cells);
  }
  for (int s : qualified) {
    const PushOutcome outcome = PushAlong(grid.CanonicalPose(s), path, /*integrate=*/true);
    if (!outcome.pushed) continue;
    const double p = rest[s];
    rest[s] = 0.0;
    pushed_mass += p;
    ++pushed_cells;
    const double share = p / static_cast<double>(outcome.poses.size());
    for (const TablePose& pose : outcome.poses) {
      if (AddTrilinear(grid, pose, share, &pushed)) pushed_kept += share;
    }
  }
  if (pushed_cells == 0) return ApplyMixture(belief, wrt, at, observation);
  pushed = Convolve(std::move(pushed), grid, config_.sigma_push_m, config_);
  std::vector<double> total = std::move(pushed);
  const double rest_mass = 1.0 - pushed_mass;
  double rest_kept = 0.0;
  if (rest_mass > 1e-15) {
    const TransitionResult mixture = ApplyMixture(Belief(grid, rest), wrt, at, observation);
    rest_kept = rest_mass * (1.0 - mixture.dropped_mass);
    const std::span<const double> moved = mixture.belief.probabilities();
    for (size_t s = 0; s < total.size(); ++s) total[s] += rest_kept * moved[s];
  }
  const double kept = std::accumulate(total.begin(), total.end(), 0.0);
  if (!(kept > 0.0)) {
    TACTEX_THROW("TransitionModel: WRT '" << wrt.name << "' pushes all of the belief's mass off "
                                          << grid.ToString());
  }
  TransitionResult result{Belief(grid, std::move(total)), true, false, std::max(0.0, 1.0 - kept)};
  result.pushed_mass = pushed_mass;
  result.pushed_cells = pushed_cells;
  return result;
}

TransitionResult TransitionModel::ApplyMixture(const Belief& belief, const model::Wrt& wrt,
                                               const TablePose& at,
                                               const Observation& observation) const {
  if (!observation.feasible || !Touched(observation)) {
    return {belief, false, false, 0.0};
  }
  // The mixture's components: weight, spread, and the fraction of the re-orientation turn
  // (or, for goal and information WRTs, whether it is the bumped one).
  struct Component {
    double weight;
    double sigma_m;
    double turn_fraction;  // re-orientation: 0 for "failed"
    bool bumped;           // goal and information WRTs whose bump(s) moves s
  };
  const bool reorient = wrt.kind == model::WrtKind::kReorient;
  std::vector<Component> components;
  if (reorient) {
    components = {{config_.reorient_failed_weight, config_.sigma_reorient_failed_m, 0.0, false},
                  {config_.reorient_exact_weight, config_.sigma_reorient_exact_m, 1.0, false},
                  {config_.reorient_partial_weight, config_.sigma_reorient_partial_m,
                   config_.reorient_partial_fraction, false}};
  } else {
    components = {
        {1.0 - config_.p_bump, config_.sigma_stay_m, 0.0, false},
        // With both gains 0, bump(s) = s: the bumped component is the stayed
        // one's belief, spread wider, and needs no splat.
        {config_.p_bump, config_.sigma_bump_m, 0.0,
         config_.bump_m_per_unit_force != 0.0 || config_.bump_rad_per_unit_torque != 0.0}};
  }
  std::erase_if(components, [](const Component& c) { return c.weight <= 0.0; });

  Belief source = belief;
  bool grid_changed = false;
  if (reorient && config_.reorient_widens_grid) {
    std::vector<ReorientMap> maps;
    std::vector<double> sigmas;
    for (const Component& component : components) {
      if (component.turn_fraction == 0.0) continue;
      maps.emplace_back(config_.reorient_pivot, at, center_of_mass_,
                        component.turn_fraction * wrt.reorient_rad);
      sigmas.push_back(component.sigma_m);
    }
    const PoseGrid covering = CoveringGrid(belief, maps, sigmas, config_);
    if (!(covering == belief.grid())) {
      source = belief.Resample(covering);
      grid_changed = true;
    }
  }

  const PoseGrid& grid = source.grid();
  const NetPush push = SumPushes(observation);
  std::vector<double> total(grid.num_cells(), 0.0);
  double weight_sum = 0.0;
  for (const Component& component : components) weight_sum += component.weight;
  for (const Component& component : components) {
    std::vector<double> moved;
    if (component.bumped) {
      // Splat visits the cells of one θ slice in a row: their θ's trigonometry once.
      double slice_theta = std::numeric_limits<double>::quiet_NaN();
      double slice_cos = 1.0, slice_sin = 0.0;
      moved = Splat(source, grid, [&](const TablePose& pose) {
        if (pose.theta_rad != slice_theta) {
          slice_theta = pose.theta_rad;
          slice_cos = std::cos(slice_theta);
          slice_sin = std::sin(slice_theta);
        }
        return ApplyBump(pose, slice_cos, slice_sin, push, center_of_mass_, config_);
      });
    } else if (component.turn_fraction != 0.0) {
      ReorientMap map(config_.reorient_pivot, at, center_of_mass_,
                      component.turn_fraction * wrt.reorient_rad);
      moved = Splat(source, grid, [&map](const TablePose& pose) { return map(pose); });
    } else {
      moved.assign(source.probabilities().begin(), source.probabilities().end());
    }
    moved = Convolve(std::move(moved), grid, component.sigma_m, config_);
    const double w = component.weight / weight_sum;
    for (size_t s = 0; s < total.size(); ++s) total[s] += w * moved[s];
  }
  const double kept = std::accumulate(total.begin(), total.end(), 0.0);
  TACTEX_CHECK(std::isfinite(kept));
  // Only when every component pushes all the mass off the grid (the grid was not widened).
  if (!(kept > 0.0)) {
    TACTEX_THROW("TransitionModel: WRT '" << wrt.name << "' moves all of the belief's mass off "
                                          << grid.ToString()
                                          << "; set reorient_widens_grid or a failed weight > 0");
  }
  return {Belief(grid, std::move(total)), true, grid_changed, std::max(0.0, 1.0 - kept)};
}

}  // namespace tactex::estimation
