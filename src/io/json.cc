#include "tactex/io/json.h"

#include <fstream>
#include <iostream>

#include "tactex/common/error.h"

namespace tactex::io {
namespace {

nlohmann::json Vector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json ConfigurationToJson(const model::HandConfiguration& config) {
  const Eigen::Quaterniond q(config.hand_in_world.linear());
  return {{"palm_position", Vector(config.hand_in_world.translation())},
          {"palm_quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
          {"spread_deg", geometry::RadToDeg(config.spread_rad)},
          {"flex_deg",
           {geometry::RadToDeg(config.flex_rad[0]), geometry::RadToDeg(config.flex_rad[1]),
            geometry::RadToDeg(config.flex_rad[2])}}};
}

}  // namespace

nlohmann::json ToJson(const geometry::TablePose& pose) {
  return {{"x", pose.x_m}, {"y", pose.y_m}, {"theta_deg", geometry::RadToDeg(pose.theta_rad)}};
}

nlohmann::json ToJson(const model::ObjectModel& object) {
  nlohmann::json wrts = nlohmann::json::array();
  for (const model::Wrt& wrt : object.wrts) {
    wrts.push_back({{"name", wrt.name},
                    {"kind", std::string(model::WrtKindName(wrt.kind))},
                    {"cost", wrt.cost},
                    {"description", wrt.description}});
  }
  nlohmann::json tolerance = {{"x", object.goal_region.x_m}, {"y", object.goal_region.y_m}};
  tolerance["theta_deg"] = object.symmetric
                               ? nlohmann::json(nullptr)
                               : nlohmann::json(geometry::RadToDeg(object.goal_region.theta_rad));
  return {{"name", object.name},
          {"description", object.description},
          {"symmetric", object.symmetric},
          {"mass_kg", object.mass_kg},
          {"goal", {{"wrt", object.goal_wrt}, {"tolerance", tolerance}}},
          {"wrts", wrts}};
}

nlohmann::json MotionsToJson(const estimation::Observation& observation,
                             const model::HandModel& hand) {
  nlohmann::json motions = nlohmann::json::array();
  for (const estimation::MotionObservation& motion : observation.motions) {
    nlohmann::json contacts = nlohmann::json::array();
    for (const estimation::ContactReading& reading : motion.contacts) {
      const model::SensorInfo& sensor = hand.sensors().at(reading.sensor);
      contacts.push_back(
          {{"sensor", sensor.name},
           {"kind", reading.kind == model::SensorKind::kFingertip ? "fingertip" : "pad"},
           {"location", Vector(reading.location_world)},
           {"normal",
            reading.normal_measured ? Vector(reading.normal_world) : nlohmann::json(nullptr)},
           {"pad_axis", reading.kind == model::SensorKind::kPad ? Vector(reading.pad_axis_world)
                                                                : nlohmann::json(nullptr)}});
    }
    motions.push_back({{"motion", std::string(estimation::MotionName(motion.motion))},
                       {"stop", ConfigurationToJson(motion.stop)},
                       {"swept_samples", motion.swept_path.size()},
                       {"contacts", contacts},
                       {"felt", motion.felt}});
  }
  return motions;
}

nlohmann::json PriorToJson(const geometry::TablePose& mean, double sigma_x_m, double sigma_y_m,
                           double sigma_theta_rad) {
  return {
      {"mean", ToJson(mean)},
      {"sigma",
       {{"x", sigma_x_m}, {"y", sigma_y_m}, {"theta_deg", geometry::RadToDeg(sigma_theta_rad)}}}};
}

nlohmann::json ToJson(const std::vector<planning::CandidateScore>& candidates) {
  nlohmann::json out = nlohmann::json::array();
  for (const planning::CandidateScore& candidate : candidates) {
    out.push_back(
        {{"wrt", candidate.wrt},
         {"value", candidate.feasible ? nlohmann::json(candidate.value) : nlohmann::json(nullptr)},
         {"feasible", candidate.feasible},
         {"pruned", candidate.pruned},
         {"predicted_risk", candidate.predicted_risk ? nlohmann::json(*candidate.predicted_risk)
                                                     : nlohmann::json(nullptr)}});
  }
  return out;
}

nlohmann::json ToJson(const planning::InformativenessReport& report) {
  const auto axes = [](const std::array<planning::AxisVerdict, 3>& verdicts) {
    nlohmann::json out = nlohmann::json::array();
    constexpr const char* kNames[3] = {"x", "y", "theta"};
    for (const planning::AxisVerdict& v : verdicts) {
      const bool angle = v.axis == 2;
      out.push_back({{"axis", kNames[v.axis]},
                     {"informative", v.informative},
                     {"failures", v.failures},
                     {angle ? "min_failing_offset_deg" : "min_failing_offset_m",
                      angle ? geometry::RadToDeg(v.min_failing_offset) : v.min_failing_offset},
                     {angle ? "max_failing_offset_deg" : "max_failing_offset_m",
                      angle ? geometry::RadToDeg(v.max_failing_offset) : v.max_failing_offset}});
    }
    return out;
  };
  nlohmann::json wrts = nlohmann::json::array();
  for (const planning::WrtInformativeness& w : report.wrts) {
    wrts.push_back({{"name", w.wrt},
                    {"kind", std::string(model::WrtKindName(w.kind))},
                    {"failures", w.failures},
                    {"repairs", w.repairs}});
  }
  return {{"object", report.object},
          {"goal_wrt", report.goal_wrt},
          {"threshold", report.threshold},
          {"pairs", report.pairs},
          {"goal",
           {{"sufficient", report.goal_sufficient},
            {"failures", report.goal_failures},
            {"axes", axes(report.goal_axes)}}},
          {"set",
           {{"sufficient", report.set_sufficient},
            {"failures", report.set_failures},
            {"axes", axes(report.set_axes)}}},
          {"wrts", wrts}};
}

void WriteJson(const nlohmann::json& value, const std::string& path) {
  const std::string text = value.dump(2) + "\n";
  if (path == "-") {
    std::cout << text << std::flush;
    return;
  }
  const std::filesystem::path target(path);
  const std::filesystem::path temporary = target.string() + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) TACTEX_THROW(path << ": cannot write the JSON file");
    out << text;
    out.flush();
    if (!out) TACTEX_THROW(path << ": writing the JSON file failed");
  }
  std::error_code error;
  std::filesystem::rename(temporary, target, error);
  if (error) TACTEX_THROW(path << ": cannot move the JSON file into place: " << error.message());
}

}  // namespace tactex::io
