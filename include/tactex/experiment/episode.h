#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "tactex/belief/pose_grid.h"
#include "tactex/common/execution_context.h"
#include "tactex/common/serialize.h"
#include "tactex/estimation/filter.h"
#include "tactex/experiment/episode_view.h"
#include "tactex/geometry/signed_distance_field.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"
#include "tactex/planning/compiled_model.h"
#include "tactex/planning/lookahead.h"
#include "tactex/planning/policy.h"
#include "tactex/world/geometric_world.h"
#include "tactex/world/mujoco_world.h"
#include "tactex/world/simulated_world.h"

namespace tactex::experiment {

/// The standard deviations of the Gaussian prior over the object's pose.
struct Uncertainty {
  double sigma_x_m = 0.05;
  double sigma_y_m = 0.05;
  double sigma_theta_rad = geometry::DegToRad(30.0);

  static Uncertainty Low();   ///< The paper's Fig. 4: 1 cm, 1 cm, 3°.
  static Uncertainty High();  ///< The paper's Fig. 5: 5 cm, 5 cm, 30°.
  /// "low", "high", or "SX_CM,SY_CM,STHETA_DEG" with SX_CM and SY_CM in [kMinSigmaCm,
  /// kMaxSigmaCm] and STHETA_DEG in [kMinSigmaDeg, kMaxSigmaDeg].
  /// @throws tactex::Error otherwise.
  static Uncertainty Parse(std::string_view text);

  static constexpr double kMinSigmaCm = 0.01;
  static constexpr double kMaxSigmaCm = 100.0;
  static constexpr double kMinSigmaDeg = 0.01;
  static constexpr double kMaxSigmaDeg = 180.0;

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(TACTEX_NVP(sigma_x_m));
    a->Visit(TACTEX_NVP(sigma_y_m));
    a->Visit(TACTEX_NVP(sigma_theta_rad));
  }
  /// Whether each sigma is within the range Parse accepts (kMinSigmaCm … kMaxSigmaCm,
  /// kMinSigmaDeg … kMaxSigmaDeg, in metres and radians here); otherwise false, with the
  /// first that is not in `error`.
  bool IsValid(std::string* error) const;
};

/// The deepest lookahead an episode accepts (the paper's deepest; each layer costs ~10×).
inline constexpr int kMaxEpisodeDepth = 3;

/// Everything that determines an episode; with the same config the same episode follows,
/// bit for bit on one machine.
struct EpisodeConfig {
  planning::Strategy strategy = planning::Strategy::kRrgGoal;
  int depth = 1;  ///< Lookahead depth (RRG-Info only; RRG-Info-Entropy always searches 1).
  Uncertainty uncertainty;
  geometry::TablePose prior_mean;  ///< Where the prior believes the object is.
  double target_success = 0.9;     ///< δ = 1 − target_success.
  uint64_t seed = 1;
  int max_actions = 10;
  /// Where the final grasp (and every goal WRT) is aimed: map (the paper) or goal-mass.
  planning::AimRule aim = planning::AimRule::kMap;
  belief::BeliefConfig belief;
  estimation::FilterConfig filter;
  /// The simulator the episode runs in, and its options (each world reads only its own).
  world::WorldKind world_kind = world::WorldKind::kMujoco;
  world::MujocoWorldOptions world;
  world::GeometricWorldOptions geometric_world = DefaultGeometricWorld();
  /// The search's tuning (RRG-Info and RRG-Info-Entropy). Its objective is not here but
  /// above: depth (1 for RRG-Info-Entropy), leaves (strategy), δ (target_success); its
  /// workspace is the running world's (world.workspace, or geometric_world.workspace).
  planning::LookaheadConfig lookahead;

