#include "tactex/belief/belief.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "tactex/common/error.h"

namespace tactex::belief {
namespace {

using geometry::kPi;

// P(a < Z < b) for a standard normal Z, without cancellation in either tail.
double NormalMass(double a, double b) {
  constexpr double kInvSqrt2 = 0.70710678118654752440;
  if (a >= 0.0) return 0.5 * (std::erfc(a * kInvSqrt2) - std::erfc(b * kInvSqrt2));
  if (b <= 0.0) return 0.5 * (std::erfc(-b * kInvSqrt2) - std::erfc(-a * kInvSqrt2));
  return 0.5 * (std::erf(b * kInvSqrt2) - std::erf(a * kInvSqrt2));
}

// Normalizes in place; returns false when the sum is zero.
bool Normalize(std::vector<double>* weights) {
  const double sum = std::accumulate(weights->begin(), weights->end(), 0.0);
  if (!(sum > 0.0)) return false;
  const double inverse = 1.0 / sum;
  for (double& w : *weights) w *= inverse;
  return true;
}

}  // namespace

Belief::Belief(PoseGrid grid)
    : grid_(std::move(grid)),
      probabilities_(grid_.num_cells(), 1.0 / static_cast<double>(grid_.num_cells())) {}

Belief::Belief(PoseGrid grid, std::vector<double> weights)
    : grid_(std::move(grid)), probabilities_(std::move(weights)) {
  if (static_cast<int>(probabilities_.size()) != grid_.num_cells()) {
    TACTEX_THROW("Belief: " << probabilities_.size() << " weights for a grid of "
                            << grid_.num_cells() << " cells");
  }
  for (size_t s = 0; s < probabilities_.size(); ++s) {
    if (!std::isfinite(probabilities_[s]) || probabilities_[s] < 0.0) {
      TACTEX_THROW("Belief: weight " << s << " must be finite and >= 0, got " << probabilities_[s]);
    }
  }
  if (!Normalize(&probabilities_)) TACTEX_THROW("Belief: all weights are zero");
}

Belief Belief::FromGaussian(const geometry::TablePose& mean, double sigma_x_m, double sigma_y_m,
                            double sigma_theta_rad, const PoseGrid& grid) {
  if (!mean.IsFinite()) {
    TACTEX_THROW("Belief::FromGaussian: the mean must be finite, got " << mean.ToString());
  }
  const double sigmas[kNumAxes] = {sigma_x_m, sigma_y_m, sigma_theta_rad};
  for (double sigma : sigmas) {
    if (!std::isfinite(sigma) || sigma <= 0.0) {
      TACTEX_THROW("Belief::FromGaussian: every sigma must be finite and > 0, got "
                   << sigma_x_m << ", " << sigma_y_m << ", " << sigma_theta_rad);
    }
  }
  const double means[kNumAxes] = {mean.x_m, mean.y_m, mean.theta_rad};
  // The density is separable: the cell masses are products of per-axis masses.
  std::array<std::vector<double>, kNumAxes> axis_mass;
  for (int a = 0; a < kNumAxes; ++a) {
    const Axis axis = static_cast<Axis>(a);
    const double half_width = 0.5 * grid.cell_size(axis);
    axis_mass[a].resize(grid.count(axis));
    for (int c = 0; c < grid.count(axis); ++c) {
      double offset = grid.AxisValue(axis, c) - means[a];
      if (axis != Axis::kTheta) {
        axis_mass[a][c] =
            NormalMass((offset - half_width) / sigmas[a], (offset + half_width) / sigmas[a]);
        continue;
      }
      // A wrapped normal: the nearest images carry all the mass that a double can hold
      // for any σ up to a few radians.
      offset = geometry::WrapAngle(offset);
      double mass = 0.0;
      for (int image = -2; image <= 2; ++image) {
        const double shifted = offset + 2.0 * kPi * image;
        mass += NormalMass((shifted - half_width) / sigmas[a], (shifted + half_width) / sigmas[a]);
      }
      axis_mass[a][c] = mass;
    }
  }
  std::vector<double> weights(grid.num_cells());
  for (int k = 0; k < grid.count(Axis::kTheta); ++k) {
    for (int j = 0; j < grid.count(Axis::kY); ++j) {
      for (int i = 0; i < grid.count(Axis::kX); ++i) {
        weights[grid.Index({i, j, k})] = axis_mass[0][i] * axis_mass[1][j] * axis_mass[2][k];
      }
    }
  }
  if (!Normalize(&weights)) {
    TACTEX_THROW("Belief::FromGaussian: the Gaussian at "
                 << mean.ToString() << " puts no mass on the grid " << grid.ToString());
  }
  Belief belief(grid);
  belief.probabilities_ = std::move(weights);
  return belief;
}

int Belief::MapIndex() const {
  // max_element returns the first of equal maxima: the lowest index.
  return static_cast<int>(std::max_element(probabilities_.begin(), probabilities_.end()) -
                          probabilities_.begin());
}

geometry::TablePose Belief::Map() const { return grid_.CanonicalPose(MapIndex()); }

std::vector<double> Belief::Marginal(Axis axis) const {
  std::vector<double> marginal(grid_.count(axis), 0.0);
  int s = 0;  // Index order: x fastest, then y, then θ.
  for (int k = 0; k < grid_.count(Axis::kTheta); ++k) {
    for (int j = 0; j < grid_.count(Axis::kY); ++j) {
      for (int i = 0; i < grid_.count(Axis::kX); ++i, ++s) {
        marginal[axis == Axis::kX ? i : axis == Axis::kY ? j : k] += probabilities_[s];
      }
    }
  }
  return marginal;
}

geometry::TablePose MeanOfMarginals(const PoseGrid& grid, const Marginals& marginals) {
  const std::vector<double>& mx = marginals[0];
  const std::vector<double>& my = marginals[1];
  const std::vector<double>& mt = marginals[2];
  geometry::TablePose mean;
  for (int c = 0; c < grid.count(Axis::kX); ++c) mean.x_m += mx[c] * grid.AxisValue(Axis::kX, c);
  for (int c = 0; c < grid.count(Axis::kY); ++c) mean.y_m += my[c] * grid.AxisValue(Axis::kY, c);
  double sum_cos = 0.0;
  double sum_sin = 0.0;
  for (int c = 0; c < grid.count(Axis::kTheta); ++c) {
    const double theta = grid.AxisValue(Axis::kTheta, c);
    sum_cos += mt[c] * std::cos(theta);
    sum_sin += mt[c] * std::sin(theta);
  }
  mean.theta_rad = std::hypot(sum_cos, sum_sin) > 1e-12 ? std::atan2(sum_sin, sum_cos) : 0.0;
  return mean;
}

std::array<double, kNumAxes> VarianceOfMarginals(const PoseGrid& grid, const Marginals& marginals) {
  const geometry::TablePose mean = MeanOfMarginals(grid, marginals);
  const double means[kNumAxes] = {mean.x_m, mean.y_m, mean.theta_rad};
  std::array<double, kNumAxes> variance{};
  for (int a = 0; a < kNumAxes; ++a) {
    const Axis axis = static_cast<Axis>(a);
    for (int c = 0; c < grid.count(axis); ++c) {
      double deviation = grid.AxisValue(axis, c) - means[a];
      if (axis == Axis::kTheta) deviation = geometry::WrapAngle(deviation);
      variance[a] += marginals[a][c] * deviation * deviation;
    }
  }
  return variance;
}

geometry::TablePose Belief::Mean() const {
  return MeanOfMarginals(grid_, {Marginal(Axis::kX), Marginal(Axis::kY), Marginal(Axis::kTheta)});
}

std::array<double, kNumAxes> Belief::Variance() const {
  return VarianceOfMarginals(grid_,
                             {Marginal(Axis::kX), Marginal(Axis::kY), Marginal(Axis::kTheta)});
}

double Belief::Entropy() const {
  double entropy = 0.0;
  for (double p : probabilities_) {
    if (p > 0.0) entropy -= p * std::log(p);
  }
  return entropy;
}

geometry::TablePose Belief::Sample(std::mt19937_64& rng) const {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double target = unit(rng);
  double cumulative = 0.0;
  int chosen = -1;
  for (int s = 0; s < num_cells(); ++s) {
    if (probabilities_[s] <= 0.0) continue;
    chosen = s;  // The last cell with mass absorbs rounding at the top.
    cumulative += probabilities_[s];
    if (target < cumulative) break;
  }
  TACTEX_CHECK(chosen >= 0);
  geometry::TablePose pose = grid_.CanonicalPose(chosen);
  pose.x_m += (unit(rng) - 0.5) * grid_.cell_size(Axis::kX);
  pose.y_m += (unit(rng) - 0.5) * grid_.cell_size(Axis::kY);
  pose.theta_rad =
      geometry::WrapAngle(pose.theta_rad + (unit(rng) - 0.5) * grid_.cell_size(Axis::kTheta));
  return pose;
}

std::vector<int> Belief::Support(double threshold) const {
  std::vector<int> cells;
  for (int s = 0; s < num_cells(); ++s) {
    if (probabilities_[s] > threshold) cells.push_back(s);
  }
  if (cells.empty()) cells.push_back(MapIndex());
  return cells;
}

namespace {

// The new cells an old cell of `from` overlaps along one axis, and the fraction of the old
// cell in each: the old cell is [u, u + w) in the new grid's coordinates (w its width in new
// cells), new cell c is [c − 0.5, c + 0.5), and a wrapping axis takes c modulo n.
struct Overlap {
  int cell;
  double fraction;
};

std::vector<std::vector<Overlap>> AxisOverlaps(const PoseGrid& from, const PoseGrid& to,
                                               Axis axis) {
  const int n = to.count(axis);
  const bool wraps = axis == Axis::kTheta && to.theta_wraps();
  const double width = from.cell_size(axis) / to.cell_size(axis);
  std::vector<std::vector<Overlap>> overlaps(from.count(axis));
  for (int c = 0; c < from.count(axis); ++c) {
    const double low = to.Coordinate(axis, from.AxisValue(axis, c)) - 0.5 * width;
    const double high = low + width;
    for (int t = static_cast<int>(std::floor(low + 0.5)); t - 0.5 < high; ++t) {
      const double part = std::min(high, t + 0.5) - std::max(low, t - 0.5);
      if (part <= 0.0) continue;
      int cell = t;
      if (wraps) {
        cell = ((t % n) + n) % n;
      } else if (t < 0 || t >= n) {
        continue;
      }
      overlaps[c].push_back({cell, part / width});
    }
  }
  return overlaps;
}

}  // namespace

void Belief::set_excluded_mass(double mass) {
  excluded_mass_ = std::isfinite(mass) ? std::clamp(mass, 0.0, 1.0) : 1.0;
}

double Belief::MassIn(const PoseGrid& region) const {
  std::array<std::vector<std::vector<Overlap>>, kNumAxes> overlaps;
  std::array<std::vector<double>, kNumAxes> inside;
  for (int a = 0; a < kNumAxes; ++a) {
    overlaps[a] = AxisOverlaps(grid_, region, static_cast<Axis>(a));
    for (const std::vector<Overlap>& cell : overlaps[a]) {
      double fraction = 0.0;
      for (const Overlap& o : cell) fraction += o.fraction;
      inside[a].push_back(fraction);
    }
  }
  double mass = 0.0;
  for (int s = 0; s < num_cells(); ++s) {
    const double p = probabilities_[s];
    if (p <= 0.0) continue;
    const CellIndex cell = grid_.Cell(s);
    mass += p * inside[0][cell.i] * inside[1][cell.j] * inside[2][cell.k];
  }
  return mass;
}

Belief Belief::Resample(const PoseGrid& new_grid) const {
  if (new_grid == grid_) return *this;
  // The grids' axes are parallel, so the overlap of an old cell with a new one is a product of
  // per-axis overlaps.
  std::array<std::vector<std::vector<Overlap>>, kNumAxes> overlaps;
  for (int a = 0; a < kNumAxes; ++a) {
    overlaps[a] = AxisOverlaps(grid_, new_grid, static_cast<Axis>(a));
  }
  std::vector<double> weights(new_grid.num_cells(), 0.0);
  const int nx = new_grid.count(Axis::kX);
  const int ny = new_grid.count(Axis::kY);
  for (int s = 0; s < num_cells(); ++s) {
    const double p = probabilities_[s];
    if (p <= 0.0) continue;
    const CellIndex cell = grid_.Cell(s);
    for (const Overlap& ok : overlaps[2][cell.k]) {
      for (const Overlap& oj : overlaps[1][cell.j]) {
        const double pjk = p * ok.fraction * oj.fraction;
        const int row = (ok.cell * ny + oj.cell) * nx;
        for (const Overlap& oi : overlaps[0][cell.i]) weights[row + oi.cell] += pjk * oi.fraction;
      }
    }
  }
  if (!Normalize(&weights)) {
    TACTEX_THROW("Belief::Resample: the grid " << new_grid.ToString()
                                               << " holds none of the belief's mass (MAP "
                                               << Map().ToString() << ")");
  }
  Belief resampled(new_grid);
  resampled.probabilities_ = std::move(weights);
  return resampled;
}

}  // namespace tactex::belief
