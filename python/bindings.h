#pragma once

// The pieces of the Python module `tactex._tactex` (python/module.cc), one Bind function per
// part of the library; the Python API is described in docs/python.md.

#include <pybind11/pybind11.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tactex/common/execution_context.h"
#include "tactex/experiment/episode.h"
#include "tactex/geometry/signed_distance_field.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"

namespace tactex::python {

namespace py = pybind11;

/// `Type(a=..., b=...)` from the Python reprs of `self`'s attributes `fields`: the __repr__ of
/// every result class, so that each lists its fields once.
std::string FieldsRepr(const py::handle& self, const char* type,
                       const std::vector<const char*>& fields);

/// Registers FieldsRepr as `cls`'s __repr__.
template <typename Class>
void DefRepr(Class& cls, const char* type, std::vector<const char*> fields) {
  cls.def("__repr__",
          [type, fields](const py::object& self) { return FieldsRepr(self, type, fields); });
}

/// The data folder (hands, objects): `data_dir` when given, else $TACTEX_DATA_DIR (read from
/// Python's os.environ), else the source tree's `data/` (model::DefaultDataDir), as the CLI.
std::filesystem::path ResolveDataDir(const std::optional<std::filesystem::path>& data_dir);
/// The cache folder: `cache_dir` when given, else geometry::DefaultCacheDir of
/// $TACTEX_CACHE_DIR, $XDG_CACHE_HOME and $HOME, as the CLI.
std::filesystem::path ResolveCacheDir(const std::optional<std::filesystem::path>& cache_dir);

/// A JSON value as the Python object json.loads gives for it.
py::object ToPython(const nlohmann::json& value);
/// A Python object (dicts, lists, numbers, strings) as JSON, through json.dumps.
nlohmann::json ToJson(const py::handle& value);

/// Everything the estimator, the worlds and the policies of one object need, owned together
/// and never moved, so that the library's objects that hold references into it (Filter,
/// EpisodeRunner, the worlds, the policies) stay valid while Python holds the task.
class Task {
 public:
  /// Loads the object named `object` from the data folder's objects and `paths`, the hand,
  /// and the object's distance field (from the cache in `cache_dir`, else built there).
  /// @throws tactex::Error as ObjectLibrary::Load, HandModel::Load and the SDF.
  Task(const std::string& object, const std::vector<std::filesystem::path>& paths,
       const std::filesystem::path& data_dir, std::filesystem::path cache_dir);
  Task(const Task&) = delete;
  Task& operator=(const Task&) = delete;

  const model::ObjectModel& object() const { return object_; }
  const model::HandModel& hand() const { return hand_; }
  const geometry::SignedDistanceField& sdf() const { return sdf_; }
  const std::filesystem::path& cache_dir() const { return cache_dir_; }
  ExecutionContext& context() { return *context_; }
  const experiment::EpisodeRunner& runner() const { return *runner_; }
  bool sdf_from_cache() const { return sdf_from_cache_; }

 private:
  model::ObjectModel object_;
  model::HandModel hand_;
  std::filesystem::path cache_dir_;
  bool sdf_from_cache_ = false;
  geometry::SignedDistanceField sdf_;
  std::unique_ptr<ExecutionContext> context_;
  std::unique_ptr<experiment::EpisodeRunner> runner_;
};

void BindGeometry(py::module_& m);  ///< Pose.
void BindModel(py::module_& m);     ///< Wrt, GoalRegion, Object, ObjectLibrary.
void BindConfig(py::module_& m);    ///< Uncertainty, EpisodeConfig.
void BindBelief(py::module_& m);    ///< Grid, Belief, prior_belief.
void BindEpisode(py::module_& m);   ///< Observation, Task, Filter, World, Policy, run_episode.
void BindResults(py::module_& m);   ///< read_results, summarize_episodes.

}  // namespace tactex::python