  /// The geometric world of an episode: GeometricWorldOptions' defaults, with the fingertip
  /// noise that MujocoWorld's sensors have (an episode's readings are never noise-free).
  static world::GeometricWorldOptions DefaultGeometricWorld();
  /// Gives the hand its wrist force/torque sensor, or takes it away (the paper's hand), in
  /// both worlds: world.wrist.enabled and geometric_world.simulator.wrist_sensing. The
  /// planner's nominal observations follow the running world's.
  void SetWristSensing(bool enabled);
  /// Where the running world's arm reaches (world.workspace, or geometric_world.workspace):
  /// the lookahead's WRTs must be reachable there.
  const model::Workspace& workspace() const;
  /// Every field: the episode JSON's "config" and the results manifest's (io::ConfigToJson).
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(TACTEX_NVP(strategy));
    a->Visit(TACTEX_NVP(depth));
    a->Visit(TACTEX_NVP(uncertainty));
    a->Visit(TACTEX_NVP(prior_mean));
    a->Visit(TACTEX_NVP(target_success));
    a->Visit(TACTEX_NVP(seed));
    a->Visit(TACTEX_NVP(max_actions));
    a->Visit(TACTEX_NVP(aim));
    a->Visit(TACTEX_NVP(belief));
    a->Visit(TACTEX_NVP(filter));
    a->Visit(TACTEX_NVP(world_kind));
    a->Visit(TACTEX_NVP(world));
    a->Visit(TACTEX_NVP(geometric_world));
    a->Visit(TACTEX_NVP(lookahead));
  }
  /// Whether the episode can run: depth 1 to kMaxEpisodeDepth, target_success in (0, 1), a
  /// finite prior mean, max_actions >= 1 and valid nested configs, both worlds' options
  /// included (whichever world runs); otherwise false, with the first field that is not, by
  /// its path, in `error` ("filter.observation.sigma_penetration_m must be finite and > 0,
  /// got -1").
  bool IsValid(std::string* error) const;
};

/// How deep the episode's policy searches: `depth` for RRG-Info, 1 for RRG-Info-Entropy (its
/// entropy leaves look one action ahead, as the paper's baseline does), none for the
/// strategies that do not search.
std::optional<int> SearchDepth(const EpisodeConfig& config);

/// One action of an episode and the belief after it.
struct EpisodeStep {
  std::string wrt;
  geometry::TablePose at;
  bool final_grasp = false;
  bool feasible = true;
  int num_contacts = 0;
  bool felt = false;  ///< The wrist felt the arm's stop (estimation::MotionObservation::felt).
  std::vector<std::string> contact_sensors;
  geometry::TablePose map;  ///< ŵ after the update.
  /// The object's pose after the action in the simulator: ground truth the policy never
  /// sees, recorded so that an evaluation can tell estimation errors from pushes.
  geometry::TablePose object_after;
  double risk = 0.0;  ///< ρ0 after the update (planning::Risk, at the new aim).
  /// What the search predicted `risk` would be (Decision::predicted_risk): absent when no
  /// search chose the action (RRG-Goal, open-loop, the termination rule, the final grasp).
  std::optional<double> predicted_risk;
  /// The outcomes behind predicted_risk (Decision::predicted_outcomes), most likely first.
  std::vector<planning::PredictedOutcome> predicted_outcomes;
  double entropy = 0.0;     ///< Nats, after the update.
  /// The grid of the belief decisions are made on after the update (the fine lattice of
  /// FilterConfig::adaptive_grid when there is one): cells along x, y, θ, their widths
  /// (metres, metres, radians), and the whole belief's mass outside it
  /// (belief::Belief::excluded_mass, which the risk counts as a miss).
  std::array<int, 3> grid_counts{};
  std::array<double, 3> grid_cells{};
  double excluded_mass = 0.0;
  bool explained = true;
  std::string recovery;  ///< How an unexplained observation was handled ("none", ...).
  /// Whether the update widened the belief for an observation no pose explained after the
  /// push model's prediction (estimation::UpdateResult::widened).
  bool widened = false;
  /// The share of the belief the push model moved (0 with the bump model).
  double pushed_mass = 0.0;
  std::string reason;    ///< Why the policy chose this action (Decision::message).
  planning::DecisionReason reason_kind = planning::DecisionReason::kFirstTouch;
  std::vector<planning::CandidateScore> candidates;  ///< The search's values (RRG-Info).
  int nodes_expanded = 0;  ///< Belief nodes the search expanded (0 without a search).
  double select_ms = 0.0;
  double update_ms = 0.0;
  double simulate_ms = 0.0;
};

