#include "commands.h"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "paths.h"
#include "tactex/common/error.h"
#include "tactex/common/execution_context.h"
#include "tactex/estimation/observation_model.h"
#include "tactex/experiment/episode.h"
#include "tactex/experiment/object_check.h"
#include "tactex/experiment/push_survey.h"
#include "tactex/io/json.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"
#include "tactex/planning/diagnostics.h"
#include "tactex/world/simulated_world.h"

namespace tactex::cli {
namespace {

using geometry::RadToDeg;

std::string FormatPoint(const Eigen::Vector3d& p) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "(%.3f, %.3f, %.3f)", p.x(), p.y(), p.z());
  return buffer;
}

// Each reading's distance to the surface and normal error at `truth` (the contact factor's
// d_l and d_n), when `model` is given.
std::string ResidualsText(const estimation::ObservationModel* model,
                          const geometry::TablePose& truth,
                          const estimation::ContactReading& reading) {
  if (model == nullptr) return "";
  const estimation::ContactResiduals r = model->ContactResidualsAt(truth, reading);
  char text[96];
  std::snprintf(text, sizeof text, "; at the true pose %.1f mm off the surface",
                1000 * r.distance_m);
  std::string result = text;
  if (reading.normal_measured) {
    std::snprintf(text, sizeof text, ", normal %.0f deg off", RadToDeg(r.angle_rad));
    result += text;
  }
  return result;
}

void PrintObservation(const estimation::Observation& observation, const model::HandModel& hand,
                      double max_flex_rad, const estimation::ObservationModel* model = nullptr,
                      const geometry::TablePose& truth = {}) {
  for (const estimation::MotionObservation& motion : observation.motions) {
    const std::string name(estimation::MotionName(motion.motion));
    std::printf("  %-8s ", name.c_str());
    if (motion.motion == estimation::Motion::kArm) {
      std::printf("stopped with the palm at %s m",
                  FormatPoint(motion.stop.hand_in_world.translation()).c_str());
    } else {
      const double flex = motion.stop.flex_rad[static_cast<int>(motion.motion) - 1];
      std::printf("%s at flexion %.0f deg",
                  flex >= max_flex_rad - 0.03 ? "closed fully" : "stopped", RadToDeg(flex));
    }
    if (motion.felt) {
      std::printf(", felt at the wrist (no tactile reading)\n");
      continue;
    }
    if (motion.contacts.empty()) {
      std::printf(", no contact\n");
      continue;
    }
    std::printf("\n");
    for (const estimation::ContactReading& reading : motion.contacts) {
      const model::SensorInfo& sensor = hand.sensors().at(reading.sensor);
      if (reading.normal_measured) {
        std::printf("           %-14s fingertip at %s, normal %s%s\n", sensor.name.c_str(),
                    FormatPoint(reading.location_world).c_str(),
                    FormatPoint(reading.normal_world).c_str(),
                    ResidualsText(model, truth, reading).c_str());
      } else {
        std::printf("           %-14s pad, centre at %s%s\n", sensor.name.c_str(),
                    FormatPoint(reading.location_world).c_str(),
                    ResidualsText(model, truth, reading).c_str());
      }
    }
  }
}

// Per reading, d_l and d_n at `truth`: what the contact factor would find at the true pose.
nlohmann::json ResidualsJson(const estimation::ObservationModel& model,
                             const geometry::TablePose& truth,
                             const estimation::Observation& observation) {
  nlohmann::json list = nlohmann::json::array();
  for (const estimation::MotionObservation& motion : observation.motions) {
    for (const estimation::ContactReading& reading : motion.contacts) {
      const estimation::ContactResiduals r = model.ContactResidualsAt(truth, reading);
      list.push_back({{"motion", estimation::MotionName(motion.motion)},
                      {"sensor", model.hand().sensors().at(reading.sensor).name},
                      {"kind", reading.normal_measured ? "fingertip" : "pad"},
                      {"distance_m", r.distance_m},
                      {"normal_error_rad", r.angle_rad}});
    }
  }
  return list;
}

}  // namespace

