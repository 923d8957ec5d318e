#pragma once

#include <Eigen/Geometry>
#include <span>
#include <string>
#include <vector>

#include "tactex/belief/pose_grid.h"
#include "tactex/common/execution_context.h"
#include "tactex/common/serialize.h"
#include "tactex/estimation/observation.h"
#include "tactex/geometry/signed_distance_field.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"

namespace tactex::estimation {

/// Parameters of the observation model Pr(o | w, a) (the paper, section IV-A.1), with the
/// defaults docs/estimation.md justifies. Lengths in metres, angles in radians.
struct ObservationModelConfig {
  /// σp of the no-contact factor P_f(ψ, w) = G(d*(ψ, w); 0, σp²).
  double sigma_penetration_m = 0.005;
  /// σl of a fingertip reading's distance to the surface, G(d_l; 0, σl²): fitted to 1,800
  /// MuJoCo readings at the true pose (scripts/contact_residuals.py; the paper's is 5 mm).
  double sigma_fingertip_location_m = 0.0022;
  /// A fingertip reading's normal error d_n is a mixture: with probability 1 − w,
  /// G(d_n; 0, σn²); with w, uniform over [0, π] (edges, corners and friction tilt the
  /// measured normal anywhere). Fitted with σl; the paper's is σn = 30° and w = 0.
  double sigma_fingertip_normal_rad = 0.2335;  // 13.4°
  double fingertip_normal_outlier_weight = 0.2;
  /// σl and σn of a pad reading, whose "location" is the pad's centre and "normal" the
  /// pad's own (the paper's 1 cm and 90°).
  double sigma_pad_location_m = 0.01;
  double sigma_pad_normal_rad = 1.5707963267948966;  // 90°
  /// A pad reading says that the object touches the pad somewhere on its site box (what a
  /// binary pad senses), so d_l is the surface's distance from that box: the least |SDF|
  /// over the box's mid-plane rectangle less its half thickness, 0 where the surface
  /// crosses the box (docs/estimation.md, "Pads are read on their face"). Off, d_l is the
  /// surface's distance from the pad's centre (the paper's), which puts a touch at a 5 cm
  /// pad's end up to 2.6 cm off the surface and pulls the estimate toward the centre.
  bool pad_contact_on_face = true;
  /// Treat a cell as the spread of poses it stands for, not only its centre: add in
  /// quadrature to σp and to each contact's σl the displacement, along one direction, of a
  /// point at horizontal radius r when the pose is uniform over the cell,
  /// s² = (Δx² + Δy²) / 24 + r² Δθ² / 24 (r: the contact's distance from the object's
  /// vertical axis at that cell; for σp the object's horizontal radius). Not applied by
  /// EvaluatePoses, whose poses are exact.
  bool inflate_for_cell_size = true;
  /// [ψ] of a motion that made contact is its swept path minus the configurations within
  /// this much arm travel of the stop (arm travel: palm translation plus
  /// `arm_metres_per_radian` per radian of palm rotation).
  double arm_tail_m = 0.015;
  /// ... and for a finger motion, within this much proximal flexion of its stop.
  double finger_tail_rad = 0.1;
  /// When the arm motion made contact, the first this-much flexion of each finger motion is
  /// not checked either: it starts at the arm's stop, whose neighbourhood the arm's tail
  /// already excuses (the arm's contact may be on that very finger).
  double finger_head_rad = 0.1;
  /// Weight of palm rotation in arm travel, metres per radian (the paper's d_p: 1 cm ~ 0.1 rad).
  double arm_metres_per_radian = 0.1;
  /// The swept path is resampled so that consecutive checked configurations are about this
  /// far apart: palm translation...
  double path_spacing_m = 0.01;
  /// ... and palm rotation, spread and flexion. Sparse paths are interpolated, dense ones
  /// thinned. The deepest penetration between two checked configurations is missed by at
  /// most about half a spacing.
  double path_spacing_rad = 0.1;
  /// Hand surface samples used for penetration are thinned to one per cube of this edge (in
  /// each link's frame); 0 uses every sample of model::HandModel::surface_samples().
  double penetration_sample_spacing_m = 0.0;
  /// Each motion's swept points (every sample of its moving part at every checked
  /// configuration) form one binary tree of boxes in the world; a leaf holds at most 24
  /// points or a box of at most this half-diagonal.
  double leaf_radius_m = 0.005;
  /// d* is found to within penetration_tolerance_m + penetration_tolerance_fraction · d*:
  /// the search stops when no unexplored node can beat the deepest sample found by more.
  /// Many samples tie near the deepest (a finger sliding through an object is as deep at
  /// every height); the tolerance spares checking every one of them.
  double penetration_tolerance_m = 0.001;
  double penetration_tolerance_fraction = 0.05;
  /// Also bound a node of samples by the SDF's tangent plane at its centre, over the
  /// node's box (plus a curvature allowance for 2 cm radii). Exact for a convex object,
  /// whose depth −SDF is concave; approximate near concave features, where it may miss a
  /// deeper sample by up to the node's radius.
  bool oriented_bounds = true;
  /// Slack added to every bound for the interpolated SDF's departures from 1-Lipschitz,
  /// in voxels of the SDF.
  double bound_slack_voxels = 0.25;
  /// Penetration deeper than this many σp counts as exactly this deep: the cell is ruled
  /// out either way (log-likelihood −k²/2 = −18 for 6), and the search stops early.
  double max_penetration_sigmas = 6.0;
  /// σ of the felt factor G(g; 0, σf²) of an arm stop the wrist felt
  /// (MotionObservation::felt): g is the gap between the hand at its stop and the nearest
  /// surface, the object's or the table's. It covers the stop's lag behind the touch (the
  /// controller's delay at the arm's speed, and the force building to the threshold).
  double sigma_felt_m = 0.005;
  /// Worker threads over cells. Each cell's value is the same for any count.
  int num_threads = 2;

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(TACTEX_NVP(sigma_penetration_m));
    a->Visit(TACTEX_NVP(sigma_fingertip_location_m));
    a->Visit(TACTEX_NVP(sigma_fingertip_normal_rad));
    a->Visit(TACTEX_NVP(fingertip_normal_outlier_weight));
    a->Visit(TACTEX_NVP(sigma_pad_location_m));
    a->Visit(TACTEX_NVP(sigma_pad_normal_rad));
    a->Visit(TACTEX_NVP(pad_contact_on_face));
    a->Visit(TACTEX_NVP(inflate_for_cell_size));
    a->Visit(TACTEX_NVP(arm_tail_m));
    a->Visit(TACTEX_NVP(finger_tail_rad));
    a->Visit(TACTEX_NVP(finger_head_rad));
    a->Visit(TACTEX_NVP(arm_metres_per_radian));
    a->Visit(TACTEX_NVP(path_spacing_m));
    a->Visit(TACTEX_NVP(path_spacing_rad));
    a->Visit(TACTEX_NVP(penetration_sample_spacing_m));
    a->Visit(TACTEX_NVP(leaf_radius_m));
    a->Visit(TACTEX_NVP(penetration_tolerance_m));
    a->Visit(TACTEX_NVP(penetration_tolerance_fraction));
    a->Visit(TACTEX_NVP(oriented_bounds));
    a->Visit(TACTEX_NVP(bound_slack_voxels));
    a->Visit(TACTEX_NVP(max_penetration_sigmas));
    a->Visit(TACTEX_NVP(sigma_felt_m));
    a->Visit(TACTEX_NVP_PERFORMANCE(num_threads));
  }
  /// Whether every field is in range (σ, spacings and radii finite and > 0, tails and
  /// tolerances finite and >= 0, the outlier weight in [0, 1), num_threads >= 1); otherwise
  /// false, with the first field that is not and why in `error`.
  bool IsValid(std::string* error) const;

