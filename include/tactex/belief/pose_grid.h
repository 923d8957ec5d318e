#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "tactex/common/serialize.h"
#include "tactex/geometry/table_pose.h"

namespace tactex::belief {

/// The three axes of the pose space W (the paper, section III-A).
enum class Axis { kX = 0, kY = 1, kTheta = 2 };
constexpr int kNumAxes = 3;

/// The defaults of the belief's discretization, in one place (the paper, section IV:
/// "x, y, and θ discretized into 31, 31, and 25 cells").
struct BeliefConfig {
  /// Cells along x, y and θ.
  std::array<int, kNumAxes> counts = {31, 31, 25};
  /// Each half-span is this many standard deviations of the prior (θ capped at π, where the
  /// grid covers the whole circle and wraps).
  double span_sigmas = 3.0;
  /// Cells at or below this probability carry no mass: the estimator skips them and
  /// Belief::Support leaves them out. 24025 cells of 1e-12 are 2.4e-8 of mass in all.
  double support_threshold = 1e-12;

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(TACTEX_NVP(counts));
    a->Visit(TACTEX_NVP(span_sigmas));
    a->Visit(TACTEX_NVP(support_threshold));
  }
  /// Counts >= 1, span_sigmas finite and > 0, support_threshold in [0, 1); otherwise false,
  /// with the first field that is not in `error`.
  bool IsValid(std::string* error) const;
};

/// (i, j, k): the cell's position along x, y and θ.
struct CellIndex {
  int i = 0;
  int j = 0;
  int k = 0;
  bool operator==(const CellIndex&) const = default;
};

/// A uniform grid over table poses (x, y, θ): the discretization of the paper's belief
/// (section IV). A value type, cheap to copy.
///
/// Along each axis a the grid has n_a cells of width w_a = 2 h_a / n_a, h_a the half-span;
/// cell c's centre is centre_a + (c − (n_a − 1)/2) · w_a, so for odd n_a the middle cell is
/// centred on the grid's centre. The cell centres are the canonical poses w̄ the estimator
/// treats each cell as. θ is in radians; its half-span is at most π, and a half-span of π
/// covers the whole circle: the θ axis then wraps (cell n−1 neighbours cell 0, and every
/// angle lies in some cell). Canonical θ values are wrapped to (−π, π].
///
/// Cells are numbered x fastest: index = (k · n_y + j) · n_x + i.
class PoseGrid {
 public:
  /// @throws tactex::Error when a count is < 1, a half-span is not finite and > 0, the θ
  /// half-span exceeds π, the centre is not finite, or the grid has more than 2^26 cells.
  PoseGrid(const geometry::TablePose& centre, const std::array<int, kNumAxes>& counts,
           const std::array<double, kNumAxes>& half_spans);

  /// The grid of a Gaussian prior: centred on `mean`, config.counts cells, half-spans of
  /// config.span_sigmas standard deviations (θ capped at π, which wraps).
  /// @throws tactex::Error when a sigma is not finite and > 0.
  static PoseGrid ForPrior(const geometry::TablePose& mean, double sigma_x_m, double sigma_y_m,
                           double sigma_theta_rad, const BeliefConfig& config = {});

  const geometry::TablePose& centre() const { return centre_; }
  const std::array<int, kNumAxes>& counts() const { return counts_; }
  int count(Axis axis) const { return counts_[static_cast<int>(axis)]; }
  /// n_x · n_y · n_θ.
  int num_cells() const { return counts_[0] * counts_[1] * counts_[2]; }
  /// Half-span along an axis: metres for x and y, radians for θ.
  double half_span(Axis axis) const { return half_spans_[static_cast<int>(axis)]; }
  /// Cell width along an axis: metres for x and y, radians for θ.
  double cell_size(Axis axis) const { return cell_sizes_[static_cast<int>(axis)]; }
  /// Whether the θ axis covers the whole circle and wraps.
  bool theta_wraps() const { return theta_wraps_; }

  /// The index of cell (i, j, k). @throws std::logic_error (TACTEX_CHECK) out of range.
  int Index(const CellIndex& cell) const;
  /// The (i, j, k) of a cell index. @throws std::logic_error (TACTEX_CHECK) out of range.
  CellIndex Cell(int index) const;

  /// The canonical coordinate of cell `c` along an axis (θ wrapped to (−π, π]).
  double AxisValue(Axis axis, int c) const;
  /// AxisValue of every cell along an axis, in order: for loops that build many cells' poses.
  std::vector<double> AxisValues(Axis axis) const;
  /// The canonical pose w̄ of a cell: its centre.
  geometry::TablePose CanonicalPose(int index) const;
  geometry::TablePose CanonicalPose(const CellIndex& cell) const;

  /// The continuous grid coordinate of a value along an axis: c at the centre of cell c,
  /// c ± 0.5 at its borders. For θ the offset from the centre is wrapped to (−π, π] first;
  /// a wrapping axis returns values in [−0.5, n − 0.5).
  double Coordinate(Axis axis, double value) const;

  /// The cell containing a pose, or nothing when the pose lies outside the grid.
  std::optional<int> CellOf(const geometry::TablePose& pose) const;

  /// The volume of one cell, m² · rad.
  double cell_volume() const { return cell_sizes_[0] * cell_sizes_[1] * cell_sizes_[2]; }

  /// Same centre, counts and half-spans (exactly).
  bool operator==(const PoseGrid& other) const;

  /// "31 x 31 x 25 cells around x=..., half-spans 0.150 m, 0.150 m, 90.0 deg".
  std::string ToString() const;

 private:
  geometry::TablePose centre_;
  std::array<int, kNumAxes> counts_{};
  std::array<double, kNumAxes> half_spans_{};
  std::array<double, kNumAxes> cell_sizes_{};
  bool theta_wraps_ = false;
};

}  // namespace tactex::belief
