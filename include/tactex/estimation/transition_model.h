#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "tactex/belief/adaptive_grid.h"
#include "tactex/belief/belief.h"
#include "tactex/common/serialize.h"
#include "tactex/estimation/observation.h"
#include "tactex/geometry/signed_distance_field.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"
#include "tactex/model/wrt.h"

namespace tactex::estimation {

/// Where a re-orientation WRT turns the object about.
enum class ReorientPivot {
  /// The vertical through the centre of mass at the WRT's parameterization ŵ: the axis the
  /// hand turns about (model::Wrt), which carries an object grasped off-centre along.
  kParameterization,
  /// The vertical through the centre of mass at each cell's own pose.
  kCellCenterOfMass,
};

/// What the transition model predicts of a goal or information WRT's contact.
enum class ContactMotion {
  /// The paper's stay/bump mixture, fitted to the objects' measured motion.
  kBump,
  /// Quasi-static planar pushing along the hand's recorded path after its first contact at
  /// each pose (TransitionModel::Push), the mixture where that path does not push.
  kPush,
};

}  // namespace tactex::estimation

template <>
struct tactex::EnumNames<tactex::estimation::ContactMotion> {
  static constexpr std::array<EnumEntry<estimation::ContactMotion>, 2> kEntries = {{
      {estimation::ContactMotion::kBump, "bump"},
      {estimation::ContactMotion::kPush, "push"},
  }};
};

template <>
struct tactex::EnumNames<tactex::estimation::ReorientPivot> {
  static constexpr std::array<EnumEntry<estimation::ReorientPivot>, 2> kEntries = {{
      {estimation::ReorientPivot::kParameterization, "parameterization"},
      {estimation::ReorientPivot::kCellCenterOfMass, "cell-center-of-mass"},
  }};
};

namespace tactex::estimation {

/// Parameters of the transition model Pr(s' | s, a) (the paper, section IV-B), with the
/// defaults docs/estimation.md justifies: p_bump, sigma_stay_m and sigma_bump_m fitted to the
/// objects' measured motion in MuJoCo (scripts/fit_transition.py), both components centred on
/// the old pose (the bump gains 0). Spreads are in the units of the paper's pose
/// distance d_p, metres, where `metres_per_radian` of it is one radian of θ (1 cm ~ 0.1 rad).
struct TransitionModelConfig {
  /// p_b: probability that a contact bumped the object.
  double p_bump = 0.17;
  /// σs of the "stayed" component.
  double sigma_stay_m = 0.0002;
  /// σb of the "bumped" component.
  double sigma_bump_m = 0.0018;
  /// d_p's weighting: this many metres count as one radian.
  double metres_per_radian = 0.1;
  /// bump(): translation along the net horizontal force, metres per unit of force (each
  /// contact pushes with a unit force along −n_i); 0: the bumped component is centred on s.
  double bump_m_per_unit_force = 0.0;
  /// bump(): rotation about the centre of mass's vertical, radians per unit of torque
  /// (unit forces times lever arms in metres).
  double bump_rad_per_unit_torque = 0.0;
  /// Gaussian kernels are cut at this many σ along each axis (and renormalized).
  double truncate_sigmas = 3.0;

  /// Re-orientation WRTs: a mixture of "failed" (the object stays), "exact" (turned by
  /// Wrt::reorient_rad about the pivot) and "part-way" (turned by
  /// reorient_partial_fraction of it), each spread wider than the bump model's.
  double reorient_failed_weight = 0.2;
  double reorient_exact_weight = 0.5;
  double reorient_partial_weight = 0.3;
  double reorient_partial_fraction = 0.5;
  double sigma_reorient_failed_m = 0.01;
  double sigma_reorient_exact_m = 0.02;
  double sigma_reorient_partial_m = 0.03;
  ReorientPivot reorient_pivot = ReorientPivot::kParameterization;
  /// Whether a re-orientation first moves the belief onto a grid with the same counts that
  /// covers both the old grid and where the modes send its mass (coarser cells), so that a
  /// turn larger than the grid's θ span does not push the mass off the grid.
  bool reorient_widens_grid = true;

