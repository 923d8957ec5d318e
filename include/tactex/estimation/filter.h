#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "tactex/belief/adaptive_grid.h"
#include "tactex/belief/belief.h"
#include "tactex/common/execution_context.h"
#include "tactex/common/serialize.h"
#include "tactex/estimation/observation.h"
#include "tactex/estimation/observation_model.h"
#include "tactex/estimation/transition_model.h"
#include "tactex/geometry/signed_distance_field.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"
#include "tactex/model/wrt.h"

namespace tactex::estimation {

/// Parameters of the filter: its two models and how it treats what they cannot explain.
struct FilterConfig {
  ObservationModelConfig observation;
  TransitionModelConfig transition;
  /// A cell explains an observation when every factor's residual (TermValues) is at most
  /// this many σ there; an observation is explained when some cell with mass explains it.
  double explain_sigmas = 4.0;
  /// Cells at or below this probability (after the transition) are not evaluated and get
  /// probability 0.
  double support_threshold = belief::BeliefConfig{}.support_threshold;
  /// The adaptive belief (belief::AdaptiveBelief, Update below); off by default.
  belief::AdaptiveGridConfig adaptive_grid;

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(TACTEX_NVP(observation));
    a->Visit(TACTEX_NVP(transition));
    a->Visit(TACTEX_NVP(explain_sigmas));
    a->Visit(TACTEX_NVP(support_threshold));
    a->Visit(TACTEX_NVP(adaptive_grid));
  }
  /// Whether both models' configs and adaptive_grid are valid, explain_sigmas is finite and
  /// > 0 and support_threshold finite and >= 0; otherwise false, with the first field that is not
  /// in `error` ("observation.sigma_penetration_m must be finite and > 0, got -1").
  bool IsValid(std::string* error) const;
};

/// How an update dealt with an observation that no cell explains.
enum class Recovery {
  kNone,          ///< Explained: the full likelihood was applied.
  kDroppedTerms,  ///< Factors that no cell explains on its own were left out (dropped_terms).
  kTempered,      ///< Still unexplained without them: the rest was tempered (`temper`).
};
std::string_view RecoveryName(Recovery recovery);  ///< "none", "dropped_terms", "tempered".

/// A factor the update left out.
struct DroppedTerm {
  TermKind kind = TermKind::kContact;
  Motion motion = Motion::kArm;
  int contact = -1;  ///< Index into the motion's contacts, or -1 for its swept path.
  int sensor = -1;
  double min_residual_sigmas = 0.0;  ///< Its smallest residual over the cells with mass.
};

/// What Filter::Update did.
struct UpdateResult {
  belief::Belief belief;  ///< SE(b, a, o), normalized.
  /// False when the observation was infeasible: nothing moved, the belief is unchanged.
  bool applied = true;
  /// log Σ_s' Pr(o | s', a) b̄(s') of the likelihood actually applied (after any recovery),
  /// b̄ the predicted belief; in the model's units (Gaussian densities), so comparable
  /// between cells and beliefs for one observation rather than between observations.
  double log_evidence = 0.0;
  /// Whether some cell with mass explained the whole observation (FilterConfig::explain_sigmas).
  bool explained = true;
  /// The smallest, over the cells with mass, of the largest factor residual there.
  double best_residual_sigmas = 0.0;
  Recovery recovery = Recovery::kNone;
  std::vector<DroppedTerm> dropped_terms{};
  /// The factor the remaining log-likelihood was multiplied by (1 unless kTempered).
  double temper = 1.0;
  /// One line saying what was unexplained and what was done; empty when explained.
  std::string message{};
  int num_cells_evaluated = 0;
  int num_terms = 0;
  /// Mass the transition pushed off the grid (dropped before renormalizing).
  double transition_dropped_mass = 0.0;
  /// The share of the mass the push model moved (TransitionResult::pushed_mass).
  double transition_pushed_mass = 0.0;
  /// ContactMotion::kPush: no cell explained the observation after the transition, so it was
  /// weighed again on the prediction spread by sigma_unexplained_m (the fields above are that
  /// second weighing's); unexplained_before_widening_sigmas is the first one's best residual.
  bool widened = false;
  double unexplained_before_widening_sigmas = 0.0;
  /// Whether the belief moved to another grid: a lattice grown over where the mass lies and
  /// the transition can send it (FilterConfig::adaptive_grid), or a widened re-orientation grid.
  bool grid_changed = false;
  double adapt_ms = 0.0;  ///< Growing the lattice (FilterConfig::adaptive_grid).
  double transition_ms = 0.0;
  double observation_ms = 0.0;
};