int RunObjects(const ObjectsOptions& options) {
  const model::ObjectLibrary library = OpenLibrary(options.extra_roots);
  if (options.pushes < 0) TACTEX_THROW("--pushes must be >= 0, got " << options.pushes);
  if (options.pushes > 0 && !options.check) TACTEX_THROW("--pushes needs --check");
  std::vector<std::string> names = library.names();
  if (options.object) {
    library.Load(*options.object);  // An unknown name is refused with the valid ones.
    names = {*options.object};
  }
  std::optional<model::HandModel> hand;
  if (options.check) hand = LoadHand();
  nlohmann::json list = nlohmann::json::array();
  for (const std::string& name : names) {
    const model::ObjectModel object = library.Load(name);
    list.push_back(io::ToJson(object));
    if (options.check) {
      experiment::ObjectCheckOptions check;
      check.push_aims = options.pushes;
      nlohmann::json warnings = nlohmann::json::array();
      const std::vector<experiment::ObjectWarning> found =
          experiment::CheckObject(object, *hand, check);
      for (const experiment::ObjectWarning& w : found) {
        warnings.push_back(
            {{"kind", std::string(experiment::ObjectWarningKindName(w.kind))},
             {"wrt", w.wrt.empty() ? nlohmann::json(nullptr) : nlohmann::json(w.wrt)},
             {"message", w.message}});
      }
      list.back()["warnings"] = warnings;
      if (options.json_path) continue;
      std::printf("%s: %s\n", object.name.c_str(),
                  found.empty()
                      ? "no warnings"
                      : (std::to_string(found.size()) + " warning" + (found.size() == 1 ? "" : "s"))
                            .c_str());
      for (const experiment::ObjectWarning& w : found) {
        std::printf("  %-9s %s%s%s\n",
                    std::string(experiment::ObjectWarningKindName(w.kind)).c_str(), w.wrt.c_str(),
                    w.wrt.empty() ? "" : ": ", w.message.c_str());
      }
      continue;
    }
    if (options.json_path) continue;
    const model::GoalRegion& goal = object.goal_region;
    std::printf("%s — %s\n", object.name.c_str(), object.description.c_str());
    if (object.symmetric) {
      std::printf("  goal: %s, tolerance x ±%.3g mm, y ±%.3g mm, theta ignored (symmetric)\n",
                  object.goal_wrt.c_str(), 1000 * goal.x_m, 1000 * goal.y_m);
    } else {
      std::printf("  goal: %s, tolerance x ±%.3g mm, y ±%.3g mm, theta ±%.3g deg\n",
                  object.goal_wrt.c_str(), 1000 * goal.x_m, 1000 * goal.y_m,
                  RadToDeg(goal.theta_rad));
    }
    for (const model::Wrt& wrt : object.wrts) {
      std::printf("  %-10s %-8s cost %.1f  %s\n", wrt.name.c_str(),
                  std::string(model::WrtKindName(wrt.kind)).c_str(), wrt.cost,
                  wrt.description.c_str());
    }
  }
  if (options.json_path) io::WriteJson(list, *options.json_path);
  return 0;
}

