// The Python module tactex._tactex: thin bindings of the library's public headers
// (docs/python.md). Errors keep the library's one-line messages: tactex::Error becomes
// tactex.Error (a ValueError), world::SimulationDiverged tactex.SimulationDiverged.

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <sstream>
#include <string>

#include "bindings.h"
#include "tactex/common/config_check.h"
#include "tactex/common/error.h"
#include "tactex/common/execution_context.h"
#include "tactex/common/serialize.h"
#include "tactex/experiment/episode.h"
#include "tactex/geometry/signed_distance_field.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/io/config_json.h"
#include "tactex/model/object_model.h"
#include "tactex/planning/policy.h"
#include "tactex/planning/risk.h"
#include "tactex/world/simulated_world.h"

namespace tactex::python {
namespace {

using geometry::DegToRad;
using geometry::RadToDeg;
using geometry::TablePose;

std::string Environment(const char* name) {
  const py::object value = py::module_::import("os").attr("environ").attr("get")(name, "");
  return value.cast<std::string>();
}

// "x=0.0200 m, ..." is the CLI's; Python shows a constructor call, to a micrometre and a
// micro-degree (Python's round, so that the digits shown are the shortest).
std::string PoseRepr(const TablePose& pose) {
  const py::object round = py::module_::import("builtins").attr("round");
  const auto shown = [&](double value) { return py::repr(round(value, 6)).cast<std::string>(); };
  return "Pose(x=" + shown(pose.x_m) + ", y=" + shown(pose.y_m) +
         ", theta_deg=" + shown(RadToDeg(pose.theta_rad)) + ")";
}

// Uncertainty::Parse reads what --uncertainty takes: "low", "high" or "SX_CM,SY_CM,STHETA_DEG";
// a Python sequence of three numbers is written in that form first, so that both are checked
// and refused with the CLI's messages.
experiment::Uncertainty ParseUncertainty(const py::handle& value) {
  if (py::isinstance<experiment::Uncertainty>(value)) return value.cast<experiment::Uncertainty>();
  if (py::isinstance<py::str>(value))
    return experiment::Uncertainty::Parse(value.cast<std::string>());
  if (py::isinstance<py::sequence>(value) && py::len(value) == 3) {
    std::ostringstream text;
    text.precision(17);
    const py::sequence sigmas = value.cast<py::sequence>();
    text << sigmas[0].cast<double>() << "," << sigmas[1].cast<double>() << ","
         << sigmas[2].cast<double>();
    return experiment::Uncertainty::Parse(text.str());
  }
  TACTEX_THROW("uncertainty: expected low, high or (SX_CM, SY_CM, STHETA_DEG), got "
               << py::repr(value).cast<std::string>());
}

experiment::EpisodeConfig MakeEpisodeConfig(
    const std::string& strategy, int depth, const py::object& uncertainty, double target_success,
    uint64_t seed, const std::string& world, bool adaptive_belief, const std::string& aim,
    bool wrist, const py::object& world_options, const py::object& estimator_options,
    const py::object& planner_options, const TablePose& prior_mean, int max_actions) {
  experiment::EpisodeConfig config;
  config.strategy = planning::ParseStrategy(strategy);
  config.depth = depth;
  config.uncertainty = ParseUncertainty(uncertainty);
  config.target_success = target_success;
  config.seed = seed;
  config.world_kind = world::ParseWorldKind(world);
  config.filter.adaptive_grid.enabled = adaptive_belief;
  config.aim = planning::ParseAimRule(aim);
  config.SetWristSensing(wrist);
  config.prior_mean = prior_mean;
  config.max_actions = max_actions;
  if (!world_options.is_none()) {
    experiment::ApplyCheckedWorldOptions(ToJson(world_options), "world_options", &config);
  }
  if (!estimator_options.is_none()) {
    experiment::ApplyCheckedEstimatorOptions(ToJson(estimator_options), "estimator_options",
                                             &config);
  }
  if (!planner_options.is_none()) {
    experiment::ApplyCheckedPlannerOptions(ToJson(planner_options), "planner_options", &config);
  }
  ThrowIfInvalid(config, "");
  return config;
}

}  // namespace

std::string FieldsRepr(const py::handle& self, const char* type,
                       const std::vector<const char*>& fields) {
  std::string text = std::string(type) + "(";
  for (size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) text += ", ";
    text += std::string(fields[i]) + "=" + py::repr(self.attr(fields[i])).cast<std::string>();
  }
  return text + ")";
}

std::filesystem::path ResolveDataDir(const std::optional<std::filesystem::path>& data_dir) {
  return data_dir ? *data_dir : model::DefaultDataDir(Environment("TACTEX_DATA_DIR"));
}

std::filesystem::path ResolveCacheDir(const std::optional<std::filesystem::path>& cache_dir) {
  if (cache_dir) return *cache_dir;
  return geometry::DefaultCacheDir(Environment("TACTEX_CACHE_DIR"), Environment("XDG_CACHE_HOME"),
                                   Environment("HOME"));
}

