#include "tactex/estimation/transition_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <optional>
#include <span>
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
    for (int high = 0; high < num_high; ++high) {
      for (int low = 0; low < stride; ++low) {
        const int line = high * stride * n + low;
        double* const line_out = out.data() + line;
        for (int c = 0; c < n; ++c) {
          const double v = values[line + c * stride];
          if (v == 0.0) continue;
          for (int t = first_target[c]; t < first_target[c + 1]; ++t) {
            line_out[targets[t].first] += v * targets[t].second;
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

// A grid with the same counts covering `grid` and every target of the re-orientation modes
// (plus 3σ of each mode's spread).
PoseGrid CoveringGrid(const Belief& belief,
                      const std::vector<std::function<TablePose(const TablePose&)>>& maps,
                      const std::vector<double>& sigmas_m, const TransitionModelConfig& config) {
  const PoseGrid& grid = belief.grid();
  const TablePose centre = grid.centre();
  std::array<double, kNumAxes> low = {-grid.half_span(Axis::kX), -grid.half_span(Axis::kY),
                                      -grid.half_span(Axis::kTheta)};
  std::array<double, kNumAxes> high = {grid.half_span(Axis::kX), grid.half_span(Axis::kY),
                                       grid.half_span(Axis::kTheta)};
  const std::vector<int> support = belief.Support(0.0);
  for (size_t m = 0; m < maps.size(); ++m) {
    const double margin[kNumAxes] = {
        config.truncate_sigmas * sigmas_m[m], config.truncate_sigmas * sigmas_m[m],
        config.truncate_sigmas * sigmas_m[m] / config.metres_per_radian};
    for (int s : support) {
      const TablePose source = grid.CanonicalPose(s);
      const TablePose target = maps[m](source);
      // θ unwrapped about the grid's centre: the source's offset plus the turn.
      const double offsets[kNumAxes] = {
          target.x_m - centre.x_m, target.y_m - centre.y_m,
          geometry::WrapAngle(source.theta_rad - centre.theta_rad) +
              geometry::WrapAngle(target.theta_rad - source.theta_rad)};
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
         CheckNonNegative(sigma_reorient_partial_m, "sigma_reorient_partial_m", error);
}

TransitionModel::TransitionModel(const model::ObjectModel& object, TransitionModelConfig config)
    : center_of_mass_(object.center_of_mass), config_(config) {
  ThrowIfInvalid(config_, "TransitionModelConfig");
  if (!center_of_mass_.allFinite()) {
    TACTEX_THROW("TransitionModel: object '" << object.name << "' has a non-finite centre of mass");
  }
}

TablePose TransitionModel::Bump(const TablePose& pose, const Observation& observation) const {
  return ApplyBump(pose, SumPushes(observation), center_of_mass_, config_);
}

TablePose TransitionModel::Reorient(const TablePose& pose, const model::Wrt& wrt,
                                    const TablePose& at, double fraction) const {
  const TablePose& pivot_pose =
      config_.reorient_pivot == ReorientPivot::kParameterization ? at : pose;
  const Eigen::Vector3d pivot = pivot_pose.ToIsometry() * center_of_mass_;
  const double turn = fraction * wrt.reorient_rad;
  const double c = std::cos(turn);
  const double s = std::sin(turn);
  const double rx = pose.x_m - pivot.x();
  const double ry = pose.y_m - pivot.y();
  return {pivot.x() + c * rx - s * ry, pivot.y() + s * rx + c * ry,
          geometry::WrapAngle(pose.theta_rad + turn)};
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
    std::vector<std::function<TablePose(const TablePose&)>> maps;
    std::vector<double> sigmas;
    for (const Component& component : components) {
      if (component.turn_fraction == 0.0) continue;
      maps.push_back([this, &wrt, &at, fraction = component.turn_fraction](const TablePose& pose) {
        return Reorient(pose, wrt, at, fraction);
      });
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
      moved = Splat(source, grid, [&](const TablePose& pose) {
        return Reorient(pose, wrt, at, component.turn_fraction);
      });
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