int RunSimulate(const SimulateOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const model::ObjectLibrary library = OpenLibrary(options.extra_roots);
  const model::ObjectModel object = library.Load(options.object);
  const model::Wrt& wrt = object.FindWrt(options.wrt);
  const model::HandModel hand = LoadHand();
  const geometry::TablePose at = options.at.value_or(options.true_pose);

  experiment::EpisodeConfig config;
  config.world_kind = world::ParseWorldKind(options.world);
  config.SetWristSensing(ParseWristSensing(options.wrist));
  ApplyWorldOptionFlags(options.world_options, &config);
  // The geometric world touches the estimator's own geometry, and the readings are compared
  // with it at the true pose (the observation model's d_l and d_n) in either world.
  const geometry::SignedDistanceField sdf = experiment::LoadObjectSdf(object, CacheDir());
  ExecutionContext context;
  const estimation::ObservationModel model(hand, object, sdf, context);
  const std::unique_ptr<world::SimulatedWorld> world =
      experiment::MakeWorld(config, object, hand, &sdf, options.true_pose, options.seed);
  const geometry::TablePose settled = world->TruePose();
  estimation::Observation observation;
  world::GraspOutcome outcome;
  if (options.lift) {
    outcome = world->GraspAndLift(wrt, at);
    observation = outcome.observation;
  } else {
    observation = world->Execute(wrt, at);
  }
  const world::ActionTruth& truth = world->last_truth();
  const bool in_goal = experiment::InGoal(object, truth, at, observation.feasible);
  const geometry::TablePose moved{
      truth.object_after.x_m - truth.object_before.x_m,
      truth.object_after.y_m - truth.object_before.y_m,
      geometry::WrapAngle(truth.object_after.theta_rad - truth.object_before.theta_rad)};
  const double wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  nlohmann::json result = {
      {"object", object.name},
      {"wrt", wrt.name},
      {"seed", options.seed},
      {"world", options.world},
      {"wrist", options.wrist},
      {"true_pose", io::ToJson(options.true_pose)},
      {"at", io::ToJson(at)},
      {"feasible", observation.feasible},
      {"motions", io::MotionsToJson(observation, hand)},
      {"contact_residuals", ResidualsJson(model, truth.object_after, observation)},
      {"object_moved", io::ToJson(moved)},
      {"object_after", io::ToJson(truth.object_after)},
      {"object_toppled", truth.object_toppled},
      {"unsensed_contact_steps", truth.unsensed_contacts},
      {"sim_seconds", truth.sim_seconds},
      {"wall_ms", wall_ms}};
  if (!observation.feasible) result["infeasible_reason"] = observation.infeasible_reason;
  if (options.lift) {
    result["outcome"] = {{"in_goal", in_goal}, {"lifted", outcome.lifted}};
  }

  if (options.json_path) {
    io::WriteJson(result, *options.json_path);
    if (*options.json_path == "-") return 0;
  }
  std::printf("%s: WRT '%s' aimed at %s; object truly at %s\n", object.name.c_str(),
              wrt.name.c_str(), at.ToString().c_str(), settled.ToString().c_str());
  if (!observation.feasible) {
    std::printf("  infeasible: %s\n", observation.infeasible_reason.c_str());
    return 0;
  }
  PrintObservation(observation, hand, hand.max_flex_rad(), &model, truth.object_after);
  // A grasp's motion and topple are judged once the hand has closed, before the lift; the
  // drop after it is not the grasp's doing.
  std::printf("  object moved%s by dx=%+.1f mm, dy=%+.1f mm, dtheta=%+.1f deg%s\n",
              options.lift ? " (by the grasp, before the lift)" : "", 1000 * moved.x_m,
              1000 * moved.y_m, RadToDeg(moved.theta_rad),
              truth.object_toppled ? " and toppled over" : "");
  if (truth.unsensed_contacts > 0) {
    if (config.world_kind == world::WorldKind::kMujoco) {
      std::printf("  the hand touched the object on unsensed surfaces for %.0f ms\n",
                  1000.0 * truth.unsensed_contacts * config.world.timestep_s);
    } else {
      std::printf("  unsensed surfaces stopped %d motion%s\n", truth.unsensed_contacts,
                  truth.unsensed_contacts == 1 ? "" : "s");
    }
  }
  if (options.lift) {
    std::printf("  grasp: %s the goal region; the object %s\n", in_goal ? "inside" : "outside",
                outcome.lifted ? "came up with the hand (lifted)" : "was not lifted");
  }
  std::printf("  (%.1f s simulated in %.0f ms)\n", truth.sim_seconds, wall_ms);
  return 0;
}