py::object ToPython(const nlohmann::json& value) {
  return py::module_::import("json").attr("loads")(value.dump());
}

nlohmann::json ToJson(const py::handle& value) {
  const std::string text = py::module_::import("json").attr("dumps")(value).cast<std::string>();
  return nlohmann::json::parse(text);
}

Task::Task(const std::string& object, const std::vector<std::filesystem::path>& paths,
           const std::filesystem::path& data_dir, std::filesystem::path cache_dir)
    : object_(model::ObjectLibrary::InDataDir(data_dir, paths).Load(object)),
      hand_(model::HandModel::LoadFromDataDir(data_dir)),
      cache_dir_(std::move(cache_dir)),
      sdf_(experiment::LoadObjectSdf(object_, cache_dir_, &sdf_from_cache_)),
      context_(std::make_unique<ExecutionContext>()),
      runner_(std::make_unique<experiment::EpisodeRunner>(object_, hand_, sdf_, cache_dir_,
                                                          *context_)) {}

void BindGeometry(py::module_& m) {
  py::class_<TablePose>(m, "Pose",
                        "An object's pose on the table: x and y in metres in the table's frame, "
                        "theta about +z in degrees (as the CLI and the JSON write it).")
      .def(py::init([](double x, double y, double theta_deg) {
             return TablePose{x, y, DegToRad(theta_deg)};
           }),
           py::kw_only(), py::arg("x") = 0.0, py::arg("y") = 0.0, py::arg("theta_deg") = 0.0)
      .def_static(
          "parse", [](const std::string& text) { return geometry::ParseTablePose(text, "pose"); },
          py::arg("text"), "Reads 'X,Y,THETA_DEG' as the CLI's --true-pose and --at do.")
      .def_readwrite("x", &TablePose::x_m, "metres")
      .def_readwrite("y", &TablePose::y_m, "metres")
      .def_property(
          "theta_deg", [](const TablePose& p) { return RadToDeg(p.theta_rad); },
          [](TablePose& p, double deg) { p.theta_rad = DegToRad(deg); }, "degrees")
      .def_readwrite("theta_rad", &TablePose::theta_rad, "radians")
      .def("is_finite", &TablePose::IsFinite)
      .def("__eq__",
           [](const TablePose& a, const TablePose& b) {
             return a.x_m == b.x_m && a.y_m == b.y_m && a.theta_rad == b.theta_rad;
           })
      .def("__iter__",
           [](const TablePose& p) {
             return py::iter(py::make_tuple(p.x_m, p.y_m, RadToDeg(p.theta_rad)));
           })
      .def("__repr__", &PoseRepr);
}

void BindModel(py::module_& m) {
  py::class_<model::Wrt> wrt(m, "Wrt", "A world-relative trajectory of an object (read only).");
  wrt.def_readonly("name", &model::Wrt::name)
      .def_property_readonly("kind",
                             [](const model::Wrt& w) { return std::string(WrtKindName(w.kind)); })
      .def_readonly("cost", &model::Wrt::cost)
      .def_readonly("description", &model::Wrt::description);
  DefRepr(wrt, "Wrt", {"name", "kind", "cost"});

  py::class_<model::GoalRegion> goal(m, "GoalRegion",
                                     "Tolerances on the final grasp's pose error.");
  goal.def_readonly("x", &model::GoalRegion::x_m, "metres")
      .def_readonly("y", &model::GoalRegion::y_m, "metres")
      .def_property_readonly("theta_deg",
                             [](const model::GoalRegion& g) { return RadToDeg(g.theta_rad); });
  DefRepr(goal, "GoalRegion", {"x", "y", "theta_deg"});

  py::class_<model::ObjectModel> object(m, "Object",
                                        "An object as object.yaml describes it (read only).");
  object.def_readonly("name", &model::ObjectModel::name)
      .def_readonly("description", &model::ObjectModel::description)
      .def_readonly("directory", &model::ObjectModel::directory)
      .def_readonly("mass_kg", &model::ObjectModel::mass_kg)
      .def_readonly("symmetric", &model::ObjectModel::symmetric)
      .def_readonly("goal_wrt", &model::ObjectModel::goal_wrt)
      .def_readonly("goal_region", &model::ObjectModel::goal_region)
      .def_readonly("wrts", &model::ObjectModel::wrts)
      .def(
          "find_wrt",
          [](const model::ObjectModel& o, const std::string& name) { return o.FindWrt(name); },
          py::arg("name"));
  DefRepr(object, "Object", {"name", "symmetric", "goal_wrt", "goal_region", "wrts"});

  py::class_<model::ObjectLibrary>(m, "ObjectLibrary",
                                   "The objects of the data folder's objects/, then those of "
                                   "`paths` (the CLI's --path), which shadow them.")
      .def(py::init([](const std::vector<std::filesystem::path>& paths,
                       const std::optional<std::filesystem::path>& data_dir) {
             return model::ObjectLibrary::InDataDir(ResolveDataDir(data_dir), paths);
           }),
           py::kw_only(), py::arg("paths") = std::vector<std::filesystem::path>{},
           py::arg("data_dir") = py::none())
      .def_property_readonly("names", &model::ObjectLibrary::names)
      .def("load", &model::ObjectLibrary::Load, py::arg("name"))
      .def("__repr__", [](const model::ObjectLibrary& library) {
        return "ObjectLibrary(names=" + py::repr(py::cast(library.names())).cast<std::string>() +
               ")";
      });
}

