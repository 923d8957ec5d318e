#pragma once

#include <array>
#include <string>
#include <vector>

#include "tactex/common/execution_context.h"
#include "tactex/estimation/geometric_simulator.h"
#include "tactex/geometry/signed_distance_field.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"
#include "tactex/planning/nominal_observations.h"

namespace tactex::planning {

/// Parameters of the informativeness diagnostics (the paper, section III-D).
struct DiagnosticsConfig {
  /// The pose pairs examined: the true pose k at the identity (every pair is such a pair
  /// seen from k, since observations depend only on relative poses) and the other pose j on
  /// a grid of offsets with this many cells per axis (odd, so that 0 is one)...
  std::array<int, 3> counts = {13, 13, 13};
  /// ... spanning this many goal tolerances either side along each axis (θ spans nothing
  /// for a rotationally symmetric object, whose goal and observations ignore it).
  double span_tolerances = 3.0;
  /// A WRT tells j from k when I ≤ this (I = 1 means the observation distributions are
  /// the same; the paper's condition is I ≠ 1).
  double informative_below = 0.99;
  estimation::GeometricSimulatorOptions world;
  int num_threads = 2;

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(TACTEX_NVP(counts));
    a->Visit(TACTEX_NVP(span_tolerances));
    a->Visit(TACTEX_NVP(informative_below));
    a->Visit(TACTEX_NVP(world));
    a->Visit(TACTEX_NVP_PERFORMANCE(num_threads));
  }
  /// Counts odd and >= 1, informative_below in (0, 1], span_tolerances finite and > 0,
  /// num_threads >= 1; otherwise false, with the first field that is not in `error`.
  bool IsValid(std::string* error) const;
};

/// I = ∫ sqrt(f_a(o) f_b(o)) do, the Bhattacharyya coefficient of the observation
/// distributions around two nominal contact observations under the estimator's sensor model
/// (independent Gaussians on each contact's location and normal angle, σl and σn by the
/// sensor's kind, ObservationModelConfig's defaults; the normal's outlier component is left
/// out): exp(−Σ (|Δl|²/σl² + ∠²/σn²) / 8) when both observations have the same contacts
/// (the same motions and sensors), 0 when they do not (the model has no missed or false
/// contacts), 1 between two observations without contacts. Two stops the wrist felt add
/// |Δ palm|²/σf² (σf: ObservationModelConfig's default sigma_felt_m).
double Informativeness(const NominalObservation& a, const NominalObservation& b,
                       const model::HandModel& hand);

/// How one WRT fares along one axis: the offsets of j from k along that axis alone, and
/// the informativeness of the action at k (I^k_jk) and at j (I^j_jk) at each.
struct AxisProfile {
  int axis = 0;                 ///< 0 x, 1 y, 2 θ.
  std::vector<double> offsets;  ///< Metres or radians.
  std::vector<bool> outside_goal;
  std::vector<double> at_true;   ///< I^k_jk.
  std::vector<double> at_other;  ///< I^j_jk.
};

/// One WRT's part in condition (1).
struct WrtInformativeness {
  std::string wrt;
  model::WrtKind kind = model::WrtKind::kInfo;
  /// Pairs (j outside k's goal set) this WRT alone leaves undistinguished: I^j or I^k above
  /// the threshold.
  int failures = 0;
  /// Of the goal WRT's failures, how many adding this WRT to the goal repairs (0 for the goal).
  int repairs = 0;
  std::array<AxisProfile, 3> axes;
};

/// Along one axis, whether a set of WRTs satisfies condition (1) for offsets along it alone.
struct AxisVerdict {
  int axis = 0;
  bool informative = true;
  int failures = 0;                 ///< Failing offsets along this axis alone.
  double min_failing_offset = 0.0;  ///< Smallest and largest |offset| that fails (m or rad).
  double max_failing_offset = 0.0;
};

/// Whether the goal WRT alone, and the whole set, satisfy condition (1) of III-D (with the
/// goal-set weakening of III-D.2 and the multiple-WRT form of III-D.4): for every pose j
/// outside the goal set of the true pose k, some WRT executed at j tells j from k
/// (I^j_jk < 1) and some WRT executed at k does (I^k_jk < 1).
struct InformativenessReport {
  std::string object;
  std::string goal_wrt;
  double threshold = 0.99;
  int pairs = 0;  ///< Pairs examined with j outside k's goal set.
  bool goal_sufficient = false;
  int goal_failures = 0;
  std::array<AxisVerdict, 3> goal_axes;
  bool set_sufficient = false;
  int set_failures = 0;
  std::array<AxisVerdict, 3> set_axes;
  std::vector<WrtInformativeness> wrts;  ///< In the object's order.
  double elapsed_ms = 0.0;
};

/// Computes the report from nominal observations of every WRT at the examined offsets
/// (GeometricSimulator: the estimator's own models), on config.num_threads threads of
/// `context`, or of a context of its own for the call when none is given. Deterministic.
/// @throws tactex::Error for an even or non-positive count, a threshold outside (0, 1], or
/// an object without a goal WRT.
InformativenessReport DiagnoseInformativeness(const model::HandModel& hand,
                                              const model::ObjectModel& object,
                                              const geometry::SignedDistanceField& sdf,
                                              const DiagnosticsConfig& config = {},
                                              ExecutionContext* context = nullptr);

/// The report in words and numbers, for `tactex diagnose`: whether the goal WRT alone
/// satisfies condition (1), along which axes it fails and by how much, which WRTs repair it,
/// whether the whole set suffices, and each WRT's I along each axis.
std::string ToText(const InformativenessReport& report);

}  // namespace tactex::planning