  /// σl and σn of a reading by a sensor of `kind`.
  double SigmaLocation(model::SensorKind kind) const {
    return kind == model::SensorKind::kFingertip ? sigma_fingertip_location_m
                                                 : sigma_pad_location_m;
  }
  double SigmaNormal(model::SensorKind kind) const {
    return kind == model::SensorKind::kFingertip ? sigma_fingertip_normal_rad
                                                 : sigma_pad_normal_rad;
  }
};

/// What a factor of the likelihood stands for.
enum class TermKind {
  kSweptPath,  ///< P_f([ψ], w) of one motion: its moving part swept without penetrating.
  kContact,    ///< G(d_l; 0, σl²) · G(d_n; 0, σn²) of one contact reading.
  kFelt,       ///< G(g; 0, σf²) of an arm stop the wrist felt: the hand there touches.
};

/// One factor of Pr(o | w) at every evaluated pose.
struct TermValues {
  TermKind kind = TermKind::kSweptPath;
  Motion motion = Motion::kArm;
  int contact = -1;  ///< Index into the motion's contacts (kContact), else -1.
  int sensor = -1;   ///< The reading's sensor (kContact), else -1.
  /// log of the factor at each pose (Gaussian densities with their normalizing constants).
  std::vector<double> log_likelihood;
  /// The factor's standardized residual at each pose: d*/σp for a swept path,
  /// max(d_l/σl, d_n/σn) for a contact (d_l/σl alone when its normal term has an outlier
  /// component, which explains any normal), g/σf for a felt stop.
  std::vector<double> residual_sigmas;

