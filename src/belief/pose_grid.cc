#include "tactex/belief/pose_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tactex/common/config_check.h"
#include "tactex/common/error.h"

namespace tactex::belief {
namespace {

using geometry::kPi;

constexpr long long kMaxCells = 1LL << 26;
// A θ half-span this close to π is the whole circle.
constexpr double kFullCircleTolerance = 1e-9;

}  // namespace

PoseGrid::PoseGrid(const geometry::TablePose& centre, const std::array<int, kNumAxes>& counts,
                   const std::array<double, kNumAxes>& half_spans)
    : centre_(centre), counts_(counts), half_spans_(half_spans) {
  if (!centre.IsFinite()) {
    TACTEX_THROW("PoseGrid: the centre must be finite, got " << centre.ToString());
  }
  constexpr const char* kNames[kNumAxes] = {"x", "y", "theta"};
  long long cells = 1;
  for (int a = 0; a < kNumAxes; ++a) {
    if (counts[a] < 1) {
      TACTEX_THROW("PoseGrid: the cell count along " << kNames[a] << " must be >= 1, got "
                                                     << counts[a]);
    }
    if (!std::isfinite(half_spans[a]) || half_spans[a] <= 0.0) {
      TACTEX_THROW("PoseGrid: the half-span along " << kNames[a] << " must be finite and > 0, got "
                                                    << half_spans[a]);
    }
    cells *= counts[a];
  }
  if (cells > kMaxCells) {
    TACTEX_THROW("PoseGrid: " << cells << " cells is more than the limit of " << kMaxCells);
  }
  if (half_spans[2] > kPi * (1.0 + kFullCircleTolerance)) {
    TACTEX_THROW("PoseGrid: the theta half-span must be <= pi (the whole circle), got "
                 << half_spans[2] << " rad");
  }
  centre_.theta_rad = geometry::WrapAngle(centre_.theta_rad);
  theta_wraps_ = half_spans[2] >= kPi * (1.0 - kFullCircleTolerance);
  if (theta_wraps_) half_spans_[2] = kPi;
  for (int a = 0; a < kNumAxes; ++a) cell_sizes_[a] = 2.0 * half_spans_[a] / counts_[a];
}

bool BeliefConfig::IsValid(std::string* error) const {
  for (int a = 0; a < kNumAxes; ++a) {
    if (!CheckAtLeast(counts[a], 1, "counts[" + std::to_string(a) + "]", error)) return false;
  }
  return CheckPositive(span_sigmas, "span_sigmas", error) &&
         Require(support_threshold >= 0.0 && support_threshold < 1.0, "support_threshold",
                 "in [0, 1)", support_threshold, error);
}

PoseGrid PoseGrid::ForPrior(const geometry::TablePose& mean, double sigma_x_m, double sigma_y_m,
                            double sigma_theta_rad, const BeliefConfig& config) {
  for (double sigma : {sigma_x_m, sigma_y_m, sigma_theta_rad}) {
    if (!std::isfinite(sigma) || sigma <= 0.0) {
      TACTEX_THROW("PoseGrid::ForPrior: every sigma must be finite and > 0, got "
                   << sigma_x_m << ", " << sigma_y_m << ", " << sigma_theta_rad);
    }
  }
  ThrowIfInvalid(config, "BeliefConfig");
  return PoseGrid(mean, config.counts,
                  {config.span_sigmas * sigma_x_m, config.span_sigmas * sigma_y_m,
                   std::min(kPi, config.span_sigmas * sigma_theta_rad)});
}

int PoseGrid::Index(const CellIndex& cell) const {
  TACTEX_CHECK(cell.i >= 0 && cell.i < counts_[0] && cell.j >= 0 && cell.j < counts_[1] &&
               cell.k >= 0 && cell.k < counts_[2]);
  return (cell.k * counts_[1] + cell.j) * counts_[0] + cell.i;
}

CellIndex PoseGrid::Cell(int index) const {
  TACTEX_CHECK(index >= 0 && index < num_cells());
  const int i = index % counts_[0];
  const int rest = index / counts_[0];
  return {i, rest % counts_[1], rest / counts_[1]};
}

std::vector<double> PoseGrid::AxisValues(Axis axis) const {
  std::vector<double> values(count(axis));
  for (int c = 0; c < count(axis); ++c) values[c] = AxisValue(axis, c);
  return values;
}

double PoseGrid::AxisValue(Axis axis, int c) const {
  const int a = static_cast<int>(axis);
  TACTEX_CHECK(c >= 0 && c < counts_[a]);
  const double offset = (c - 0.5 * (counts_[a] - 1)) * cell_sizes_[a];
  switch (axis) {
    case Axis::kX:
      return centre_.x_m + offset;
    case Axis::kY:
      return centre_.y_m + offset;
    case Axis::kTheta:
      return geometry::WrapAngle(centre_.theta_rad + offset);
  }
  return 0.0;
}

geometry::TablePose PoseGrid::CanonicalPose(int index) const { return CanonicalPose(Cell(index)); }

geometry::TablePose PoseGrid::CanonicalPose(const CellIndex& cell) const {
  return {AxisValue(Axis::kX, cell.i), AxisValue(Axis::kY, cell.j),
          AxisValue(Axis::kTheta, cell.k)};
}

double PoseGrid::Coordinate(Axis axis, double value) const {
  const int a = static_cast<int>(axis);
  double offset = 0.0;
  switch (axis) {
    case Axis::kX:
      offset = value - centre_.x_m;
      break;
    case Axis::kY:
      offset = value - centre_.y_m;
      break;
    case Axis::kTheta:
      offset = geometry::WrapAngle(value - centre_.theta_rad);
      break;
  }
  double coordinate = offset / cell_sizes_[a] + 0.5 * (counts_[a] - 1);
  if (axis == Axis::kTheta && theta_wraps_) {
    // Offsets lie in (−π, π], i.e. (−0.5, n − 0.5]; the top border is cell 0's bottom one.
    if (coordinate >= counts_[a] - 0.5) coordinate -= counts_[a];
  }
  return coordinate;
}

std::optional<int> PoseGrid::CellOf(const geometry::TablePose& pose) const {
  if (!pose.IsFinite()) return std::nullopt;
  CellIndex cell;
  int* const index[kNumAxes] = {&cell.i, &cell.j, &cell.k};
  const double values[kNumAxes] = {pose.x_m, pose.y_m, pose.theta_rad};
  for (int a = 0; a < kNumAxes; ++a) {
    const double rounded = std::floor(Coordinate(static_cast<Axis>(a), values[a]) + 0.5);
    if (rounded < 0.0 || rounded > counts_[a] - 1) return std::nullopt;
    *index[a] = static_cast<int>(rounded);
  }
  return Index(cell);
}

bool PoseGrid::operator==(const PoseGrid& other) const {
  return centre_.x_m == other.centre_.x_m && centre_.y_m == other.centre_.y_m &&
         centre_.theta_rad == other.centre_.theta_rad && counts_ == other.counts_ &&
         half_spans_ == other.half_spans_;
}

std::string PoseGrid::ToString() const {
  char buffer[192];
  std::snprintf(buffer, sizeof(buffer),
                "%d x %d x %d cells around %s, half-spans %.4f m, %.4f m, %.1f deg%s", counts_[0],
                counts_[1], counts_[2], centre_.ToString().c_str(), half_spans_[0], half_spans_[1],
                geometry::RadToDeg(half_spans_[2]), theta_wraps_ ? " (theta wraps)" : "");
  return buffer;
}

}  // namespace tactex::belief
