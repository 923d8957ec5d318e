#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tactex/estimation/observation.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"
#include "tactex/planning/diagnostics.h"
#include "tactex/planning/policy.h"

namespace tactex::io {

/// `{"x": m, "y": m, "theta_deg": deg}` (docs/architecture.md, "Stable JSON keys").
nlohmann::json ToJson(const geometry::TablePose& pose);

/// One object's entry of `tactex objects --json`: name, symmetric, goal (wrt, tolerance),
/// wrts (name, kind, cost).
nlohmann::json ToJson(const model::ObjectModel& object);

/// The motions of an observation: `[{"motion", "stop", "contacts": [{"sensor", "kind",
/// "location", "normal" (null for a pad)}]}]`; sensor names come from the hand.
nlohmann::json MotionsToJson(const estimation::Observation& observation,
                             const model::HandModel& hand);

/// A prior over the object's pose: `{"mean": pose, "sigma": {"x": m, "y": m, "theta_deg"}}`.
nlohmann::json PriorToJson(const geometry::TablePose& mean, double sigma_x_m, double sigma_y_m,
                           double sigma_theta_rad);

/// A search's values per WRT: `[{"wrt", "value" (null when infeasible), "feasible",
/// "pruned"}]`.
nlohmann::json ToJson(const std::vector<planning::CandidateScore>& candidates);

/// `tactex diagnose --json`: object, goal_wrt, threshold, pairs, goal and set {sufficient,
/// failures, axes [{axis, informative, failures, min/max_failing_offset_m|_deg}]}, wrts
/// [{name, kind, failures, repairs}].
nlohmann::json ToJson(const planning::InformativenessReport& report);

/// Writes `value` to `path` (pretty, with a trailing newline) through a temporary file
/// renamed into place, so a reader never sees half a file; "-" writes to stdout.
/// @throws tactex::Error when the file cannot be written.
void WriteJson(const nlohmann::json& value, const std::string& path);

}  // namespace tactex::io
