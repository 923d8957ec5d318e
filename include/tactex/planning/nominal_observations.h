#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <vector>

#include "tactex/belief/belief.h"
#include "tactex/belief/pose_grid.h"
#include "tactex/common/execution_context.h"
#include "tactex/estimation/geometric_simulator.h"
#include "tactex/estimation/observation.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/wrt.h"

namespace tactex::planning {

/// One contact reading of a nominal observation, in the frame of the pose ŵ the WRT was
/// parameterized at (ŵ's object frame), so that it does not depend on where ŵ is.
struct NominalContact {
  int motion = 0;   ///< estimation::Motion as an index: 0 arm, 1..3 fingers.
  int sensor = -1;  ///< Index into model::HandModel::sensors().
  Eigen::Vector3d location = Eigen::Vector3d::Zero();  ///< Metres, ŵ's frame.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< Unit, ŵ's frame.
  bool normal_measured = false;
  /// A pad's axis (estimation::ContactReading::pad_axis_world), ŵ's frame; zero for a tip.
  Eigen::Vector3d pad_axis = Eigen::Vector3d::Zero();
};

/// The noise-free contact observation c of an action (the paper, section IV-A.2: the
/// lookahead ignores the arm's stop φ and the swept paths ψ, except the stop of an arm the
/// wrist felt, which is all such an observation holds). Contacts are sorted by
/// (motion, sensor); two observations have the same *structure* when they list the same
/// (motion, sensor) pairs.
struct NominalObservation {
  std::vector<NominalContact> contacts;
  /// When the wrist felt the arm's stop (estimation::MotionObservation::felt): the hand's
  /// configuration there, its pose in ŵ's frame. A felt stop is part of the structure.
  std::optional<model::HandConfiguration> felt_stop;

  bool SameStructure(const NominalObservation& other) const;
};

/// The contacts of an observation of τ(at), taken into at's frame.
NominalObservation ToNominal(const estimation::Observation& observation,
                             const geometry::TablePose& at);

/// An observation of τ(at) that holds only `nominal`'s contacts, placed back in the world
/// (no swept paths, so the filter applies no swept-path factor), for Filter::Update.
/// @throws tactex::Error when a contact's motion is not 0..3.
estimation::Observation ToObservation(const NominalObservation& nominal,
                                      const geometry::TablePose& at);

/// r = at⁻¹ ∘ state: where the object sits as seen from the WRT's parameterization. What the
/// hand meets when τ(at) runs against an object at `state` depends only on r (docs/planning.md).
geometry::TablePose RelativePose(const geometry::TablePose& at, const geometry::TablePose& state);

/// The grid of relative poses on which nominal observations are tabulated for beliefs on
/// grids shaped like `belief_grid`: centred on the identity, cells of the belief's size,
/// 2n − 1 cells along x and y (every difference of two cells when ŵ's θ is a multiple of
/// 90°, most otherwise), and along θ 2n − 1 cells when that stays within ±π, else the
/// whole circle (wrapping). Differences in θ of two belief cells then fall on relative cells
/// exactly; rotated differences in x and y fall within half a cell (of each axis) of one.
belief::PoseGrid RelativeGridFor(const belief::PoseGrid& belief_grid);

/// Maps the cells of a belief grid to the relative-grid cells of their poses seen from `at`
/// (the nearest cell, clamped at the relative grid's border). Cheap: the rotation is split
/// into per-row and per-column terms in the constructor, so a lookup is a few additions.
class RelativeIndexer {
 public:
  RelativeIndexer(const belief::PoseGrid& relative_grid, const belief::PoseGrid& belief_grid,
                  const geometry::TablePose& at);
  /// The relative cell of belief cell `cell`.
  int operator()(int cell) const;

 private:
  int nx_ = 1;  // belief grid counts
  int ny_ = 1;
  int rel_nx_ = 1;  // relative grid counts along x and y
  int rel_ny_ = 1;
  // Continuous relative-grid coordinates: u = ux_x[i] + ux_y[j], v = vy_x[i] + vy_y[j].
  std::vector<double> ux_x_, ux_y_, vy_x_, vy_y_;
  std::vector<int> theta_offset_;  // per belief θ cell: relative θ cell · rel_nx · rel_ny
};

/// Nominal observations of one WRT over a relative grid: observations[r] is what τ(identity)
/// observes with the object at relative_grid.CanonicalPose(r).
struct NominalTable {
  belief::PoseGrid relative_grid;
  std::vector<NominalObservation> observations;
  double compute_ms = 0.0;
};

/// The nominal observations (IV-A.2) of `wrt` at every cell of `relative_grid`, computed by
/// the geometric simulator (the estimator's SDF and hand samples, never MuJoCo), the WRT
/// parameterized at the identity and the object at each relative pose, on `num_threads`
/// threads of `context`. Deterministic; the same for any thread count.
NominalTable ComputeNominalTable(const estimation::GeometricSimulator& simulator,
                                 const model::Wrt& wrt, const belief::PoseGrid& relative_grid,
                                 ExecutionContext& context, int num_threads = 2);

/// The nominal observations of τ(at) for the object at the canonical pose of each of `cells`
/// of `grid`, computed directly (no table): the reference the table is checked against.
std::vector<NominalObservation> NominalObservationsAt(
    const estimation::GeometricSimulator& simulator, const model::Wrt& wrt,
    const geometry::TablePose& at, const belief::PoseGrid& grid, std::span<const int> cells,
    ExecutionContext& context, int num_threads = 2);

}  // namespace tactex::planning