void BindConfig(py::module_& m) {
  py::class_<experiment::Uncertainty> uncertainty(
      m, "Uncertainty", "The prior's standard deviations (metres, metres, degrees).");
  uncertainty
      .def_static(
          "parse", [](const py::object& value) { return ParseUncertainty(value); },
          py::arg("value"), "'low', 'high', or (SX_CM, SY_CM, STHETA_DEG) as --uncertainty.")
      .def_readonly("sigma_x", &experiment::Uncertainty::sigma_x_m, "metres")
      .def_readonly("sigma_y", &experiment::Uncertainty::sigma_y_m, "metres")
      .def_property_readonly("sigma_theta_deg", [](const experiment::Uncertainty& u) {
        return RadToDeg(u.sigma_theta_rad);
      });
  DefRepr(uncertainty, "Uncertainty", {"sigma_x", "sigma_y", "sigma_theta_deg"});

  py::class_<experiment::EpisodeConfig> config(
      m, "EpisodeConfig",
      "Everything that determines an episode, by the CLI's option names; checked at "
      "construction (tactex.Error names the field).");
  config
      .def(py::init(&MakeEpisodeConfig), py::kw_only(), py::arg("strategy") = "rrg-goal",
           py::arg("depth") = 1, py::arg("uncertainty") = "high", py::arg("target_success") = 0.9,
           py::arg("seed") = 1, py::arg("world") = "mujoco", py::arg("adaptive_belief") = false,
           py::arg("aim") = "map", py::arg("wrist") = true, py::arg("world_options") = py::none(),
           py::arg("estimator_options") = py::none(), py::arg("planner_options") = py::none(),
           py::arg("prior_mean") = TablePose{}, py::arg("max_actions") = 10)
      .def_property_readonly("strategy",
                             [](const experiment::EpisodeConfig& c) {
                               return std::string(planning::StrategyName(c.strategy));
                             })
      .def_readonly("depth", &experiment::EpisodeConfig::depth)
      .def_readonly("uncertainty", &experiment::EpisodeConfig::uncertainty)
      .def_readonly("target_success", &experiment::EpisodeConfig::target_success)
      .def_readonly("seed", &experiment::EpisodeConfig::seed)
      .def_property_readonly("world",
                             [](const experiment::EpisodeConfig& c) {
                               return std::string(world::WorldKindName(c.world_kind));
                             })
      .def_property_readonly(
          "adaptive_belief",
          [](const experiment::EpisodeConfig& c) { return c.filter.adaptive_grid.enabled; })
      .def_property_readonly(
          "aim", [](const experiment::EpisodeConfig& c) { return std::string(EnumName(c.aim)); })
      .def_property_readonly("wrist",
                             [](const experiment::EpisodeConfig& c) {
                               return c.world_kind == world::WorldKind::kGeometric
                                          ? c.geometric_world.simulator.wrist_sensing
                                          : c.world.wrist.enabled;
                             })
      .def_readonly("prior_mean", &experiment::EpisodeConfig::prior_mean)
      .def_readonly("max_actions", &experiment::EpisodeConfig::max_actions)
      .def(
          "to_dict",
          [](const experiment::EpisodeConfig& c) { return ToPython(io::ConfigToJson(c)); },
          "Every field, as the episode JSON's \"config\" (SI units, radians).");
  DefRepr(config, "EpisodeConfig",
          {"strategy", "depth", "uncertainty", "target_success", "seed", "world", "aim", "wrist"});
}

}  // namespace tactex::python

PYBIND11_MODULE(_tactex, m) {
  namespace py = pybind11;
  m.doc() = "tactex: task-driven tactile exploration (docs/python.md).";
  static py::exception<tactex::Error> error(m, "Error", PyExc_ValueError);
  static py::exception<tactex::world::SimulationDiverged> diverged(m, "SimulationDiverged",
                                                                   error.ptr());
  // Most derived first: a SimulationDiverged is a tactex::Error too.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const tactex::world::SimulationDiverged& e) {
      diverged(e.what());
    } catch (const tactex::Error& e) {
      error(e.what());
    }
  });
  tactex::python::BindGeometry(m);
  tactex::python::BindModel(m);
  tactex::python::BindConfig(m);
  tactex::python::BindBelief(m);
  tactex::python::BindEpisode(m);
  tactex::python::BindResults(m);
}
