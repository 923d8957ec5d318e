#include "tactex/experiment/episode.h"

#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <string>

#include "tactex/belief/belief.h"
#include "tactex/common/config_check.h"
#include "tactex/common/error.h"
#include "tactex/io/config_json.h"
#include "tactex/io/json.h"
#include "tactex/planning/info_policy.h"
#include "tactex/planning/risk.h"

namespace tactex::experiment {
namespace {

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

void RecordGrid(const belief::Belief& belief, EpisodeStep* step) {
  const belief::PoseGrid& grid = belief.grid();
  step->grid_counts = grid.counts();
  step->excluded_mass = belief.excluded_mass();
  for (int a = 0; a < belief::kNumAxes; ++a) {
    step->grid_cells[a] = grid.cell_size(static_cast<belief::Axis>(a));
  }
}

bool UsesLookahead(planning::Strategy strategy) {
  return strategy == planning::Strategy::kRrgInfo ||
         strategy == planning::Strategy::kRrgInfoEntropy;
}

bool SamePose(const geometry::TablePose& a, const geometry::TablePose& b) {
  return a.x_m == b.x_m && a.y_m == b.y_m && a.theta_rad == b.theta_rad;
}

}  // namespace

Uncertainty Uncertainty::Low() { return {0.01, 0.01, geometry::DegToRad(3.0)}; }
Uncertainty Uncertainty::High() { return {0.05, 0.05, geometry::DegToRad(30.0)}; }

Uncertainty Uncertainty::Parse(std::string_view text) {
  if (text == "low") return Low();
  if (text == "high") return High();
  // "SX_CM,SY_CM,STHETA_DEG" has the shape of a pose; reuse its strict parser.
  std::array<double, 3> sigmas;
  try {
    sigmas = geometry::ParseThreeNumbers(text, "--uncertainty");
  } catch (const Error&) {
    TACTEX_THROW("--uncertainty: expected low, high or SX_CM,SY_CM,STHETA_DEG, got '" << text
                                                                                      << "'");
  }
  const auto [x_cm, y_cm, theta_deg] = sigmas;
  if (!(x_cm > 0 && y_cm > 0 && theta_deg > 0)) {
    TACTEX_THROW("--uncertainty: standard deviations must be > 0, got '" << text << "'");
  }
  // Beyond these the grid's cells are too fine or too coarse for any table (1e-300 cm
  // crashed the transition model; 1e300 cm never finished).
  if (x_cm < kMinSigmaCm || x_cm > kMaxSigmaCm || y_cm < kMinSigmaCm || y_cm > kMaxSigmaCm ||
      theta_deg < kMinSigmaDeg || theta_deg > kMaxSigmaDeg) {
    TACTEX_THROW("--uncertainty: SX_CM and SY_CM must be in [" << kMinSigmaCm << ", "
                                                                << kMaxSigmaCm
                                                                << "] cm and STHETA_DEG in ["
                                                                << kMinSigmaDeg << ", "
                                                                << kMaxSigmaDeg << "] deg, got '"
                                                                << text << "'");
  }
  return {x_cm / 100.0, y_cm / 100.0, geometry::DegToRad(theta_deg)};
}

bool Uncertainty::IsValid(std::string* error) const {
  const auto within = [error](double value, double min, double max, const char* name) {
    std::ostringstream range;
    range << "in [" << min << ", " << max << "]";
    return Require(value >= min && value <= max, name, range.str(), value, error);
  };
  return within(sigma_x_m, kMinSigmaCm / 100.0, kMaxSigmaCm / 100.0, "sigma_x_m") &&
         within(sigma_y_m, kMinSigmaCm / 100.0, kMaxSigmaCm / 100.0, "sigma_y_m") &&
         within(sigma_theta_rad, geometry::DegToRad(kMinSigmaDeg), geometry::DegToRad(kMaxSigmaDeg),
                "sigma_theta_rad");
}

std::optional<int> SearchDepth(const EpisodeConfig& config) {
  switch (config.strategy) {
    case planning::Strategy::kRrgInfo:
      return config.depth;
    case planning::Strategy::kRrgInfoEntropy:
      return 1;
    case planning::Strategy::kOpenLoop:
    case planning::Strategy::kRrgGoal:
      return std::nullopt;
  }
  return std::nullopt;
}

bool EpisodeConfig::IsValid(std::string* error) const {
  return Require(depth >= 1 && depth <= kMaxEpisodeDepth, "depth",
                 "1 to " + std::to_string(kMaxEpisodeDepth), depth, error) &&
         Require(target_success > 0.0 && target_success < 1.0, "target_success", "in (0, 1)",
                 target_success, error) &&
         Require(prior_mean.IsFinite(), "prior_mean", "finite", prior_mean.ToString(), error) &&
         CheckAtLeast(max_actions, 1, "max_actions", error) &&
         CheckNested(uncertainty, "uncertainty", error) && CheckNested(belief, "belief", error) &&
         CheckNested(filter, "filter", error) && CheckNested(lookahead, "lookahead", error) &&
         CheckNested(world, "world", error) &&
         CheckNested(geometric_world, "geometric_world", error);
}

uint64_t DeriveSeed(uint64_t seed, uint64_t stream) {
  uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::unique_ptr<planning::Policy> MakePolicy(const EpisodeConfig& config,
                                             const model::ObjectModel& object,
                                             const estimation::Filter& filter,
                                             const planning::CompiledModel* compiled,
                                             ExecutionContext& context) {
  const planning::TerminationRule rule{1.0 - config.target_success, config.max_actions, config.aim};
  if (UsesLookahead(config.strategy) && compiled == nullptr) {
    TACTEX_THROW(planning::StrategyName(config.strategy) << " needs the planner's compiled model");
  }
  switch (config.strategy) {
    case planning::Strategy::kOpenLoop:
      return std::make_unique<planning::OpenLoopPolicy>(object);
    case planning::Strategy::kRrgGoal:
      return std::make_unique<planning::RrgGoalPolicy>(object, rule);
    // The search's WRTs must be reachable where the simulator's arm stands.
    case planning::Strategy::kRrgInfo:
      return std::make_unique<planning::RrgInfoPolicy>(
          object, filter, *compiled, rule, planning::LeafValue::kRisk, *SearchDepth(config),
          config.workspace(), context, config.lookahead);
    case planning::Strategy::kRrgInfoEntropy:
      return std::make_unique<planning::RrgInfoPolicy>(
          object, filter, *compiled, rule, planning::LeafValue::kEntropy, *SearchDepth(config),
          config.workspace(), context, config.lookahead);
  }
  TACTEX_THROW("unknown strategy " << static_cast<int>(config.strategy));
}

belief::Belief PriorBelief(const EpisodeConfig& config) {
  const Uncertainty& u = config.uncertainty;
  const belief::PoseGrid grid = belief::PoseGrid::ForPrior(
      config.prior_mean, u.sigma_x_m, u.sigma_y_m, u.sigma_theta_rad, config.belief);
  return belief::Belief::FromGaussian(config.prior_mean, u.sigma_x_m, u.sigma_y_m,
                                      u.sigma_theta_rad, grid);
}

EpisodeRunner::EpisodeRunner(const model::ObjectModel& object, const model::HandModel& hand,
                             const geometry::SignedDistanceField& sdf,
                             std::filesystem::path cache_dir, ExecutionContext& context)
    : object_(object),
      hand_(hand),
      sdf_(sdf),
      cache_dir_(std::move(cache_dir)),
      context_(context) {}

EpisodeResult EpisodeRunner::Run(const EpisodeConfig& config, EpisodeRecord record) const {
  const auto episode_start = Clock::now();
  ThrowIfInvalid(config, "");

  EpisodeResult result;
  result.object = object_.name;
  result.config = config;
  const belief::Belief prior = PriorBelief(config);
  if (record == EpisodeRecord::kView) result.view = StartView(object_, hand_, prior, config.aim);
  std::mt19937_64 pose_rng(DeriveSeed(config.seed, 1));
  result.true_pose = DrawTruePose(config, pose_rng);

  const estimation::Filter filter(hand_, object_, sdf_, context_, config.filter);
  const auto compile_start = Clock::now();
  const planning::CompiledModel* compiled =
      UsesLookahead(config.strategy) ? &Compiled(config) : nullptr;
  result.compile_ms = MillisecondsSince(compile_start);
  const std::unique_ptr<planning::Policy> policy =
      MakePolicy(config, object_, filter, compiled, context_);
  const std::unique_ptr<world::SimulatedWorld> world =
      MakeWorld(config, object_, hand_, &sdf_, result.true_pose, DeriveSeed(config.seed, 2));
  RunPolicyLoop(prior, *policy, filter, *world, *world, result);
  result.wall_ms = MillisecondsSince(episode_start);
  return result;
}

// Decide, act, update, until the policy makes the final grasp. Only `truth` knows where the
// object is: the policy and the filter see `world`'s observations alone.
void EpisodeRunner::RunPolicyLoop(const belief::Belief& prior, const planning::Policy& policy,
                                  const estimation::Filter& filter, world::World& world,
                                  const world::GroundTruth& truth, EpisodeResult& result) const {
  belief::AdaptiveBelief state = filter.Start(prior);
  // ρ0 where the rule aims the goal WRT.
  const auto risk = [&](const belief::Belief& b) {
    return planning::RiskAt(b, object_.goal_region, object_.symmetric,
                            planning::Aim(object_, b, result.config.aim));
  };
  std::optional<planning::Decision> last;
  while (true) {
    // Decisions are made on the finest lattice that holds the belief.
    const belief::Belief& current = state.best();
    EpisodeStep step;
    auto start = Clock::now();
    const planning::Decision decision =
        policy.DecideOn(state, result.actions, last ? &*last : nullptr);
    step.select_ms = MillisecondsSince(start);
    step.candidates = decision.candidates;
    step.nodes_expanded = decision.nodes_expanded;
    step.predicted_risk = decision.predicted_risk;
    step.predicted_outcomes = decision.predicted_outcomes;
    step.wrt = decision.wrt->name;
    step.at = decision.at;
    step.reason = decision.message;
    step.reason_kind = decision.reason;
    step.final_grasp = decision.final_grasp;

    start = Clock::now();
    estimation::Observation observation;
    world::GraspOutcome grasp;
    try {
      if (decision.final_grasp) {
        grasp = world.GraspAndLift(*decision.wrt, decision.at);
        observation = grasp.observation;
      } else {
        observation = world.Execute(*decision.wrt, decision.at);
      }
    } catch (const world::SimulationDiverged& e) {
      // Nothing after a diverged action is physics: the episode ends, a failure of its own.
      result.diverged = e.what();
      return;
    }
    step.simulate_ms = MillisecondsSince(start);
    step.object_after = truth.last_truth().object_after;
    step.feasible = observation.feasible;
    step.num_contacts = observation.num_contacts();
    step.felt = observation.felt();
    for (const auto& motion : observation.motions) {
      for (const auto& reading : motion.contacts) {
        step.contact_sensors.push_back(hand_.sensors().at(reading.sensor).name);
      }
    }

    if (decision.final_grasp) {
      // The final grasp repeats the last goal WRT when the MAP did not move: not a new action.
      const bool repeat = last && last->wrt == decision.wrt && SamePose(last->at, decision.at);
      if (!repeat) ++result.actions;
      step.map = current.Map();
      step.risk = risk(current);
      step.entropy = current.Entropy();
      RecordGrid(current, &step);
      result.steps.push_back(step);
      if (result.view) {
        result.view->steps.push_back(
            {ViewOf(hand_, observation), ViewOf(object_, current, result.config.aim)});
      }
      result.in_goal = InGoal(object_, truth.last_truth(), decision.at, observation.feasible);
      result.lifted = grasp.lifted;
      result.success = result.in_goal;
      return;
    }

    ++result.actions;
    start = Clock::now();
    estimation::AdaptiveUpdateResult update =
        filter.Update(state, *decision.wrt, decision.at, observation);
    step.update_ms = MillisecondsSince(start);
    state = std::move(update.belief);
    step.explained = update.coarse.explained;
    step.recovery = std::string(estimation::RecoveryName(update.coarse.recovery));
    step.widened = update.coarse.widened;
    step.pushed_mass = update.coarse.transition_pushed_mass;
    const belief::Belief& posterior = state.best();
    step.map = posterior.Map();
    step.risk = risk(posterior);
    step.entropy = posterior.Entropy();
    RecordGrid(posterior, &step);
    result.steps.push_back(step);
    if (result.view) {
      result.view->steps.push_back(
          {ViewOf(hand_, observation), ViewOf(object_, posterior, result.config.aim)});
    }
    last = decision;
  }
}

world::GeometricWorldOptions EpisodeConfig::DefaultGeometricWorld() {
  world::GeometricWorldOptions options;
  const world::MujocoWorldOptions mujoco;
  options.simulator.fingertip_location_noise_m = mujoco.fingertip_location_noise_m;
  options.simulator.fingertip_normal_noise_rad = mujoco.fingertip_normal_noise_rad;
  options.simulator.wrist_sensing = mujoco.wrist.enabled;
  return options;
}

void EpisodeConfig::SetWristSensing(bool enabled) {
  world.wrist.enabled = enabled;
  geometric_world.simulator.wrist_sensing = enabled;
}

const model::Workspace& EpisodeConfig::workspace() const {
  return world_kind == world::WorldKind::kGeometric ? geometric_world.workspace : world.workspace;
}

void ApplyWorldOptions(const nlohmann::json& overrides, EpisodeConfig* config) {
  if (config->world_kind == world::WorldKind::kGeometric) {
    config->geometric_world = io::ConfigFromJson(overrides, config->geometric_world);
  } else {
    config->world = io::ConfigFromJson(overrides, config->world);
  }
}

void ApplyCheckedWorldOptions(const nlohmann::json& overrides, std::string_view what,
                              EpisodeConfig* config) {
  try {
    ApplyWorldOptions(overrides, config);
  } catch (const Error& e) {
    TACTEX_THROW(what << ": " << e.what());
  }
  if (config->world_kind == world::WorldKind::kGeometric) {
    ThrowIfInvalid(config->geometric_world, what);
  } else {
    ThrowIfInvalid(config->world, what);
  }
}

namespace {

// `overrides` over *config, which changes only if the result is valid.
template <typename Config>
void ApplyChecked(const nlohmann::json& overrides, std::string_view what, Config* config) {
  Config changed;
  try {
    changed = io::ConfigFromJson(overrides, *config);
  } catch (const Error& e) {
    TACTEX_THROW(what << ": " << e.what());
  }
  ThrowIfInvalid(changed, what);
  *config = std::move(changed);
}

}  // namespace

void ApplyCheckedEstimatorOptions(const nlohmann::json& overrides, std::string_view what,
                                  EpisodeConfig* config) {
  ApplyChecked(overrides, what, &config->filter);
}

void ApplyCheckedPlannerOptions(const nlohmann::json& overrides, std::string_view what,
                                EpisodeConfig* config) {
  ApplyChecked(overrides, what, &config->lookahead);
}

geometry::TablePose DrawTruePose(const EpisodeConfig& config, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const Uncertainty& u = config.uncertainty;
  const geometry::TablePose& mean = config.prior_mean;
  const double x = mean.x_m + u.sigma_x_m * normal(rng);
  const double y = mean.y_m + u.sigma_y_m * normal(rng);
  const double theta = geometry::WrapAngle(mean.theta_rad + u.sigma_theta_rad * normal(rng));
  return {x, y, theta};
}

std::unique_ptr<world::SimulatedWorld> MakeWorld(
    const EpisodeConfig& config, const model::ObjectModel& object, const model::HandModel& hand,
    const geometry::SignedDistanceField* sdf, const geometry::TablePose& true_pose, uint64_t seed) {
  switch (config.world_kind) {
    case world::WorldKind::kMujoco:
      return std::make_unique<world::MujocoWorld>(object, hand, true_pose, seed, config.world);
    case world::WorldKind::kGeometric:
      if (sdf == nullptr) TACTEX_THROW("the geometric world needs the object's distance field");
      return std::make_unique<world::GeometricWorld>(object, hand, *sdf, true_pose, seed,
                                                     config.geometric_world);
  }
  TACTEX_THROW("unknown world " << static_cast<int>(config.world_kind));
}

bool InGoal(const model::ObjectModel& object, const world::ActionTruth& truth,
            const geometry::TablePose& at, bool feasible) {
  return feasible && object.goal_region.Contains(truth.object_before, at, object.symmetric);
}

planning::CompiledModelConfig EpisodeRunner::CompiledConfig(const EpisodeConfig& config) const {
  const Uncertainty& u = config.uncertainty;
  planning::CompiledModelConfig compiled_config = planning::CompiledModelConfigFor(
      {u.sigma_x_m, u.sigma_y_m, u.sigma_theta_rad}, config.belief, config.filter);
  // The nominal observations start where the world's actions do.
  compiled_config.world.motion = config.world_kind == world::WorldKind::kGeometric
                                     ? config.geometric_world.simulator.motion
                                     : config.world.motion;
  // ... and feel what the world's hand feels.
  compiled_config.world.wrist_sensing = config.world_kind == world::WorldKind::kGeometric
                                            ? config.geometric_world.simulator.wrist_sensing
                                            : config.world.wrist.enabled;
  return compiled_config;
}

bool EpisodeRunner::HasCompiled(const EpisodeConfig& config) const {
  const planning::CompiledModelConfig compiled_config = CompiledConfig(config);
  const uint64_t key = planning::CompiledModelKey(hand_, object_, sdf_, compiled_config);
  {
    const std::lock_guard<std::mutex> lock(compiled_mutex_);
    if (compiled_.contains(key) && compiled_.at(key)) return true;
  }
  std::error_code error;
  return std::filesystem::exists(planning::CompiledModelPath(cache_dir_, object_.name, key), error);
}

const planning::CompiledModel& EpisodeRunner::Compiled(const EpisodeConfig& config) const {
  const planning::CompiledModelConfig compiled_config = CompiledConfig(config);
  const uint64_t key = planning::CompiledModelKey(hand_, object_, sdf_, compiled_config);
  const std::lock_guard<std::mutex> lock(compiled_mutex_);
  std::unique_ptr<planning::CompiledModel>& entry = compiled_[key];
  if (!entry) {
    entry = std::make_unique<planning::CompiledModel>(
        planning::LoadOrCompileModel(hand_, object_, sdf_, compiled_config, cache_dir_, &context_));
  }
  return *entry;
}

geometry::SignedDistanceField LoadObjectSdf(const model::ObjectModel& object,
                                            const std::filesystem::path& cache_dir,
                                            bool* loaded_from_cache) {
  return geometry::SignedDistanceField::LoadOrBuild(object.mesh, geometry::SdfOptions{}, cache_dir,
                                                    loaded_from_cache);
}

namespace {

nlohmann::json OutcomeJson(const EpisodeResult& result) {
  nlohmann::json outcome = {{"in_goal", result.in_goal},
                            {"lifted", result.lifted},
                            {"success", result.success},
                            {"actions", result.actions}};
  if (!result.diverged.empty()) outcome["diverged"] = result.diverged;
  return outcome;
}

}  // namespace

nlohmann::json ToJson(const EpisodeResult& result) {
  const EpisodeConfig& config = result.config;
  nlohmann::json steps = nlohmann::json::array();
  for (const EpisodeStep& step : result.steps) {
    nlohmann::json outcomes = nlohmann::json::array();
    for (const planning::PredictedOutcome& outcome : step.predicted_outcomes) {
      outcomes.push_back({{"probability", outcome.probability}, {"risk", outcome.risk}});
    }
    steps.push_back(
        {{"wrt", step.wrt},
         {"at", io::ToJson(step.at)},
         {"final_grasp", step.final_grasp},
         {"feasible", step.feasible},
         {"num_contacts", step.num_contacts},
         {"felt", step.felt},
         {"contact_sensors", step.contact_sensors},
         {"object_after", io::ToJson(step.object_after)},
         {"map", io::ToJson(step.map)},
         {"risk", step.risk},
         {"predicted_risk",
          step.predicted_risk ? nlohmann::json(*step.predicted_risk) : nlohmann::json(nullptr)},
         {"predicted_outcomes", outcomes},
         {"entropy", step.entropy},
         {"grid",
          {{"counts", step.grid_counts},
           {"cells",
            {step.grid_cells[0], step.grid_cells[1], geometry::RadToDeg(step.grid_cells[2])}},
           {"excluded_mass", step.excluded_mass}}},
         {"explained", step.explained},
         {"recovery", step.recovery},
         {"widened", step.widened},
         {"pushed_mass", step.pushed_mass},
         {"reason", step.reason},
         {"reason_kind", std::string(planning::DecisionReasonName(step.reason_kind))},
         {"candidates", io::ToJson(step.candidates)},
         {"nodes_expanded", step.nodes_expanded},
         {"select_ms", step.select_ms},
         {"update_ms", step.update_ms},
         {"simulate_ms", step.simulate_ms}});
  }
  const Uncertainty& u = config.uncertainty;
  const std::optional<int> depth = SearchDepth(config);
  nlohmann::json json = {
      {"object", result.object},
      {"strategy", std::string(planning::StrategyName(config.strategy))},
      {"depth", depth ? nlohmann::json(*depth) : nlohmann::json(nullptr)},
      {"seed", config.seed},
      {"world", std::string(world::WorldKindName(config.world_kind))},
      {"target_success", config.target_success},
      {"true_pose", io::ToJson(result.true_pose)},
      {"prior", io::PriorToJson(config.prior_mean, u.sigma_x_m, u.sigma_y_m, u.sigma_theta_rad)},
      {"steps", steps},
      {"outcome", OutcomeJson(result)},
      {"compile_ms", result.compile_ms},
      {"wall_ms", result.wall_ms},
      {"config", io::ConfigToJson(config, io::ConfigFields::kResults)}};
  if (result.view) json["view"] = ToJson(*result.view);
  return json;
}

}  // namespace tactex::experiment