  /// Goal and information WRTs: the bump mixture, or pushing where the recorded path pushes
  /// (docs/estimation.md, "Where each contact model is used").
  ContactMotion contact_motion = ContactMotion::kBump;
  /// Push: how many (friction, pressure) parameter samples each pushed cell is integrated
  /// with; the outcomes share its mass equally.
  int push_samples = 6;
  /// Push: the fingertip–object friction is log-normal about model::ObjectModel::friction
  /// with this σ of its logarithm.
  double push_friction_log_sigma = 0.4;
  /// Push: the limit surface's c = m_max / f_max is log-normal about the uniform pressure
  /// over the object's footprint with this σ of its logarithm (pressure near the rim or the
  /// middle).
  double push_pressure_log_sigma = 0.3;
  /// Push: a cell is pushed when the hand at the end of its recorded path penetrates the
  /// object there deeper than this (shallower: touched as measured, the mixture).
  double push_min_depth_m = 0.002;
  /// Push: how much of each motion's path before its guard fired (or before its stop) may
  /// push, as travel of the hand's farthest point, metres; a cell whose first contact comes
  /// earlier would have been noticed, and is left to the mixture (and the likelihood).
  double push_slack_m = 0.003;
  /// Push: the path is integrated in steps of at most this much travel, metres.
  double push_step_m = 0.001;
  /// Push: at most this many pushed cells (those with the most mass) are integrated; the
  /// others keep the mixture, so that a wide belief's update stays bounded.
  int push_max_cells = 1000;
  /// Push: the spread splatted around each pushed outcome.
  double sigma_push_m = 0.002;
  /// Push: an observation that no cell explains after the transition is weighed again on
  /// the predicted belief spread by this much more (0: never), so that it widens the belief
  /// rather than leave it confident and wrong (Filter).
  double sigma_unexplained_m = 0.01;

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(TACTEX_NVP(p_bump));
    a->Visit(TACTEX_NVP(sigma_stay_m));
    a->Visit(TACTEX_NVP(sigma_bump_m));
    a->Visit(TACTEX_NVP(metres_per_radian));
    a->Visit(TACTEX_NVP(bump_m_per_unit_force));
    a->Visit(TACTEX_NVP(bump_rad_per_unit_torque));
    a->Visit(TACTEX_NVP(truncate_sigmas));
    a->Visit(TACTEX_NVP(reorient_failed_weight));
    a->Visit(TACTEX_NVP(reorient_exact_weight));
    a->Visit(TACTEX_NVP(reorient_partial_weight));
    a->Visit(TACTEX_NVP(reorient_partial_fraction));
    a->Visit(TACTEX_NVP(sigma_reorient_failed_m));
    a->Visit(TACTEX_NVP(sigma_reorient_exact_m));
    a->Visit(TACTEX_NVP(sigma_reorient_partial_m));
    a->Visit(TACTEX_NVP(reorient_pivot));
    a->Visit(TACTEX_NVP(reorient_widens_grid));
    a->Visit(TACTEX_NVP(contact_motion));
    a->Visit(TACTEX_NVP(push_samples));
    a->Visit(TACTEX_NVP(push_friction_log_sigma));
    a->Visit(TACTEX_NVP(push_pressure_log_sigma));
    a->Visit(TACTEX_NVP(push_min_depth_m));
    a->Visit(TACTEX_NVP(push_slack_m));
    a->Visit(TACTEX_NVP(push_step_m));
    a->Visit(TACTEX_NVP(push_max_cells));
    a->Visit(TACTEX_NVP(sigma_push_m));
    a->Visit(TACTEX_NVP(sigma_unexplained_m));
  }
  /// Whether every field is in range (probabilities in [0, 1] and not all re-orientation
  /// weights zero, spreads finite and >= 0, metres_per_radian and truncate_sigmas finite
  /// and > 0, gains finite, push_samples in 1..64, push spreads finite and >= 0, push_step_m
  /// finite and > 0, push_max_cells >= 1); otherwise false, with the first field that is not in
  /// `error`.
  bool IsValid(std::string* error) const;
};

