#include "tactex/experiment/runner.h"

#include <time.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include "tactex/belief/belief.h"
#include "tactex/common/error.h"
#include "tactex/estimation/filter.h"
#include "tactex/experiment/results.h"
#include "tactex/io/json.h"
#include "tactex/planning/info_policy.h"

namespace tactex::experiment {
namespace {

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double CpuMilliseconds(bool this_thread_only) {
  timespec now{};
  clock_gettime(this_thread_only ? CLOCK_THREAD_CPUTIME_ID : CLOCK_PROCESS_CPUTIME_ID, &now);
  return 1e3 * static_cast<double>(now.tv_sec) + 1e-6 * static_cast<double>(now.tv_nsec);
}

nlohmann::json OrNull(const std::optional<int>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}
nlohmann::json OrNull(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}
nlohmann::json OrNull(const std::optional<std::string>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

bool NeedsCompiledModel(const Trial& trial) {
  if (trial.kind == TrialKind::kTiming) return trial.measure == TimingMeasure::kSelect;
  return trial.kind == TrialKind::kEpisode &&
         (trial.strategy == planning::Strategy::kRrgInfo ||
          trial.strategy == planning::Strategy::kRrgInfoEntropy);
}

// The prior of a timing trial: the one its uncertainty names, at the origin.
EpisodeConfig TimingConfig(const Trial& trial) {
  EpisodeConfig config = BaseTrialConfig();
  config.strategy = planning::Strategy::kRrgInfo;
  config.depth = trial.depth.value_or(1);
  config.uncertainty = Uncertainty::Parse(trial.uncertainty.value_or("high"));
  config.seed = trial.seed;
  return config;
}

// Calibration: true poses uniform within ±5 cm, ±5 cm, ±30° of the origin; grasps aimed
// outside the goal region miss it by 1.0 to 1.5 times the tolerance along one axis.
constexpr double kCalibrationSpanM = 0.05;
constexpr double kCalibrationSpanRad = geometry::DegToRad(30.0);
constexpr double kOutsideMin = 1.0;
constexpr double kOutsideMax = 1.5;

// Where the no-contact timing puts the object: beside the prior's grid (±3σ = ±15 cm) and
// out of reach of a hand sweeping it, so that the update is the one a miss makes.
constexpr double kNoContactOffsetM = 0.5;
// Draws of a true pose for the contact timing until the goal WRT at the prior mean touches.
constexpr int kContactDraws = 20;

// Counts an episode's outcome in a progress's tallies; trials of other kinds have none.
void CountOutcome(const Trial& trial, const nlohmann::json& line, int* episodes,
                  int* successes) {
  if (trial.kind != TrialKind::kEpisode) return;
  ++*episodes;
  const nlohmann::json* success = &line;
  for (const char* key : {"outcome", "success"}) {
    success = success->is_object() && success->contains(key) ? &(*success)[key] : nullptr;
    if (success == nullptr) return;
  }
  *successes += success->is_boolean() && success->get<bool>();
}

}  // namespace

struct ExperimentRunner::ObjectEntry {
  std::unique_ptr<model::ObjectModel> object;
  std::unique_ptr<geometry::SignedDistanceField> sdf;
  std::unique_ptr<EpisodeRunner> runner;
};

ExperimentRunner::ExperimentRunner(const Suite& suite, const model::ObjectLibrary& library,
                                   model::HandModel hand, const std::filesystem::path& cache_dir,
                                   ExecutionContext& context)
    : hand_(std::move(hand)),
      world_kind_(suite.world),
      adaptive_belief_(suite.adaptive_belief),
      wrist_sensing_(suite.wrist_sensing),
      world_options_(suite.world_options),
      aim_(suite.aim),
      contact_motion_(suite.contact_motion),
      nominal_noise_ratio_(suite.nominal_noise_ratio),
      pad_contact_on_face_(suite.pad_contact_on_face),
      estimator_options_(suite.estimator_options),
      planner_options_(suite.planner_options),
      context_(context) {
  for (const std::string& name : suite.objects) {
    auto entry = std::make_unique<ObjectEntry>();
    entry->object = std::make_unique<model::ObjectModel>(library.Load(name));
    entry->sdf =
        std::make_unique<geometry::SignedDistanceField>(LoadObjectSdf(*entry->object, cache_dir));
    entry->runner =
        std::make_unique<EpisodeRunner>(*entry->object, hand_, *entry->sdf, cache_dir, context_);
    objects_.emplace(name, std::move(entry));
  }
}

ExperimentRunner::~ExperimentRunner() = default;

const ExperimentRunner::ObjectEntry& ExperimentRunner::Entry(const std::string& name) const {
  const auto it = objects_.find(name);
  if (it == objects_.end()) TACTEX_THROW("object '" << name << "' is not loaded by this runner");
  return *it->second;
}

const EpisodeRunner& ExperimentRunner::runner(const std::string& object) const {
  return *Entry(object).runner;
}

const model::ObjectModel& ExperimentRunner::object(const std::string& name) const {
  return *Entry(name).object;
}

void ExperimentRunner::Prepare(const std::vector<Trial>& trials,
                               const std::function<void(std::string_view)>& note) const {
  std::set<std::pair<std::string, std::string>> done;
  for (const Trial& trial : trials) {
    if (!NeedsCompiledModel(trial)) continue;
    const std::string uncertainty = trial.uncertainty.value_or("high");
    if (!done.insert({trial.object, uncertainty}).second) continue;
    const EpisodeConfig config = ConfigFor(trial);
    const EpisodeRunner& episodes = runner(trial.object);
    if (note && !episodes.HasCompiled(config)) {
      note("compiling planner tables for " + trial.object + " (" + uncertainty +
           " uncertainty; about a minute, cached for next time)");
    }
    episodes.Compiled(config);
  }
}

nlohmann::json TrialJson(const Trial& trial) {
  nlohmann::json json = {
      {"id", trial.id},
      {"index", trial.index},
      {"group", trial.group},
      {"kind", std::string(TrialKindName(trial.kind))},
      {"object", trial.object},
      {"strategy", trial.strategy
                       ? nlohmann::json(std::string(planning::StrategyName(*trial.strategy)))
                       : nlohmann::json(nullptr)},
      {"label", trial.strategy ? nlohmann::json(trial.strategy_label()) : nlohmann::json(nullptr)},
      // A depth only where the strategy searches to one chosen depth.
      {"depth", trial.strategy == planning::Strategy::kRrgInfo ? OrNull(trial.depth)
                                                               : nlohmann::json(nullptr)},
      {"uncertainty", OrNull(trial.uncertainty)},
      {"target_success", OrNull(trial.target_success)},
      {"repetition", trial.repetition},
      {"seed", trial.seed}};
  if (trial.kind == TrialKind::kCalibration) {
    // A chosen error is neither inside nor outside a region: it is what calibrate measures.
    json["inside"] = trial.aim_error ? nlohmann::json(nullptr) : nlohmann::json(trial.inside);
    if (trial.aim_error) json["aim_error"] = io::ToJson(*trial.aim_error);
  }
  if (trial.kind == TrialKind::kTiming) {
    json["measure"] = std::string(TimingMeasureName(trial.measure));
  }
  return json;
}

nlohmann::json ExperimentRunner::RunTrial(const Trial& trial, int threads) const {
  nlohmann::json line;
  try {
    switch (trial.kind) {
      case TrialKind::kEpisode:
        line = RunEpisode(trial, threads);  // A diverged episode is a result: outcome.diverged.
        break;
      case TrialKind::kCalibration:
        line = RunCalibration(trial);
        break;
      case TrialKind::kTiming:
        line = RunTiming(trial);
        break;
    }
  } catch (const world::SimulationDiverged& e) {
    // A calibration's grasp or a timing's action has no result without its physics.
    throw world::SimulationDiverged("trial " + trial.id + ": " + e.what());
  }
  line["suite"] = trial.suite;
  line["trial"] = TrialJson(trial);
  line["version"] = VersionJson();
  return line;
}

EpisodeConfig ExperimentRunner::ConfigFor(const Trial& trial) const {
  EpisodeConfig config;
  switch (trial.kind) {
    case TrialKind::kEpisode:
      config = trial.EpisodeConfigFor();
      break;
    case TrialKind::kTiming:
      config = TimingConfig(trial);
      break;
    case TrialKind::kCalibration:
      config = BaseTrialConfig();  // Only its world is used.
      break;
  }
  config.world_kind = world_kind_;
  config.filter.adaptive_grid.enabled = adaptive_belief_;
  config.SetWristSensing(wrist_sensing_);
  ApplyWorldOptions(world_options_, &config);
  config.aim = aim_;
  config.filter.transition.contact_motion = contact_motion_;
  config.lookahead.nominal_noise_ratio = nominal_noise_ratio_;
  config.filter.observation.pad_contact_on_face = pad_contact_on_face_;
  ApplyCheckedEstimatorOptions(estimator_options_, "estimator options", &config);
  ApplyCheckedPlannerOptions(planner_options_, "planner options", &config);
  return config;
}

nlohmann::json ExperimentRunner::RunEpisode(const Trial& trial, int threads) const {
  EpisodeConfig config = ConfigFor(trial);
  if (threads > 0) {
    config.filter.observation.num_threads = threads;
    config.lookahead.num_threads = threads;
  }
  return ToJson(runner(trial.object).Run(config));
}

nlohmann::json ExperimentRunner::RunCalibration(const Trial& trial) const {
  const auto start = Clock::now();
  const model::ObjectModel& object = this->object(trial.object);
  const model::GoalRegion& goal = object.goal_region;
  std::mt19937_64 rng(DeriveSeed(trial.seed, 1));
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  geometry::TablePose requested;
  if (trial.aim_error) {
    // Where final grasps happen: wherever the prior put the object.
    EpisodeConfig spread = BaseTrialConfig();
    spread.uncertainty = Uncertainty::High();
    requested = DrawTruePose(spread, rng);
  } else {
    requested = {kCalibrationSpanM * unit(rng), kCalibrationSpanM * unit(rng),
                 kCalibrationSpanRad * unit(rng)};
  }

  // Symmetric objects ignore θ (GoalRegion::Contains), so only x and y are varied there.
  const double tolerance[3] = {goal.x_m, goal.y_m, object.symmetric ? 0.0 : goal.theta_rad};
  const int axes = object.symmetric ? 2 : 3;
  double error[3] = {0.0, 0.0, 0.0};
  int outside_axis = -1;
  if (trial.aim_error) {
    error[0] = trial.aim_error->x_m;
    error[1] = trial.aim_error->y_m;
    error[2] = object.symmetric ? 0.0 : trial.aim_error->theta_rad;
  } else {
    for (int axis = 0; axis < axes; ++axis) error[axis] = tolerance[axis] * unit(rng);
  }
  if (!trial.aim_error && !trial.inside) {
    outside_axis = std::uniform_int_distribution<int>(0, axes - 1)(rng);
    const double ratio = std::uniform_real_distribution<double>(kOutsideMin, kOutsideMax)(rng);
    const double sign = std::bernoulli_distribution(0.5)(rng) ? 1.0 : -1.0;
    error[outside_axis] = sign * ratio * tolerance[outside_axis];
  }

  const std::unique_ptr<world::SimulatedWorld> world =
      MakeWorld(ConfigFor(trial), object, hand_, Entry(trial.object).sdf.get(), requested,
                DeriveSeed(trial.seed, 2));
  // The error is taken from where the object settled, which is what the goal region judges.
  const geometry::TablePose settled = world->TruePose();
  geometry::TablePose at;
  if (object.symmetric) {
    // Aimed at θ = 0 as the policies aim symmetric objects; the error is then in the world's
    // axes (GoalRegion::Error rotates by the aim's θ).
    at = {settled.x_m + error[0], settled.y_m + error[1], 0.0};
  } else {
    at = settled.Compose({error[0], error[1], error[2]});
  }
  const world::GraspOutcome outcome = world->GraspAndLift(object.goal(), at);
  const bool in_goal = InGoal(object, world->last_truth(), at, outcome.observation.feasible);
  const geometry::TablePose measured = model::GoalRegion::Error(settled, at, object.symmetric);
  constexpr const char* kAxisNames[3] = {"x", "y", "theta"};
  nlohmann::json line = {
      {"object", object.name},
      {"seed", trial.seed},
      {"goal_wrt", object.goal_wrt},
      {"symmetric", object.symmetric},
      {"inside", trial.aim_error ? nlohmann::json(nullptr) : nlohmann::json(trial.inside)},
      {"axis",
       outside_axis >= 0 ? nlohmann::json(kAxisNames[outside_axis]) : nlohmann::json(nullptr)},
      {"tolerance",
       {{"x", goal.x_m}, {"y", goal.y_m}, {"theta_deg", geometry::RadToDeg(goal.theta_rad)}}},
      {"error", io::ToJson(measured)},
      {"error_ratio",
       {{"x", std::abs(measured.x_m) / goal.x_m},
        {"y", std::abs(measured.y_m) / goal.y_m},
        {"theta", object.symmetric
                      ? nlohmann::json(nullptr)
                      : nlohmann::json(std::abs(measured.theta_rad) / goal.theta_rad)}}},
      {"true_pose", io::ToJson(requested)},
      {"settled_pose", io::ToJson(settled)},
      {"at", io::ToJson(at)},
      {"feasible", outcome.observation.feasible},
      {"num_contacts", outcome.observation.num_contacts()},
      {"in_goal", in_goal},
      {"lifted", outcome.lifted},
      {"wall_ms", MillisecondsSince(start)}};
  // Out of the arm's reach: nothing was grasped, which says nothing about the goal region.
  if (!outcome.observation.feasible) {
    line["infeasible_reason"] = outcome.observation.infeasible_reason;
  }
  return line;
}

nlohmann::json ExperimentRunner::RunTiming(const Trial& trial) const {
  const ObjectEntry& entry = Entry(trial.object);
  const model::ObjectModel& object = *entry.object;
  const EpisodeConfig config = ConfigFor(trial);
  const estimation::Filter filter(hand_, object, *entry.sdf, context_, config.filter);
  const belief::Belief prior = PriorBelief(config);
  nlohmann::json line = {
      {"object", object.name},
      {"seed", trial.seed},
      {"measure", std::string(TimingMeasureName(trial.measure))},
      {"depth", nullptr},
      {"prior", io::PriorToJson(config.prior_mean, config.uncertainty.sigma_x_m,
                                config.uncertainty.sigma_y_m, config.uncertainty.sigma_theta_rad)},
      {"cells_with_mass", static_cast<int>(prior.Support().size())}};

  if (trial.measure == TimingMeasure::kSelect) {
    const planning::CompiledModel& compiled = entry.runner->Compiled(config);
    const planning::LookaheadConfig& lookahead = config.lookahead;
    const planning::RrgInfoPolicy policy(
        object, filter, compiled, {1.0 - config.target_success, config.max_actions},
        planning::LeafValue::kRisk, config.depth, config.workspace(), context_, lookahead);
    planning::SearchResult search;
    const auto start = Clock::now();
    const planning::Decision decision = policy.Decide(prior, 0, nullptr, &search);
    line["ms"] = MillisecondsSince(start);
    line["depth"] = config.depth;
    line["threads"] = lookahead.num_threads;
    line["wrt"] = decision.wrt->name;
    line["at"] = io::ToJson(decision.at);
    line["candidates"] = io::ToJson(decision.candidates);
    line["nodes_expanded"] = search.nodes_expanded;
    line["belief_updates"] = search.belief_updates;
    line["search_ms"] = search.elapsed_ms;
    return line;
  }

  // A first update as RRG-Goal makes it: the goal WRT aimed at the prior mean.
  const model::Wrt& wrt = object.goal();
  const geometry::TablePose at = config.prior_mean;
  geometry::TablePose true_pose = config.prior_mean;
  estimation::Observation observation;
  int draws = 0;
  if (trial.measure == TimingMeasure::kUpdateContact) {
    // The first of a fixed sequence of draws from the prior whose grasp touches.
    for (draws = 1; draws <= kContactDraws; ++draws) {
      std::mt19937_64 pose_rng(DeriveSeed(trial.seed, 2 * draws + 1));
      true_pose = DrawTruePose(config, pose_rng);
      observation = MakeWorld(config, object, hand_, entry.sdf.get(), true_pose,
                              DeriveSeed(trial.seed, 2 * draws + 2))
                        ->Execute(wrt, at);
      if (observation.num_contacts() > 0) break;
    }
    if (observation.num_contacts() == 0) {
      TACTEX_THROW("timing " << trial.id << ": the goal WRT at the prior mean touched nothing in "
                             << kContactDraws << " draws of the true pose");
    }
  } else {
    true_pose = {config.prior_mean.x_m + kNoContactOffsetM, config.prior_mean.y_m,
                 config.prior_mean.theta_rad};
    observation =
        MakeWorld(config, object, hand_, entry.sdf.get(), true_pose, DeriveSeed(trial.seed, 2))
            ->Execute(wrt, at);
    draws = 1;
  }
  const auto start = Clock::now();
  const estimation::UpdateResult update = filter.Update(prior, wrt, at, observation);
  line["ms"] = MillisecondsSince(start);
  line["threads"] = config.filter.observation.num_threads;
  line["wrt"] = wrt.name;
  line["at"] = io::ToJson(at);
  line["true_pose"] = io::ToJson(true_pose);
  line["draws"] = draws;
  line["num_contacts"] = observation.num_contacts();
  line["cells_evaluated"] = update.num_cells_evaluated;
  line["explained"] = update.explained;
  line["transition_ms"] = update.transition_ms;
  line["observation_ms"] = update.observation_ms;
  return line;
}

std::vector<GroupSummary> Summarize(const std::vector<Trial>& trials,
                                    const std::vector<nlohmann::json>& lines) {
  std::vector<GroupSummary> groups;
  std::map<std::string, size_t> group_of_trial;
  std::map<std::string, size_t> position;
  for (const Trial& trial : trials) {
    auto [it, added] = position.emplace(trial.group, groups.size());
    if (added) groups.push_back({.group = trial.group, .kind = trial.kind});
    group_of_trial.emplace(trial.id, it->second);
  }
  std::set<std::string> seen;
  for (const nlohmann::json& line : lines) {
    const std::string id = line.at("trial").at("id").get<std::string>();
    const auto it = group_of_trial.find(id);
    if (it == group_of_trial.end() || !seen.insert(id).second) continue;
    GroupSummary& group = groups[it->second];
    ++group.trials;
    try {
      switch (group.kind) {
        case TrialKind::kEpisode:
          group.successes += line.at("outcome").at("success").get<bool>();
          break;
        case TrialKind::kCalibration:
          group.successes += line.at("lifted").get<bool>();
          group.infeasible += !line.value("feasible", true);
          break;
        case TrialKind::kTiming:
          // A running mean, so no second pass is needed.
          group.mean_ms += (line.at("ms").get<double>() - group.mean_ms) / group.trials;
          break;
      }
    } catch (const nlohmann::json::exception& e) {
      TACTEX_THROW("the result line of trial " << id << " lacks its outcome: " << e.what());
    }
  }
  return groups;
}

ResumePoint FindResumePoint(const std::vector<Trial>& trials,
                            const std::vector<nlohmann::json>& previous) {
  std::map<std::string, const Trial*> by_id;
  for (const Trial& trial : trials) by_id.emplace(trial.id, &trial);
  ResumePoint point;
  for (const nlohmann::json& line : previous) {
    const std::string id = line.at("trial").at("id").get<std::string>();
    const auto it = by_id.find(id);
    if (it == by_id.end() || !point.done_ids.insert(id).second) continue;
    point.lines.push_back(OutcomeOf(line));
    CountOutcome(*it->second, line, &point.episodes, &point.successes);
  }
  // Summarize checks each line's outcome; a bad one is better reported now than at the end.
  Summarize(trials, point.lines);
  return point;
}

RunSummary ExperimentRunner::Run(const std::vector<Trial>& trials,
                                 const RunOptions& options) const {
  if (options.jobs < 1) TACTEX_THROW("--jobs must be >= 1, got " << options.jobs);
  const auto start = Clock::now();
  ResumePoint resumed = FindResumePoint(trials, options.previous);
  std::vector<nlohmann::json> lines = std::move(resumed.lines);

  std::vector<const Trial*> parallel;
  std::vector<const Trial*> exclusive;
  for (const Trial& trial : trials) {
    if (resumed.done_ids.contains(trial.id)) continue;
    (trial.kind == TrialKind::kTiming ? exclusive : parallel).push_back(&trial);
  }

  Progress progress;
  progress.total = static_cast<int>(trials.size());
  progress.resumed = static_cast<int>(resumed.done_ids.size());
  progress.done = progress.resumed;
  progress.episodes = resumed.episodes;
  progress.successes = resumed.successes;

  std::mutex mutex;  // Guards lines, progress and the callbacks.
  std::exception_ptr error;
  std::atomic<bool> stop{false};
  const auto run_start = Clock::now();
  const auto finish = [&](const Trial& trial, const nlohmann::json& line) {
    const std::lock_guard<std::mutex> lock(mutex);
    if (options.on_result) options.on_result(line);
    ++progress.done;
    CountOutcome(trial, line, &progress.episodes, &progress.successes);
    progress.elapsed_s = std::chrono::duration<double>(Clock::now() - run_start).count();
    const int ran = progress.done - progress.resumed;
    progress.trials_per_s = progress.elapsed_s > 0 ? ran / progress.elapsed_s : 0.0;
    progress.eta_s =
        progress.trials_per_s > 0 ? (progress.total - progress.done) / progress.trials_per_s : -1.0;
    progress.last_trial = trial.id;
    // Only what the summary needs: a suite's whole episodes would fill gigabytes.
    lines.push_back(OutcomeOf(line));
    if (options.on_progress) options.on_progress(progress);
  };
  // CPU time of a trial: its thread's when trials run side by side (each on one thread),
  // the whole process's when one runs at a time (its inner pools included). On a shared
  // machine this, not the wall time, says how long the trial would take on a quiet one.
  const auto run_one = [&](const Trial& trial, int threads, bool thread_cpu) {
    try {
      const double cpu_start = CpuMilliseconds(thread_cpu);
      nlohmann::json line = RunTrial(trial, threads);
      line["cpu_ms"] = CpuMilliseconds(thread_cpu) - cpu_start;
      finish(trial, line);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      stop = true;
    }
  };

  // One thread inside each trial when several trials share the cores.
  const int threads = options.jobs > 1 ? 1 : 0;
  std::atomic<size_t> next{0};
  const auto worker = [&] {
    while (!stop) {
      const size_t i = next++;
      if (i >= parallel.size()) return;
      run_one(*parallel[i], threads, options.jobs > 1);
    }
  };
  const int workers = std::min<int>(options.jobs, static_cast<int>(parallel.size()));
  if (workers <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int w = 0; w < workers; ++w) pool.emplace_back(worker);
    for (std::thread& thread : pool) thread.join();
  }
  for (const Trial* trial : exclusive) {
    if (stop) break;
    run_one(*trial, 0, false);
  }
  if (error) std::rethrow_exception(error);

  RunSummary summary;
  summary.groups = Summarize(trials, lines);
  summary.total = progress.total;
  summary.skipped = progress.resumed;
  summary.ran = progress.done - progress.resumed;
  summary.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  return summary;
}

}  // namespace tactex::experiment
