#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tactex/estimation/observation.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"

namespace tactex::io {

/// `{"x": m, "y": m, "theta_deg": deg}` (DESIGN.md's stable keys).
nlohmann::json ToJson(const geometry::TablePose& pose);

/// One object's entry of `tactex objects --json`: name, symmetric, goal (wrt, tolerance),
/// wrts (name, kind, cost).
nlohmann::json ToJson(const model::ObjectModel& object);

/// The motions of an observation: `[{"motion", "stop", "contacts": [{"sensor", "kind",
/// "location", "normal" (null for a pad)}]}]`; sensor names come from the hand.
nlohmann::json MotionsToJson(const estimation::Observation& observation,
                             const model::HandModel& hand);

/// Writes `value` to `path` (pretty, with a trailing newline) through a temporary file
/// renamed into place, so a reader never sees half a file; "-" writes to stdout.
/// @throws tactex::Error when the file cannot be written.
void WriteJson(const nlohmann::json& value, const std::string& path);

}  // namespace tactex::io