/// What happened in an episode. Success is the paper's criterion: the final grasp ended in
/// the goal region; `lifted` is reported beside it.
struct EpisodeResult {
  std::string object;
  EpisodeConfig config;
  geometry::TablePose true_pose;  ///< Drawn from the prior.
  std::vector<EpisodeStep> steps;
  bool in_goal = false;
  bool lifted = false;
  bool success = false;
  int actions = 0;  ///< Actions counted as the paper counts them (see RrgGoalPolicy).
  /// Why the simulation of an action diverged (world::SimulationDiverged's message), which
  /// ended the episode there, unsuccessful and without a step for that action; empty when
  /// it did not. The episode JSON's outcome then has "diverged" with this message.
  std::string diverged;
  /// Getting the planner's compiled model (RRG-Info strategies): compiling it on first use,
  /// reading it from the disk cache, or ~0 when the runner already holds it.
  double compile_ms = 0.0;
  double wall_ms = 0.0;  ///< The whole episode, compile_ms included.
  /// What `tactex view` draws (EpisodeRecord::kView only): the scene, the prior, and each
  /// step's hand, paths, contacts and belief marginals, parallel to `steps`.
  std::optional<EpisodeView> view;
};

/// Runs episodes of one object: draws a true pose from the prior, lets the policy act in a
/// fresh simulated world (EpisodeConfig::world_kind), updates the belief with the filter
/// after every action, and ends with the final grasp (or when the simulation of an action
/// diverges: EpisodeResult::diverged). The policy loop sees the world only
/// as a world::World; the world's truth (world::GroundTruth) only records where each action
/// left the object and judges the final grasp. Holds references to the models and the
/// execution context, which must outlive it; const and so usable from several threads at
/// once.
class EpisodeRunner {
 public:
  /// `cache_dir` is where the planner's compiled tables are read and written (the CLI's
  /// default: geometry::DefaultCacheDir of the environment). The filter, the search and
  /// compiles run on `context` (with the thread counts of each episode's config).
  EpisodeRunner(const model::ObjectModel& object, const model::HandModel& hand,
                const geometry::SignedDistanceField& sdf, std::filesystem::path cache_dir,
                ExecutionContext& context);
  /// With EpisodeRecord::kView, the result's `view` is filled too; what happens does not
  /// change.
  /// @throws tactex::Error for a bad config (target success outside (0, 1), depth < 1, ...).
  EpisodeResult Run(const EpisodeConfig& config,
                    EpisodeRecord record = EpisodeRecord::kSummary) const;

  /// The planner's compiled model for the config's prior, grid and filter (RRG-Info
  /// strategies): read from the cache folder, or compiled there on first use
  /// (about a minute per object on 2 cores), then kept in memory. Thread-safe.
  const planning::CompiledModel& Compiled(const EpisodeConfig& config) const;
  /// Whether Compiled(config) would return without compiling: the model is in memory or in
  /// the on-disk cache. Thread-safe.
  bool HasCompiled(const EpisodeConfig& config) const;

 private:
  planning::CompiledModelConfig CompiledConfig(const EpisodeConfig& config) const;
  void RunPolicyLoop(const belief::Belief& prior, const planning::Policy& policy,
                     const estimation::Filter& filter, world::World& world,
                     const world::GroundTruth& truth, EpisodeResult& result) const;

  const model::ObjectModel& object_;
  const model::HandModel& hand_;
  const geometry::SignedDistanceField& sdf_;
  std::filesystem::path cache_dir_;
  ExecutionContext& context_;
  mutable std::mutex compiled_mutex_;
  mutable std::map<uint64_t, std::unique_ptr<planning::CompiledModel>> compiled_;
};

/// Reads `overrides`, a JSON object of fields of the running world's options by their names
/// (world::MujocoWorldOptions, or world::GeometricWorldOptions for the geometric world), over
/// `config`'s: the world's physics or sensors change, the estimator's models do not
/// (`{"wrist": {"force_threshold_n": 5}}`). Not validated: EpisodeConfig::IsValid does.
/// @throws tactex::Error naming the field for an unknown key or a value of the wrong type.
void ApplyWorldOptions(const nlohmann::json& overrides, EpisodeConfig* config);

/// ApplyWorldOptions, then the running world's options checked (MujocoWorldOptions::IsValid
/// or GeometricWorldOptions'); `what` ("--world-option") prefixes every message.
/// @throws tactex::Error "WHAT: ..." naming the field.
void ApplyCheckedWorldOptions(const nlohmann::json& overrides, std::string_view what,
                              EpisodeConfig* config);