int RunPushes(const PushesOptions& options) {
  const model::ObjectLibrary library = OpenLibrary(options.extra_roots);
  const model::ObjectModel object = library.Load(options.object);
  std::vector<const model::Wrt*> wrts;
  for (const std::string& name : options.wrts) wrts.push_back(&object.FindWrt(name));
  if (wrts.empty()) {
    for (const model::Wrt& wrt : object.wrts) wrts.push_back(&wrt);
  }
  const model::HandModel hand = LoadHand();
  experiment::PushSurveyConfig config;
  config.episode.uncertainty = experiment::Uncertainty::Parse(options.uncertainty);
  config.episode.world_kind = world::ParseWorldKind(options.world);
  config.episode.SetWristSensing(ParseWristSensing(options.wrist));
  ApplyWorldOptionFlags(options.world_options, &config.episode);
  config.aims = options.aims;
  config.seed = options.seed;
  std::optional<geometry::SignedDistanceField> sdf;
  if (config.episode.world_kind == world::WorldKind::kGeometric)
    sdf = experiment::LoadObjectSdf(object, CacheDir());
  const experiment::PushThreshold& threshold = config.threshold;

  if (!options.json_path || *options.json_path != "-") {
    std::printf("%s: %d aims per WRT at the prior's mean, the object drawn from the %s prior "
                "(seed %llu, %s, wrist sensor %s); a push moves it more than %.0f mm or %.0f deg\n",
                object.name.c_str(), config.aims, options.uncertainty.c_str(),
                static_cast<unsigned long long>(config.seed), options.world.c_str(),
                options.wrist.c_str(),
                1000 * threshold.distance_m, RadToDeg(threshold.angle_rad));
    std::printf("  %-14s %8s %8s %5s %7s %7s %9s %8s %12s %9s %9s   %s\n", "wrt", "feasible",
                "touched", "felt", "pushed", "unfelt", "unsensed", "toppled", "median push",
                "max push", "max turn", "pushes by phase");
  }
  nlohmann::json surveys = nlohmann::json::array();
  for (const model::Wrt* wrt : wrts) {
    const std::vector<experiment::PushSample> samples =
        experiment::SurveyPushes(object, hand, sdf ? &*sdf : nullptr, *wrt, config);
    const experiment::PushSummary summary = experiment::Summarize(samples);
    nlohmann::json phases = nlohmann::json::object();
    std::string by_phase;
    for (int phase = 0; phase < experiment::kNumPushPhases; ++phase) {
      const std::string name(experiment::PushPhaseName(static_cast<experiment::PushPhase>(phase)));
      phases[name] = summary.pushed_in_phase[phase];
      by_phase += (by_phase.empty() ? "" : " ") + name + " " +
                  std::to_string(summary.pushed_in_phase[phase]);
    }
    nlohmann::json aims = nlohmann::json::array();
    for (const experiment::PushSample& sample : samples) {
      aims.push_back({{"true_pose", io::ToJson(sample.true_pose)},
                      {"feasible", sample.feasible},
                      {"sensed_contacts", sample.sensed_contacts},
                      {"felt", sample.felt},
                      {"unsensed_contact_steps", sample.unsensed_contacts},
                      {"object_moved", io::ToJson(sample.moved)},
                      {"object_toppled", sample.toppled},
                      {"pushed", sample.pushed},
                      {"phase", sample.phase ? nlohmann::json(std::string(
                                                   experiment::PushPhaseName(*sample.phase)))
                                             : nlohmann::json(nullptr)}});
    }
    surveys.push_back({{"wrt", wrt->name},
                       {"aims", summary.aims},
                       {"feasible", summary.feasible},
                       {"touched", summary.touched},
                       {"felt", summary.felt},
                       {"pushed", summary.pushed},
                       {"pushed_unfelt", summary.pushed_unfelt},
                       {"pushed_unsensed", summary.pushed_unsensed},
                       {"toppled", summary.toppled},
                       {"pushed_by_phase", phases},
                       {"median_push_m", summary.median_push_m},
                       {"max_push_m", summary.max_push_m},
                       {"max_turn_deg", RadToDeg(summary.max_turn_rad)},
                       {"samples", aims}});
    if (!options.json_path || *options.json_path != "-") {
      std::printf("  %-14s %8d %8d %5d %7d %7d %9d %8d %9.1f mm %6.1f mm %5.1f deg   %s\n",
                  wrt->name.c_str(), summary.feasible, summary.touched, summary.felt,
                  summary.pushed,
                  summary.pushed_unfelt, summary.pushed_unsensed, summary.toppled,
                  1000 * summary.median_push_m, 1000 * summary.max_push_m,
                  RadToDeg(summary.max_turn_rad), by_phase.c_str());
      std::fflush(stdout);
    }
  }
  if (options.json_path) {
    io::WriteJson({{"object", object.name},
                   {"uncertainty", options.uncertainty},
                   {"seed", config.seed},
                   {"world", options.world},
                   {"wrist", options.wrist},
                   {"push_distance_m", threshold.distance_m},
                   {"push_angle_deg", RadToDeg(threshold.angle_rad)},
                   {"wrts", surveys}},
                  *options.json_path);
  }
  return 0;
}