  /// The smallest residual over the evaluated poses (+inf when there are none).
  double min_residual_sigmas() const;
};

/// How far one contact reading is from what the object at a pose explains: the contact
/// factor's d_l and d_n before they are divided by σ.
struct ContactResiduals {
  /// d_l, the reading's distance to the surface: |SDF(l)| for a fingertip; for a pad, its
  /// site box's (ObservationModelConfig::pad_contact_on_face) or its centre's.
  double distance_m = 0.0;
  double angle_rad = 0.0;  ///< d_n, its normal's angle to the SDF's gradient there.
};

/// Pr(o | w) factor by factor at a list of poses (the motions independent given the pose,
/// the paper's assumption 2, so the log-likelihood is the sum of the factors).
struct ObservationLikelihood {
  /// The grid cells evaluated (Evaluate), parallel to each term's values; empty for
  /// EvaluatePoses.
  std::vector<int> cells;
  int num_poses = 0;
  std::vector<TermValues> terms;
  double evaluate_ms = 0.0;  ///< Wall time of the evaluation.
  /// SDF queries the penetration search made: at tree nodes whose points span several
  /// checked configurations, at nodes within one configuration, and at samples
  /// (diagnostics for tuning).
  long path_queries = 0;
  long node_queries = 0;
  long sample_queries = 0;

  /// Σ of the log-likelihoods of the terms with keep[t] (every term when `keep` is empty).
  std::vector<double> Total(const std::vector<bool>& keep = {}) const;
};

/// The observation model of section IV-A.1, evaluated in log space.
///
/// For each of the four motions ⟨φ, c, ψ⟩:
/// - the swept-path factor G(d*; 0, σp²), d* the deepest penetration max(0, −SDF) over the
///   motion's moving part (the whole hand for the arm; for a finger, that finger's links that
///   move) at the checked configurations of its swept path ψ, or of [ψ] when the motion made
///   contact (see ObservationModelConfig for the tail and the resampling); an empty swept
///   path contributes no factor;
/// - for each contact reading, G(d_l; 0, σl²) · N(d_n) with d_l = |SDF(l)| the distance to
///   the nearest surface f* and d_n the angle between the reading's normal and the SDF's
///   gradient at l (π/2 where the gradient vanishes); N(d_n) = (1 − w) G(d_n; 0, σn²) + w / π,
///   with σl, σn and w by the sensor's kind (ObservationModelConfig; w = 0 for pads).
/// - when the wrist felt the arm's stop (MotionObservation::felt), G(g; 0, σf²), g the gap
///   between the hand at the stop (every penetration sample of every link) and the nearest
///   surface: the object at the pose, or the table; the arm's swept path is then checked on
///   [ψ], as after a contact.
/// Points are taken into each pose's object frame, p_obj = w⁻¹ p. Penetration is found by a
/// best-first branch and bound over one tree per motion, built once per evaluation over
/// the motion's swept points in the world (all checked configurations together, so that
/// nearby points of different configurations share nodes). A node's deepest point is
/// bounded by the SDF at its centre plus its radius (assuming the interpolated SDF
/// 1-Lipschitz, up to a slack) and, optionally, by the tangent-plane bound
/// (ObservationModelConfig::oriented_bounds); the search stops within a tolerance of d*. The
/// tree depends only on the observation, so each pose's value depends only on the pose.
///
/// Holds references: the hand, object, SDF and execution context must outlive the model.
/// Immutable; Evaluate may be called from several threads.
class ObservationModel {
 public:
  /// `sdf` is the signed distance field of `object.mesh`, in the object frame. Evaluations
  /// run on config.num_threads threads of `context`.
  /// @throws tactex::Error when a parameter is out of range (a sigma or spacing not > 0, a
  /// tail negative, num_threads < 1) or the object's mesh is empty.
  ObservationModel(const model::HandModel& hand, const model::ObjectModel& object,
                   const geometry::SignedDistanceField& sdf, ExecutionContext& context,
                   ObservationModelConfig config = {});