/// The outcome of one transition.
struct TransitionResult {
  belief::Belief belief;
  /// Whether anything was applied (false: the identity, for an infeasible observation or one
  /// without contacts).
  bool moved = false;
  /// Whether the belief now lives on a different grid (a widened re-orientation grid).
  bool grid_changed = false;
  /// Mass that left the grid (and was dropped before renormalizing), 0..1.
  double dropped_mass = 0.0;
  /// ContactMotion::kPush: the share of the mass the recorded path pushed, 0..1, and from
  /// how many cells.
  double pushed_mass = 0.0;
  int pushed_cells = 0;
};

/// One cell's pushed outcomes (TransitionModel::Push).
struct PushOutcome {
  /// Whether the path pushes the object at that pose: the hand at its end penetrates it
  /// deeper than push_min_depth_m and first meets it within the part of the path that may
  /// push.
  bool pushed = false;
  /// One pose per parameter sample (empty when not pushed).
  std::vector<geometry::TablePose> poses;
};

/// The transition model of section IV-B applied to a whole belief:
///   b'(s') ∝ Σ_s Pr(s' | s, a) b(s), with
/// - no contact in the observation (or an infeasible one): the identity;
/// - contacts, for goal and information WRTs:
///   Pr(s' | s) = (1 − p_b) G(d_p(s, s'); 0, σs²) + p_b G(d_p(bump(s, φ, c), s'); 0, σb²);
///   a stop the wrist felt (MotionObservation::felt) counts as a contact whose push has no
///   known direction: its bump(s) is s, so its bumped component only spreads by σb;
/// - contacts, for re-orientation WRTs: the three-mode mixture of TransitionModelConfig;
/// - with ContactMotion::kPush, for goal and information WRTs whose observation recorded a
///   path after contact (MotionObservation::path_after_contact): each cell with mass that
///   Push() says the path pushed sends its mass to its push_samples outcomes, spread by
///   sigma_push_m; the other cells take the mixture above (so a path that stops at first
///   contact, or an observation without a recorded path after contact, is the mixture
///   exactly). TransitionResult::pushed_mass says how much was pushed. Reach() does not
///   yet cover the pushed outcomes (the adaptive grid may drop mass pushed off it).
/// Implementation: each component moves each source cell's mass to its target pose (the
/// identity, bump(s) or the re-orientation) by trilinear splatting onto the neighbouring
/// cells, then convolves with the separable, cell-integrated Gaussian kernel of d_p
/// (σ along x and y, σ / metres_per_radian along θ, cut at truncate_sigmas), so the cost is
/// linear in the cells. Only cells with mass are sources. Mass that leaves the grid is
/// dropped and the rest renormalized (TransitionResult::dropped_mass says how much).
class TransitionModel {
 public:
  /// Copies what it needs of the object (its centre of mass).
  /// @throws tactex::Error when a parameter is out of range (a probability or weight outside
  /// [0, 1] or all re-orientation weights zero, a sigma or gain negative or not finite,
  /// metres_per_radian or truncate_sigmas not > 0).
  explicit TransitionModel(const model::ObjectModel& object, TransitionModelConfig config = {});
  /// As above; ContactMotion::kPush needs the hand (its surface samples and kinematics) and
  /// the object's SDF, which must outlive the model.
  /// @throws tactex::Error also when contact_motion is kPush and `hand` or `sdf` is null.
  TransitionModel(const model::ObjectModel& object, TransitionModelConfig config,
                  const model::HandModel* hand, const geometry::SignedDistanceField* sdf);

  /// b' = Σ_s Pr(s' | s, a) b(s) for the action τ = `wrt` at `at` that observed `observation`.
  TransitionResult Apply(const belief::Belief& belief, const model::Wrt& wrt,
                         const geometry::TablePose& at, const Observation& observation) const;

