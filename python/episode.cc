// tactex.Task and what runs on it: observations, the filter, the worlds, the policies and
// whole episodes. The library's objects hold references into their Task; every Python object
// made from a task keeps it alive (py::keep_alive).

#include "tactex/experiment/episode.h"

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bindings.h"
#include "tactex/estimation/filter.h"
#include "tactex/estimation/observation.h"
#include "tactex/planning/policy.h"
#include "tactex/planning/risk.h"
#include "tactex/world/simulated_world.h"

namespace tactex::python {
namespace {

using estimation::ContactReading;
using estimation::MotionObservation;
using estimation::Observation;
using experiment::EpisodeConfig;
using geometry::RadToDeg;
using geometry::TablePose;

// The filter of one config on a task's models.
class FilterHandle {
 public:
  FilterHandle(Task& task, const EpisodeConfig& config)
      : task_(task),
        filter_(task.hand(), task.object(), task.sdf(), task.context(), config.filter) {}

  estimation::UpdateResult Update(const belief::Belief& belief, const std::string& wrt,
                                  const TablePose& at, const Observation& observation) const {
    const model::Wrt& action = task_.object().FindWrt(wrt);
    const py::gil_scoped_release release;
    return filter_.Update(belief, action, at, observation);
  }

 private:
  Task& task_;
  estimation::Filter filter_;
};

// What the final grasp did, judged as `tactex simulate --lift` judges it.
struct GraspResult {
  Observation observation;
  bool lifted = false;
  bool in_goal = false;  ///< From the truth: the grasp was in the goal region.
};

// A simulated world (MuJoCo or geometric) of a task's object at a true pose.
class WorldHandle {
 public:
  WorldHandle(Task& task, const EpisodeConfig& config, const TablePose& true_pose, uint64_t seed)
      : task_(task),
        kind_(world::WorldKindName(config.world_kind)),
        world_(experiment::MakeWorld(config, task.object(), task.hand(), &task.sdf(), true_pose,
                                     seed)) {}

  Observation Execute(const std::string& wrt, const TablePose& at) {
    const model::Wrt& action = task_.object().FindWrt(wrt);
    const py::gil_scoped_release release;
    return world_->Execute(action, at);
  }

  GraspResult GraspAndLift(const TablePose& at, const std::optional<std::string>& wrt) {
    const model::Wrt& action = wrt ? task_.object().FindWrt(*wrt) : task_.object().goal();
    world::GraspOutcome outcome;
    {
      const py::gil_scoped_release release;
      outcome = world_->GraspAndLift(action, at);
    }
    const bool in_goal =
        experiment::InGoal(task_.object(), world_->last_truth(), at, outcome.observation.feasible);
    return {outcome.observation, outcome.lifted, in_goal};
  }

  TablePose true_pose() const { return world_->TruePose(); }
  const world::ActionTruth& last_truth() const { return world_->last_truth(); }
  const std::string& kind() const { return kind_; }

 private:
  Task& task_;
  std::string kind_;
  std::unique_ptr<world::SimulatedWorld> world_;
};

// A policy of one config: its own filter (the RRG-Info search predicts with it), and the
// task's compiled planner tables when the strategy searches.
class PolicyHandle {
 public:
  PolicyHandle(Task& task, const EpisodeConfig& config)
      : filter_(task.hand(), task.object(), task.sdf(), task.context(), config.filter) {
    const planning::CompiledModel* compiled = nullptr;
    if (experiment::SearchDepth(config)) {
      const py::gil_scoped_release release;  // A first compile takes about a minute.
      compiled = &task.runner().Compiled(config);
    }
    policy_ = experiment::MakePolicy(config, task.object(), filter_, compiled, task.context());
  }

  planning::Decision Decide(const belief::Belief& belief, int actions_taken,
                            const planning::Decision* last) const {
    const py::gil_scoped_release release;
    return policy_->Decide(belief, actions_taken, last);
  }
  std::string strategy() const { return std::string(planning::StrategyName(policy_->strategy())); }