/// Reads `overrides`, a JSON object of fields of estimation::FilterConfig by their names
/// (`{"observation": {"sigma_pad_location_m": 0.003}}`), over config->filter: the
/// estimator's models change (and the planner's tables, compiled from them), the world does
/// not. The filter's config is then checked, and changes only if it is valid; `what`
/// ("--estimator-option") prefixes every message.
/// @throws tactex::Error "WHAT: ..." naming the field for an unknown key, a value of the
/// wrong type or one out of range.
void ApplyCheckedEstimatorOptions(const nlohmann::json& overrides, std::string_view what,
                                  EpisodeConfig* config);

/// The same for planning::LookaheadConfig over config->lookahead (`{"reduction":
/// {"max_branches": 8}}`): the planner's search changes, the estimator and the world do not.
/// @throws tactex::Error as ApplyCheckedEstimatorOptions.
void ApplyCheckedPlannerOptions(const nlohmann::json& overrides, std::string_view what,
                                EpisodeConfig* config);

/// The episode's prior: the discretized Gaussian (belief::Belief::FromGaussian) of
/// config.prior_mean and config.uncertainty on the grid belief::PoseGrid::ForPrior gives
/// with config.belief. @throws tactex::Error as those do.
belief::Belief PriorBelief(const EpisodeConfig& config);

/// The policy of config.strategy for `object`, with the termination rule of
/// config.target_success, max_actions and aim. The RRG-Info strategies search with `filter`
/// and `compiled` (EpisodeRunner::Compiled; unused, and may be null, for the others) on
/// `context`, at SearchDepth(config), over the running world's workspace. The policy holds
/// references to all of these. @throws tactex::Error for a bad rule or a missing `compiled`.
std::unique_ptr<planning::Policy> MakePolicy(const EpisodeConfig& config,
                                             const model::ObjectModel& object,
                                             const estimation::Filter& filter,
                                             const planning::CompiledModel* compiled,
                                             ExecutionContext& context);

/// A true pose drawn from the prior itself, N(prior_mean, diag(σx², σy², σθ²)) with θ
/// wrapped: not confined to the estimator's grid, which spans ±BeliefConfig::span_sigmas,
/// so that the truth can lie where the grid does not yet reach (about 0.8% of draws at 3σ).
geometry::TablePose DrawTruePose(const EpisodeConfig& config, std::mt19937_64& rng);

/// The world an episode runs in: `config.world_kind` with its options, the object at
/// `true_pose`, sensor noise from `seed`. `sdf` is the object's distance field, which the
/// geometric world needs (MuJoCo collides the object's convex parts instead).
/// @throws tactex::Error as the world's constructor, or for a geometric world without `sdf`.
std::unique_ptr<world::SimulatedWorld> MakeWorld(
    const EpisodeConfig& config, const model::ObjectModel& object, const model::HandModel& hand,
    const geometry::SignedDistanceField* sdf, const geometry::TablePose& true_pose, uint64_t seed);

/// The paper's success criterion, judged from the truth: the final grasp at `at` was
/// feasible and the object's true pose before it (truth.object_before) lay in the goal
/// region.
bool InGoal(const model::ObjectModel& object, const world::ActionTruth& truth,
            const geometry::TablePose& at, bool feasible);

/// The estimator's SDF of an object (2.5 mm), from the cache in `cache_dir` when it is there
/// (else built and cached there).
geometry::SignedDistanceField LoadObjectSdf(const model::ObjectModel& object,
                                            const std::filesystem::path& cache_dir,
                                            bool* loaded_from_cache = nullptr);

/// The episode JSON (docs/experiments.md): object, strategy, depth (SearchDepth, null when the
/// strategy does not search), seed, target_success,
/// true_pose, prior {mean, sigma}, steps [...], outcome {in_goal, lifted, success, actions}, and
/// "config": the whole EpisodeConfig (io::ConfigToJson with ConfigFields::kResults, so
/// without thread counts); timings only in the steps' *_ms fields, compile_ms and wall_ms; and
/// "view" (ToJson(EpisodeView)) when the result has one.
nlohmann::json ToJson(const EpisodeResult& result);

/// A 64-bit seed derived from a seed and a stream tag (SplitMix64), so one episode seed
/// gives independent generators for the true pose and the sensor noise.
uint64_t DeriveSeed(uint64_t seed, uint64_t stream);

}  // namespace tactex::experiment