nlohmann::json ParseOptionSettings(const std::vector<std::string>& settings) {
  nlohmann::json options = nlohmann::json::object();
  for (const std::string& setting : settings) {
    const size_t equals = setting.find('=');
    if (equals == std::string::npos) {
      constexpr const char* kExample = "a field's dotted path, e.g. wrist.force_threshold_n=5";
      TACTEX_THROW("expected KEY=VALUE (" << kExample << "), got '" << setting << "'");
    }
    const std::string key = setting.substr(0, equals);
    const std::string text = setting.substr(equals + 1);
    nlohmann::json* node = &options;
    size_t begin = 0;
    while (true) {
      const size_t dot = key.find('.', begin);
      const std::string part = key.substr(begin, dot == std::string::npos ? dot : dot - begin);
      if (part.empty()) TACTEX_THROW("'" << key << "' is not a field's dotted path");
      if (dot == std::string::npos) {
        const nlohmann::json value = nlohmann::json::parse(text, nullptr, false);
        (*node)[part] = value.is_discarded() ? nlohmann::json(text) : value;
        break;
      }
      node = &(*node)[part];
      if (!node->is_object()) *node = nlohmann::json::object();
      begin = dot + 1;
    }
  }
  return options;
}

void ApplyWorldOptionFlags(const std::vector<std::string>& settings,
                           experiment::EpisodeConfig* config) {
  nlohmann::json overrides;
  try {
    overrides = ParseOptionSettings(settings);
  } catch (const Error& e) {
    TACTEX_THROW("--world-option: " << e.what());
  }
  experiment::ApplyCheckedWorldOptions(overrides, "--world-option", config);
}

void ApplyModelOptionFlags(const std::vector<std::string>& estimator_settings,
                           const std::vector<std::string>& planner_settings,
                           experiment::EpisodeConfig* config) {
  const auto parse = [](const std::vector<std::string>& settings, std::string_view flag) {
    try {
      return ParseOptionSettings(settings);
    } catch (const Error& e) {
      TACTEX_THROW(flag << ": " << e.what());
    }
  };
  experiment::ApplyCheckedEstimatorOptions(parse(estimator_settings, "--estimator-option"),
                                           "--estimator-option", config);
  experiment::ApplyCheckedPlannerOptions(parse(planner_settings, "--planner-option"),
                                         "--planner-option", config);
}

bool ParseWristSensing(const std::string& text) {
  if (text == "on") return true;
  if (text == "off") return false;
  TACTEX_THROW("unknown wrist '" << text << "'; valid: on, off");
}

bool ParseBeliefKind(const std::string& text) {
  if (text == "adaptive") return true;
  if (text == "fixed") return false;
  TACTEX_THROW("unknown belief '" << text << "'; valid: adaptive, fixed");
}