  /// The factors at the canonical poses of `cells` of `grid` (with the cell-size inflation
  /// when configured).
  /// @throws tactex::Error when the observation holds a non-finite value or a sensor index
  /// the hand does not have; std::logic_error for a cell index outside the grid.
  ObservationLikelihood Evaluate(const belief::PoseGrid& grid, std::span<const int> cells,
                                 const Observation& observation) const;

  /// The factors at exact poses (no cell-size inflation).
  /// @throws tactex::Error as Evaluate.
  ObservationLikelihood EvaluatePoses(std::span<const geometry::TablePose> poses,
                                      const Observation& observation) const;

  /// log Pr(o | w) at one exact pose: the sum of the factors.
  double LogLikelihood(const geometry::TablePose& pose, const Observation& observation) const;

  /// d_l and d_n of one reading at an exact pose, as the contact factor computes them.
  ContactResiduals ContactResidualsAt(const geometry::TablePose& pose,
                                      const ContactReading& reading) const;

  /// d* of one motion at an exact pose, as the swept-path factor computes it (capped at
  /// max_penetration_sigmas · σp; 0 when the motion has no checked configuration).
  double Penetration(const geometry::TablePose& pose, const Observation& observation,
                     Motion motion) const;

  const ObservationModelConfig& config() const { return config_; }
  const model::HandModel& hand() const { return hand_; }
  const model::ObjectModel& object() const { return object_; }
  const geometry::SignedDistanceField& sdf() const { return sdf_; }
  ExecutionContext& context() const { return context_; }
  /// Hand surface samples used for penetration (after thinning).
  int num_penetration_samples() const;

 private:
  struct Prepared;
  struct CellSpread {
    double position_variance_m2 = 0.0;    ///< (Δx² + Δy²) / 24.
    double rotation_variance_rad2 = 0.0;  ///< Δθ² / 24.
  };
  // The observation's factors, with each motion's swept points in a tree (see the .cc).
  Prepared Prepare(const Observation& observation) const;
  ObservationLikelihood EvaluateImpl(std::span<const geometry::TablePose> poses,
                                     const CellSpread& spread,
                                     const Observation& observation) const;

  // interior_low_ and interior_high_, from the SDF.
  void BuildInterior();

  const model::HandModel& hand_;
  const model::ObjectModel& object_;
  const geometry::SignedDistanceField& sdf_;
  ExecutionContext& context_;
  ObservationModelConfig config_;
  std::vector<std::vector<Eigen::Vector3d>> link_points_;  ///< Penetration samples per link.
  /// The box (object frame) of the SDF's cells with a negative corner: outside it the
  /// interpolant is not negative, so no point there penetrates.
  Eigen::Vector3d interior_low_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d interior_high_ = Eigen::Vector3d::Zero();
  double object_horizontal_radius_m_ = 0.0;
};

}  // namespace tactex::estimation