/// What Filter::Update did to an AdaptiveBelief.
struct AdaptiveUpdateResult {
  /// The coarse lattice's update (its belief is the whole posterior, and its fields say
  /// whether the observation was explained and how it was recovered).
  UpdateResult coarse;
  /// The posterior on both lattices, the fine one re-fitted (AdaptiveBelief::Refit).
  belief::AdaptiveBelief belief;
  int fine_cells_evaluated = 0;
  double fine_ms = 0.0;  ///< The fine lattice's update.
};

/// The belief update SE(b, a, o)(s') ∝ Pr(o | s', a) Σ_s Pr(s' | s, a) b(s) (the paper,
/// section III-B), with the observation model of IV-A.1 and the transition model of IV-B.
///
/// - An infeasible observation (Observation::feasible false) leaves the belief unchanged.
/// - Goal and information WRTs: predict with the transition model, then weigh each cell with
///   mass by the likelihood, as the formula reads.
/// - Re-orientation WRTs: the contacts are sensed while grasping, before the object is
///   turned, so the likelihood is applied first (at the pre-turn poses) and the transition
///   after it.
/// - Unexplained observations (no cell with mass has all residuals ≤ explain_sigmas, e.g. a
///   contact 10 cm from every surface the belief allows, or on the table): first the factors
///   that no cell explains even on its own are dropped; if the rest is still unexplained
///   (factors each explainable, but by no single cell) it is tempered, multiplied by
///   β = (k²/2) / min_s Σ_t z_t(s)²/2 so that the best cell's misfit is that of a single
///   k-σ residual. Never NaN, never an empty belief; UpdateResult says what happened.
///   With TransitionModelConfig::contact_motion push (and sigma_unexplained_m > 0), an
///   unexplained observation of a goal or information WRT that touched is first weighed again
///   on the predicted belief spread by sigma_unexplained_m (UpdateResult::widened): the
///   object moved otherwise than predicted, and the belief widens rather than stay wrong.
///
/// Holds references to the hand, object, SDF and execution context (which must outlive it).
/// Immutable; Update may be called from several threads.
class Filter {
 public:
  /// The observation model runs on `context`.
  /// @throws tactex::Error as ObservationModel and TransitionModel, and when explain_sigmas
  /// is not > 0 or support_threshold is negative.
  Filter(const model::HandModel& hand, const model::ObjectModel& object,
         const geometry::SignedDistanceField& sdf, ExecutionContext& context,
         FilterConfig config = {});

  /// SE(b, a, o) for the action `wrt` parameterized at `at` that observed `observation`.
  /// @throws tactex::Error for a malformed observation (see ObservationModel::Evaluate).
  UpdateResult Update(const belief::Belief& belief, const model::Wrt& wrt,
                      const geometry::TablePose& at, const Observation& observation) const;

  /// The prior as the filter carries it: AdaptiveBelief::Refit of `prior` alone (a fine
  /// lattice when the prior is already narrow enough for one).
  belief::AdaptiveBelief Start(const belief::Belief& prior) const;

  /// SE on both lattices of an AdaptiveBelief (FilterConfig::adaptive_grid):
  /// - the coarse one as above, after its lattice grows (same cells) over where its mass lies
  ///   and where the transition can send it (belief::GrownGrid over RegionToCover grown by
  ///   TransitionModel::Reach), so that no mass is pushed off it;
  /// - the fine one with the same models on its own lattice (the transition's mass that
  ///   leaves it is the coarse one's to hold), kept only when it explains the observation or
  ///   the coarse one does not either, and dropped for re-orientation WRTs;
  /// - then AdaptiveBelief::Refit, θ kept at the coarse cells for a symmetric object.
  AdaptiveUpdateResult Update(const belief::AdaptiveBelief& belief, const model::Wrt& wrt,
                              const geometry::TablePose& at, const Observation& observation) const;

  const ObservationModel& observation_model() const { return observation_model_; }
  const TransitionModel& transition_model() const { return transition_model_; }
  const FilterConfig& config() const { return config_; }

 private:
  // The belief on a lattice grown over where its mass lies and where the transition can send
  // it (itself when the grid already covers that).
  belief::Belief Grow(const belief::Belief& belief, const model::Wrt& wrt,
                      const Observation& observation, UpdateResult* result) const;
  // The adaptive_grid config Refit uses for this object.
  belief::AdaptiveGridConfig RefitConfig() const;
  // SE(b, a, o) on one lattice, grown first when `grow` (and adaptive_grid.enabled).
  UpdateResult UpdateLattice(const belief::Belief& belief, const model::Wrt& wrt,
                             const geometry::TablePose& at, const Observation& observation,
                             bool grow) const;
  // Applies the likelihood to `prior`, filling the observation fields of `result`.
  belief::Belief Observe(const belief::Belief& prior, const Observation& observation,
                         UpdateResult* result) const;

  FilterConfig config_;
  ObservationModel observation_model_;
  TransitionModel transition_model_;
};

}  // namespace tactex::estimation