bool ParsePadContact(const std::string& text) {
  if (text == "face") return true;
  if (text == "centre") return false;
  TACTEX_THROW("unknown pad contact '" << text << "'; valid: centre, face");
}

estimation::ContactMotion ParseContactMotion(const std::string& text) {
  // The names TransitionModelConfig's contact_motion is written with (EnumNames).
  if (const auto motion = EnumFromName<estimation::ContactMotion>(text)) return *motion;
  TACTEX_THROW("unknown contact motion '" << text << "'; valid: bump, push");
}

int RunEpisode(const EpisodeOptions& options) {
  experiment::EpisodeConfig config;
  config.strategy = planning::ParseStrategy(options.strategy);
  config.depth = options.depth;
  config.uncertainty = experiment::Uncertainty::Parse(options.uncertainty);
  config.target_success = options.target_success;
  config.seed = options.seed;
  config.world_kind = world::ParseWorldKind(options.world);
  config.filter.adaptive_grid.enabled = ParseBeliefKind(options.belief);
  config.aim = ParseAimRule(options.aim);
  config.filter.transition.contact_motion = ParseContactMotion(options.contact_motion);
  config.lookahead.nominal_noise_ratio = options.nominal_noise;
  config.filter.observation.pad_contact_on_face = ParsePadContact(options.pad_contact);
  config.SetWristSensing(ParseWristSensing(options.wrist));
  ApplyWorldOptionFlags(options.world_options, &config);
  ApplyModelOptionFlags(options.estimator_options, options.planner_options, &config);
  const model::ObjectLibrary library = OpenLibrary(options.extra_roots);
  const model::ObjectModel object = library.Load(options.object);
  const model::HandModel hand = LoadHand();
  bool cached = false;
  const auto sdf_start = std::chrono::steady_clock::now();
  const geometry::SignedDistanceField sdf = experiment::LoadObjectSdf(object, CacheDir(), &cached);
  const double sdf_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - sdf_start)
          .count();
  // The threads of the episode's filter and search (one verb runs per process).
  ExecutionContext context;
  const experiment::EpisodeRunner runner(object, hand, sdf, CacheDir(), context);
  // Run compiles the planner's tables on first use, inside its compile_ms and wall_ms.
  const experiment::EpisodeResult result =
      runner.Run(config, options.record_view ? experiment::EpisodeRecord::kView
                                             : experiment::EpisodeRecord::kSummary);
  std::string planner_note;
  if (config.strategy == planning::Strategy::kRrgInfo ||
      config.strategy == planning::Strategy::kRrgInfoEntropy) {
    const planning::CompiledModel& compiled = runner.Compiled(config);  // held since Run
    char note[160];
    std::snprintf(note, sizeof(note),
                  compiled.loaded_from_cache
                      ? "planner tables read from the cache (%.1f MB, %.0f ms)\n"
                      : "compiled the planner's tables (%.1f MB, %.0f ms; cached for next time)\n",
                  static_cast<double>(compiled.file_bytes) / 1e6,
                  compiled.loaded_from_cache ? compiled.load_ms : compiled.compile_ms);
    planner_note = note;
  }

  if (options.json_path) {
    nlohmann::json json = experiment::ToJson(result);
    json["sdf_ms"] = sdf_ms;
    io::WriteJson(json, *options.json_path);
    if (*options.json_path == "-") {
      if (!result.diverged.empty()) TACTEX_THROW(result.diverged);
      return 0;
    }
  }
  const experiment::Uncertainty& u = config.uncertainty;
  std::printf("%s, %s, seed %llu, %s world: prior at %s with sigma %.1f cm, %.1f cm, %.0f deg\n",
              object.name.c_str(), options.strategy.c_str(),
              static_cast<unsigned long long>(config.seed), options.world.c_str(),
              config.prior_mean.ToString().c_str(), 100 * u.sigma_x_m, 100 * u.sigma_y_m,
              RadToDeg(u.sigma_theta_rad));
  std::printf("true pose %s; target success %.0f%% (risk threshold %.2f)%s\n",
              result.true_pose.ToString().c_str(), 100 * config.target_success,
              1 - config.target_success,
              cached ? "" : "; built the object's distance field (cached for next time)");
  std::printf("%s", planner_note.c_str());
  std::printf("%-4s %-10s %-26s %-8s %-26s %6s %7s %8s %8s\n", "step", "wrt",
              "aimed at (m, m, deg)", "contacts", "MAP after (m, m, deg)", "risk", "entropy",
              "select", "update");
  for (size_t i = 0; i < result.steps.size(); ++i) {
    const experiment::EpisodeStep& step = result.steps[i];
    char at[40], map[40];
    std::snprintf(at, sizeof(at), "%+.3f %+.3f %+6.1f", step.at.x_m, step.at.y_m,
                  RadToDeg(step.at.theta_rad));
    std::snprintf(map, sizeof(map), "%+.3f %+.3f %+6.1f", step.map.x_m, step.map.y_m,
                  RadToDeg(step.map.theta_rad));
    // A stop the wrist felt is marked "+felt" beside the tactile readings.
    const std::string contacts = std::to_string(step.num_contacts) + (step.felt ? "+felt" : "");
    std::printf("%-4zu %-10s %-26s %-8s %-26s %6.3f %7.2f %6.1fms %6.1fms%s%s\n", i + 1,
                step.final_grasp ? "grasp+lift" : step.wrt.c_str(), at, contacts.c_str(),
                step.final_grasp ? "-" : map, step.risk, step.entropy, step.select_ms,
                step.update_ms, step.feasible ? "" : "  (infeasible)",
                step.explained ? "" : ("  (unexplained: " + step.recovery + ")").c_str());
    if (!step.candidates.empty()) {
      std::string values;
      for (const planning::CandidateScore& candidate : step.candidates) {
        char value[64];
        if (!candidate.feasible) {
          std::snprintf(value, sizeof(value), "%s infeasible", candidate.wrt.c_str());
        } else {
          std::snprintf(value, sizeof(value), "%s %s%.3f", candidate.wrt.c_str(),
                        candidate.pruned ? ">=" : "", candidate.value);
        }
        values += (values.empty() ? "" : ", ") + std::string(value);
      }
      std::string predicted;
      if (step.predicted_risk) {
        char text[48];
        std::snprintf(text, sizeof(text), "; predicted risk %.3f", *step.predicted_risk);
        predicted = text;
      }
      std::printf("     values: %s (%d nodes%s)\n", values.c_str(), step.nodes_expanded,
                  predicted.c_str());
    }
  }
  // A diverged simulation is no result: the steps before it are shown, then the error.
  if (!result.diverged.empty()) {
    std::fflush(stdout);
    TACTEX_THROW(result.diverged);
  }
  std::printf("outcome: %s the goal region, %s, %d action%s (%.1f s)\n",
              result.in_goal ? "inside" : "outside", result.lifted ? "lifted" : "not lifted",
              result.actions, result.actions == 1 ? "" : "s", result.wall_ms / 1000.0);
  std::printf("%s\n", result.success ? "SUCCESS: the final grasp was in the goal region"
                                     : "FAILURE: the final grasp was outside the goal region");
  return 0;
}

int RunDiagnose(const DiagnoseOptions& options) {
  const model::ObjectLibrary library = OpenLibrary(options.extra_roots);
  const model::ObjectModel object = library.Load(options.object);
  const model::HandModel hand = LoadHand();
  const geometry::SignedDistanceField sdf = experiment::LoadObjectSdf(object, CacheDir());
  const planning::InformativenessReport report =
      planning::DiagnoseInformativeness(hand, object, sdf);
  if (options.json_path) {
    const nlohmann::json json = io::ToJson(report);
    io::WriteJson(json, *options.json_path);
    if (*options.json_path == "-") return 0;
  }
  std::printf("%s", planning::ToText(report).c_str());
  return 0;
}

}  // namespace tactex::cli
