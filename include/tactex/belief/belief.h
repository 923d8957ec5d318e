#pragma once

#include <array>
#include <random>
#include <span>
#include <vector>

#include "tactex/belief/pose_grid.h"
#include "tactex/geometry/table_pose.h"

namespace tactex::belief {

/// The belief state b: a multinomial distribution over the cells of a PoseGrid (the paper,
/// sections III-A and IV). Probabilities are doubles, non-negative, and sum to 1; every
/// constructor normalizes. A cell stands for its canonical pose (PoseGrid::CanonicalPose).
/// A value type: copies are deep, and a default belief (31 × 31 × 25 cells) takes 192 kB.
class Belief {
 public:
  /// The uniform belief over `grid`.
  explicit Belief(PoseGrid grid);

  /// A belief from unnormalized weights, one per cell, in PoseGrid index order.
  /// @throws tactex::Error when the size is not grid.num_cells(), a weight is negative or
  /// not finite, or all weights are zero.
  Belief(PoseGrid grid, std::vector<double> weights);

  /// The discretized Gaussian prior (the paper, section V): each cell gets the mass of the
  /// axis-aligned Gaussian N(mean, diag(σx², σy², σθ²)) over the cell (products of normal
  /// CDF differences, exact for the separable density), θ taken as a wrapped normal (the
  /// images ±2π, ±4π are added), then normalized over the grid.
  /// @throws tactex::Error when a sigma is not finite and > 0 or the mean is not finite.
  static Belief FromGaussian(const geometry::TablePose& mean, double sigma_x_m, double sigma_y_m,
                             double sigma_theta_rad, const PoseGrid& grid);

  const PoseGrid& grid() const { return grid_; }
  int num_cells() const { return grid_.num_cells(); }
  std::span<const double> probabilities() const { return probabilities_; }
  double probability(int index) const { return probabilities_[index]; }

  /// The index of the most probable cell; ties go to the lowest index.
  int MapIndex() const;
  /// ŵ(b): the MAP cell's canonical pose (the paper, section III-C.1).
  geometry::TablePose Map() const;

  /// The marginal distribution along one axis: count(axis) probabilities summing to 1.
  std::vector<double> Marginal(Axis axis) const;

  /// The mean of the canonical poses: arithmetic in x and y, circular in θ (the direction
  /// of Σ b(s) (cos θ_s, sin θ_s); 0 when that sum vanishes).
  geometry::TablePose Mean() const;

  /// Per-axis variance of the canonical poses about Mean(): m² for x and y; for θ, rad², the
  /// mean squared wrapped deviation Σ b(s) wrap(θ_s − θ̄)², which equals the ordinary
  /// variance for a belief narrower than the circle and stays ≤ π² when it is not. The
  /// within-cell spread (w²/12 per axis) is not included.
  std::array<double, kNumAxes> Variance() const;

  /// Shannon entropy −Σ b(s) log b(s) of the cell distribution, in nats.
  double Entropy() const;

  /// A pose drawn from the belief: a cell with probability b(s), then a point uniformly
  /// within it (θ wrapped). Linear in the number of cells per call.
  geometry::TablePose Sample(std::mt19937_64& rng) const;

  /// The indices of cells with probability > `threshold`, increasing: the cells that carry
  /// mass, which every estimator loop iterates over. Never empty: the MAP cell is always
  /// included.
  std::vector<int> Support(double threshold = BeliefConfig{}.support_threshold) const;

  /// The belief moved onto another grid (a different centre, span or resolution), keeping
  /// mass where it was: each new cell gets, from each old cell, the old cell's mass times the
  /// fraction of the old cell it overlaps (the grids' axes are parallel, so the fraction is a
  /// product of per-axis overlaps). This is the piecewise-constant density of the old belief
  /// integrated exactly over the new cells: a narrow peak is never lost when coarsening, and a
  /// grid on the same lattice (same cell sizes, centres a whole number of cells apart) moves
  /// each cell's mass unchanged. Mass outside the new grid is dropped and the rest
  /// renormalized.
  /// @throws tactex::Error when the new grid holds none of the belief's mass.
  Belief Resample(const PoseGrid& new_grid) const;

  /// The share of the whole belief that this one leaves out: a fine lattice's (AdaptiveBelief)
  /// mass outside it, 0 otherwise. planning::Risk counts it as outside the goal region, so that
  /// a risk measured on the fine lattice is never lower than the whole belief's; nothing else
  /// reads it, and the beliefs that operations make (Resample, the filter's update) carry 0.
  double excluded_mass() const { return excluded_mass_; }
  /// Clamped to [0, 1].
  void set_excluded_mass(double mass);

  /// The mass inside `region`'s cells (the overlap of each cell with mass, as Resample).
  double MassIn(const PoseGrid& region) const;

  /// Bytes held: the probabilities plus the object itself.
  size_t memory_bytes() const { return sizeof(*this) + probabilities_.capacity() * sizeof(double); }

 private:
  PoseGrid grid_;
  std::vector<double> probabilities_;
  double excluded_mass_ = 0.0;
};

/// The three marginals of a distribution over `grid` (x, y, θ; as Belief::Marginal makes
/// them), and from them its mean and variance exactly as Belief::Mean and Belief::Variance
/// compute theirs: for callers that hold a distribution sparsely (the lookahead search's
/// beliefs) and sum their marginals themselves.
using Marginals = std::array<std::vector<double>, kNumAxes>;
geometry::TablePose MeanOfMarginals(const PoseGrid& grid, const Marginals& marginals);
std::array<double, kNumAxes> VarianceOfMarginals(const PoseGrid& grid, const Marginals& marginals);

}  // namespace tactex::belief