  /// Grows `box` (of `belief`'s mass) over where Apply can send that mass for a goal or
  /// information WRT: the "stayed" component's spread around the box, and the bump's image
  /// of every cell with mass widened by its spread (each cut at truncate_sigmas). Unchanged
  /// without contacts, and for re-orientation WRTs (reorient_widens_grid covers those).
  void Reach(const belief::Belief& belief, const model::Wrt& wrt, const Observation& observation,
             belief::PoseBox* box) const;

  /// bump(w, φ, c): a unit force at each contact location l_i along −n_i; the net force F
  /// and the vertical torque τ about the centre of mass at w; the object turns by
  /// bump_rad_per_unit_torque · τ about the centre of mass's vertical and translates by
  /// bump_m_per_unit_force · (F_x, F_y). The pose itself when there are no contacts.
  geometry::TablePose Bump(const geometry::TablePose& pose, const Observation& observation) const;

  /// Where a re-orientation by `fraction` · wrt.reorient_rad about the configured pivot takes
  /// the object at `pose` (the WRT parameterized at `at`).
  geometry::TablePose Reorient(const geometry::TablePose& pose, const model::Wrt& wrt,
                               const geometry::TablePose& at, double fraction) const;

  /// Quasi-static planar pushing of the object at `pose` by the hand along the observation's
  /// recorded paths (each motion's last push_slack_m before its guard fired and
  /// path_after_contact; the arm first, then the fingers closing together), for each of the
  /// push_samples (friction, pressure) samples: from the hand's first contact at that pose,
  /// each step moves the object so that no hand sample penetrates it, the deepest sample
  /// pushing as a point pusher with friction against an ellipsoidal limit surface (Lynch,
  /// Maekawa and Tanie 1992; as Koval, Pollard and Srinivasa's manifold particle filter,
  /// IJRR 2015, the noise is on the parameters, not on the outcome). Needs the hand and SDF.
  PushOutcome Push(const geometry::TablePose& pose, const Observation& observation) const;

  /// The belief convolved with d_p's Gaussian of `sigma_m` (cut at truncate_sigmas).
  belief::Belief Spread(const belief::Belief& belief, double sigma_m) const;

  /// c = m_max / f_max of the uniform pressure over the object's footprint, metres.
  double limit_surface_c_m() const { return limit_surface_c_m_; }
  /// The (friction, c) samples each pushed cell is integrated with.
  const std::vector<std::pair<double, double>>& push_parameters() const { return push_parameters_; }

  const TransitionModelConfig& config() const { return config_; }

 private:
  // The hand samples' world positions at each step of the path that may push.
  struct PushPath;
  PushPath MakePushPath(const Observation& observation) const;
  // Whether the path pushes the object at `pose`, and with `integrate`, where to.
  PushOutcome PushAlong(const geometry::TablePose& pose, const PushPath& path,
                        bool integrate) const;
  // The paper's mixtures (bump, re-orientation), Apply without pushing.
  TransitionResult ApplyMixture(const belief::Belief& belief, const model::Wrt& wrt,
                                const geometry::TablePose& at,
                                const Observation& observation) const;

  Eigen::Vector3d center_of_mass_ = Eigen::Vector3d::Zero();
  TransitionModelConfig config_;
  const model::HandModel* hand_ = nullptr;
  const geometry::SignedDistanceField* sdf_ = nullptr;
  double friction_ = 0.8;
  double limit_surface_c_m_ = 0.0;
  double bound_radius_m_ = 0.0;  // of the mesh about the object frame's z axis
  double height_m_ = 0.0;
  Eigen::Vector3d box_low_ = Eigen::Vector3d::Zero();  // the mesh's bounds, object frame
  Eigen::Vector3d box_high_ = Eigen::Vector3d::Zero();
  std::vector<std::pair<double, double>> push_parameters_;
};

}  // namespace tactex::estimation