 private:
  estimation::Filter filter_;
  std::unique_ptr<planning::Policy> policy_;
};

void BindObservation(py::module_& m) {
  py::class_<ContactReading> reading(m, "ContactReading",
                                     "One sensor's reading, in the world frame (metres).");
  reading.def_readonly("sensor", &ContactReading::sensor, "Index into Task.sensor_names.")
      .def_property_readonly("kind",
                             [](const ContactReading& r) {
                               return r.kind == model::SensorKind::kFingertip ? "fingertip" : "pad";
                             })
      .def_readonly("location", &ContactReading::location_world)
      .def_property_readonly(
          "normal",
          [](const ContactReading& r) -> std::optional<Eigen::Vector3d> {
            if (!r.normal_measured) return std::nullopt;
            return r.normal_world;
          },
          "The measured surface normal (fingertips); None for a pad.")
      .def_property_readonly(
          "pad_axis",
          [](const ContactReading& r) -> std::optional<Eigen::Vector3d> {
            if (r.kind != model::SensorKind::kPad) return std::nullopt;
            return r.pad_axis_world;
          },
          "A pad's long axis, unit (the pad's face spans its site box around `location`); "
          "None for a fingertip.");
  DefRepr(reading, "ContactReading", {"sensor", "kind", "location", "normal", "pad_axis"});

  py::class_<MotionObservation> motion(m, "MotionObservation",
                                       "One of an action's four motions: where it stopped and "
                                       "what its sensors read.");
  motion
      .def_property_readonly(
          "motion",
          [](const MotionObservation& o) { return std::string(estimation::MotionName(o.motion)); })
      .def_readonly("contacts", &MotionObservation::contacts)
      .def_readonly("felt", &MotionObservation::felt,
                    "The wrist felt the arm's stop; no tactile sensor located it.")
      .def_property_readonly(
          "palm_position",
          [](const MotionObservation& o) -> Eigen::Vector3d {
            return o.stop.hand_in_world.translation();
          },
          "Where the palm stopped, world frame, metres.")
      .def_property_readonly("flex_deg", [](const MotionObservation& o) {
        return py::make_tuple(RadToDeg(o.stop.flex_rad[0]), RadToDeg(o.stop.flex_rad[1]),
                              RadToDeg(o.stop.flex_rad[2]));
      });
  DefRepr(motion, "MotionObservation", {"motion", "contacts", "felt"});

  py::class_<Observation> observation(m, "Observation", "What one action observed.");
  observation.def_readonly("feasible", &Observation::feasible)
      .def_readonly("infeasible_reason", &Observation::infeasible_reason)
      .def_readonly("motions", &Observation::motions)
      .def_property_readonly("num_contacts", &Observation::num_contacts)
      .def_property_readonly("felt", &Observation::felt)
      .def_property_readonly(
          "contacts",
          [](const Observation& o) {
            std::vector<ContactReading> all;
            for (const MotionObservation& motion : o.motions) {
              all.insert(all.end(), motion.contacts.begin(), motion.contacts.end());
            }
            return all;
          },
          "Every motion's readings, in motion order.");
  DefRepr(observation, "Observation", {"feasible", "num_contacts", "felt"});

  py::class_<GraspResult> grasp(m, "GraspResult", "The final grasp and lift.");
  grasp.def_readonly("observation", &GraspResult::observation)
      .def_readonly("lifted", &GraspResult::lifted)
      .def_readonly("in_goal", &GraspResult::in_goal,
                    "Judged from the truth: the grasp was inside the goal region.");
  DefRepr(grasp, "GraspResult", {"in_goal", "lifted", "observation"});

  py::class_<world::ActionTruth> truth(m, "ActionTruth",
                                       "What the simulator saw and the estimator must not.");
  truth.def_readonly("object_before", &world::ActionTruth::object_before)
      .def_readonly("object_after", &world::ActionTruth::object_after)
      .def_readonly("object_toppled", &world::ActionTruth::object_toppled)
      .def_readonly("unsensed_contacts", &world::ActionTruth::unsensed_contacts)
      .def_readonly("sim_seconds", &world::ActionTruth::sim_seconds);
  DefRepr(truth, "ActionTruth", {"object_before", "object_after", "object_toppled"});
}

void BindFilterAndPolicy(py::module_& m) {
  py::class_<estimation::UpdateResult> update(m, "UpdateResult", "What Filter.update did.");
  update.def_readonly("belief", &estimation::UpdateResult::belief)
      .def_readonly("applied", &estimation::UpdateResult::applied,
                    "False for an infeasible observation: the belief is unchanged.")
      .def_readonly("explained", &estimation::UpdateResult::explained)
      .def_property_readonly("recovery",
                             [](const estimation::UpdateResult& r) {
                               return std::string(estimation::RecoveryName(r.recovery));
                             })
      .def_readonly("message", &estimation::UpdateResult::message)
      .def_readonly("log_evidence", &estimation::UpdateResult::log_evidence)
      .def_readonly("num_cells_evaluated", &estimation::UpdateResult::num_cells_evaluated);
  DefRepr(update, "UpdateResult", {"applied", "explained", "recovery", "belief"});

  py::class_<FilterHandle>(m, "Filter", "The belief update SE(b, a, o) of a task's object.")
      .def("update", &FilterHandle::Update, py::arg("belief"), py::kw_only(), py::arg("wrt"),
           py::arg("at"), py::arg("observation"),
           "The posterior after executing `wrt` aimed at `at` observed `observation`.");

  py::class_<planning::CandidateScore> candidate(m, "CandidateScore",
                                                 "One WRT's value in the search.");
  candidate.def_readonly("wrt", &planning::CandidateScore::wrt)
      .def_readonly("value", &planning::CandidateScore::value)
      .def_readonly("feasible", &planning::CandidateScore::feasible)
      .def_readonly("pruned", &planning::CandidateScore::pruned)
      .def_readonly("predicted_risk", &planning::CandidateScore::predicted_risk);
  DefRepr(candidate, "CandidateScore", {"wrt", "value", "feasible", "pruned"});

  py::class_<planning::Decision> decision(m, "Decision", "What a policy decided.");
  decision.def_property_readonly("wrt", [](const planning::Decision& d) { return d.wrt->name; })
      .def_readonly("at", &planning::Decision::at)
      .def_readonly("final_grasp", &planning::Decision::final_grasp)
      .def_property_readonly("reason",
                             [](const planning::Decision& d) {
                               return std::string(planning::DecisionReasonName(d.reason));
                             })
      .def_readonly("message", &planning::Decision::message)
      .def_readonly("candidates", &planning::Decision::candidates)
      .def_readonly("nodes_expanded", &planning::Decision::nodes_expanded)
      .def_readonly("predicted_risk", &planning::Decision::predicted_risk);
  DefRepr(decision, "Decision", {"wrt", "at", "final_grasp", "reason", "message"});

  py::class_<PolicyHandle>(m, "Policy", "A decision procedure (EpisodeConfig.strategy).")
      .def_property_readonly("strategy", &PolicyHandle::strategy)
      .def("decide", &PolicyHandle::Decide, py::arg("belief"), py::kw_only(),
           py::arg("actions_taken") = 0, py::arg("last") = nullptr,
           "The next action for the belief after `actions_taken` actions, the last of which "
           "was the Decision `last`.",
           py::keep_alive<0, 1>());
}

void BindEpisodeResult(py::module_& m) {
  using experiment::EpisodeResult;
  using experiment::EpisodeStep;
  py::class_<EpisodeStep> step(m, "EpisodeStep", "One action of an episode and the belief after.");
  step.def_readonly("wrt", &EpisodeStep::wrt)
      .def_readonly("at", &EpisodeStep::at)
      .def_readonly("final_grasp", &EpisodeStep::final_grasp)
      .def_readonly("feasible", &EpisodeStep::feasible)
      .def_readonly("num_contacts", &EpisodeStep::num_contacts)
      .def_readonly("felt", &EpisodeStep::felt)
      .def_readonly("contact_sensors", &EpisodeStep::contact_sensors)
      .def_readonly("map", &EpisodeStep::map)
      .def_readonly("object_after", &EpisodeStep::object_after)
      .def_readonly("risk", &EpisodeStep::risk)
      .def_readonly("predicted_risk", &EpisodeStep::predicted_risk)
      .def_readonly("entropy", &EpisodeStep::entropy)
      .def_readonly("explained", &EpisodeStep::explained)
      .def_readonly("reason", &EpisodeStep::reason)
      .def_readonly("select_ms", &EpisodeStep::select_ms)
      .def_readonly("update_ms", &EpisodeStep::update_ms)
      .def_readonly("simulate_ms", &EpisodeStep::simulate_ms);
  DefRepr(step, "EpisodeStep", {"wrt", "at", "final_grasp", "num_contacts", "map", "risk"});

  py::class_<EpisodeResult> result(m, "EpisodeResult", "What happened in an episode.");
  result.def_readonly("object", &EpisodeResult::object)
      .def_readonly("config", &EpisodeResult::config)
      .def_readonly("true_pose", &EpisodeResult::true_pose)
      .def_readonly("steps", &EpisodeResult::steps)
      .def_readonly("in_goal", &EpisodeResult::in_goal)
      .def_readonly("lifted", &EpisodeResult::lifted)
      .def_readonly("success", &EpisodeResult::success)
      .def_readonly("actions", &EpisodeResult::actions)
      .def_readonly("diverged", &EpisodeResult::diverged,
                    "Why the simulation diverged (the episode ended there); '' when it did not.")
      .def_readonly("wall_ms", &EpisodeResult::wall_ms)
      .def(
          "to_json", [](const EpisodeResult& r) { return ToPython(experiment::ToJson(r)); },
          "The episode JSON of `tactex episode --json` as a dict.");
  DefRepr(result, "EpisodeResult",
          {"object", "success", "in_goal", "lifted", "actions", "true_pose"});
}

void BindTask(py::module_& m) {
  py::class_<Task>(m, "Task",
                   "One object with the hand and its distance field: what the filter, worlds, "
                   "policies and episodes of that object run on.")
      .def(py::init([](const std::string& object, const std::vector<std::filesystem::path>& paths,
                       const std::optional<std::filesystem::path>& data_dir,
                       const std::optional<std::filesystem::path>& cache_dir) {
             return std::make_unique<Task>(object, paths, ResolveDataDir(data_dir),
                                           ResolveCacheDir(cache_dir));
           }),
           py::arg("object"), py::kw_only(),
           py::arg("paths") = std::vector<std::filesystem::path>{},
           py::arg("data_dir") = py::none(), py::arg("cache_dir") = py::none())
      .def_property_readonly("object", &Task::object)
      .def_property_readonly("cache_dir", &Task::cache_dir)
      .def_property_readonly("sdf_from_cache", &Task::sdf_from_cache,
                             "Whether the distance field was read from the cache (else built).")
      .def_property_readonly("sensor_names",
                             [](const Task& t) {
                               std::vector<std::string> names;
                               for (const model::SensorInfo& s : t.hand().sensors()) {
                                 names.push_back(s.name);
                               }
                               return names;
                             })
      .def(
          "filter",
          [](Task& t, const EpisodeConfig& config) {
            return std::make_unique<FilterHandle>(t, config);
          },
          py::arg("config"), py::keep_alive<0, 1>(), "The filter of config.filter.")
      .def(
          "world",
          [](Task& t, const TablePose& true_pose, const EpisodeConfig& config,
             std::optional<uint64_t> seed) {
            return std::make_unique<WorldHandle>(t, config, true_pose, seed.value_or(config.seed));
          },
          py::arg("true_pose"), py::kw_only(), py::arg("config"), py::arg("seed") = py::none(),
          py::keep_alive<0, 1>(),
          "A fresh world of config.world with the object at true_pose; sensor noise from seed "
          "(default config.seed).")
      .def(
          "policy",
          [](Task& t, const EpisodeConfig& config) {
            return std::make_unique<PolicyHandle>(t, config);
          },
          py::arg("config"), py::keep_alive<0, 1>(),
          "The policy of config.strategy (RRG-Info compiles the planner's tables on first use).")
      .def(
          "aim",
          [](const Task& t, const belief::Belief& b, const std::string& aim) {
            return planning::Aim(t.object(), b, planning::ParseAimRule(aim));
          },
          py::arg("belief"), py::kw_only(), py::arg("aim") = "map",
          "Where the goal WRT is aimed for this belief ('map', 'goal-mass' or 'local-mean').")
      .def(
          "risk",
          [](const Task& t, const belief::Belief& b, const std::string& aim) {
            const model::ObjectModel& o = t.object();
            return planning::RiskAt(b, o.goal_region, o.symmetric,
                                    planning::Aim(o, b, planning::ParseAimRule(aim)));
          },
          py::arg("belief"), py::kw_only(), py::arg("aim") = "map",
          "rho0(b): the belief mass outside the goal region of the goal WRT at the aim.")
      .def(
          "run_episode",
          [](const Task& t, const EpisodeConfig& config) {
            const py::gil_scoped_release release;
            return t.runner().Run(config);
          },
          py::arg("config"), "One whole episode, as `tactex episode` runs it.")
      .def("__repr__", [](const Task& t) {
        return "Task(object=" + py::repr(py::str(t.object().name)).cast<std::string>() + ")";
      });

  py::class_<WorldHandle>(m, "World", "A simulated world: MuJoCo physics or the geometric one.")
      .def_property_readonly("kind", &WorldHandle::kind)
      .def("execute", &WorldHandle::Execute, py::arg("wrt"), py::kw_only(), py::arg("at"),
           "Executes the WRT aimed at `at` (the estimate) and returns what the sensors felt.")
      .def("grasp_and_lift", &WorldHandle::GraspAndLift, py::kw_only(), py::arg("at"),
           py::arg("wrt") = py::none(), "The final grasp (the goal WRT by default) and a lift.")
      .def_property_readonly("true_pose", &WorldHandle::true_pose,
                             "The object's true pose now (for evaluation, never the policy).")
      .def_property_readonly("last_truth", &WorldHandle::last_truth)
      .def("__repr__", [](const WorldHandle& w) {
        return "World(kind=" + py::repr(py::str(w.kind())).cast<std::string>() + ")";
      });
}

}  // namespace

void BindEpisode(py::module_& m) {
  BindObservation(m);
  BindFilterAndPolicy(m);
  BindEpisodeResult(m);
  BindTask(m);
}

}  // namespace tactex::python
