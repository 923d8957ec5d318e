// tactex.read_results and tactex.summarize_episodes: the results folders of
// `tactex experiment`, read and grouped as `tactex report` reads and groups them.

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <string>
#include <vector>

#include "bindings.h"
#include "tactex/experiment/report.h"
#include "tactex/experiment/statistics.h"
#include "tactex/experiment/suite.h"

namespace tactex::python {
namespace {

namespace report = experiment::report;

// The names of report::Failure, as docs/report.md's "Why episodes failed" names the kinds.
const char* FailureName(report::Failure failure) {
  switch (failure) {
    case report::Failure::kNone:
      return "none";
    case report::Failure::kDiverged:
      return "diverged";
    case report::Failure::kObjectMoved:
      return "object_moved";
    case report::Failure::kActionLimit:
      return "action_limit";
    case report::Failure::kMissedGrasp:
      return "missed_grasp";
    case report::Failure::kUnknown:
      return "unknown";
  }
  return "unknown";
}

std::string SuiteOf(experiment::SuiteKind suite) {
  return std::string(experiment::SuiteName(suite));
}

}  // namespace

void BindResults(py::module_& m) {
  py::class_<experiment::ProportionInterval> proportion(
      m, "Proportion", "k successes of n trials with a Clopper-Pearson interval.");
  proportion.def_readonly("successes", &experiment::ProportionInterval::successes)
      .def_readonly("trials", &experiment::ProportionInterval::trials)
      .def_readonly("rate", &experiment::ProportionInterval::rate)
      .def_readonly("lower", &experiment::ProportionInterval::lower)
      .def_readonly("upper", &experiment::ProportionInterval::upper)
      .def_readonly("confidence", &experiment::ProportionInterval::confidence);
  DefRepr(proportion, "Proportion", {"successes", "trials", "rate", "lower", "upper"});

  py::class_<experiment::MeanInterval> mean(m, "Mean", "A mean with a Student-t interval.");
  mean.def_readonly("count", &experiment::MeanInterval::count)
      .def_readonly("mean", &experiment::MeanInterval::mean)
      .def_readonly("stddev", &experiment::MeanInterval::stddev)
      .def_property_readonly("lower", &experiment::MeanInterval::lower)
      .def_property_readonly("upper", &experiment::MeanInterval::upper)
      .def_readonly("confidence", &experiment::MeanInterval::confidence);
  DefRepr(mean, "Mean", {"count", "mean", "lower", "upper"});

  py::class_<report::TrialRecord> record(m, "TrialRecord", "One finished trial of a results file.");
  record
      .def_property_readonly("suite", [](const report::TrialRecord& r) { return SuiteOf(r.suite); })
      .def_readonly("id", &report::TrialRecord::id)
      .def_readonly("index", &report::TrialRecord::index)
      .def_readonly("object", &report::TrialRecord::object)
      .def_readonly("strategy", &report::TrialRecord::strategy)
      .def_readonly("depth", &report::TrialRecord::depth)
      .def_readonly("uncertainty", &report::TrialRecord::uncertainty)
      .def_readonly("target_success", &report::TrialRecord::target_success)
      .def_readonly("success", &report::TrialRecord::success)
      .def_readonly("in_goal", &report::TrialRecord::in_goal)
      .def_readonly("lifted", &report::TrialRecord::lifted)
      .def_readonly("actions", &report::TrialRecord::actions)
      .def_readonly("wall_ms", &report::TrialRecord::wall_ms)
      .def_property_readonly("failure",
                             [](const report::TrialRecord& r) { return FailureName(r.failure); })
      .def_readonly("final_grasp_risk", &report::TrialRecord::final_grasp_risk)
      .def_property_readonly("source",
                             [](const report::TrialRecord& r) { return r.source.ToString(); });
  DefRepr(record, "TrialRecord",
          {"suite", "id", "object", "strategy", "success", "actions", "failure"});

  py::class_<report::ResultSet> results(m, "ResultSet",
                                        "Every trial of some results folders, merged.");
  results.def_readonly("records", &report::ResultSet::records)
      .def_readonly("files", &report::ResultSet::files)
      .def_readonly("duplicates", &report::ResultSet::duplicates)
      .def_readonly("warnings", &report::ResultSet::warnings)
      .def("__len__", [](const report::ResultSet& r) { return r.records.size(); });
  DefRepr(results, "ResultSet", {"files", "duplicates", "warnings"});

  py::class_<report::EpisodeGroup> group(m, "EpisodeGroup",
                                         "The episodes of one object, strategy, depth, "
                                         "uncertainty and target success.");
  group
      .def_property_readonly("suite",
                             [](const report::EpisodeGroup& g) { return SuiteOf(g.key.suite); })
      .def_property_readonly("object", [](const report::EpisodeGroup& g) { return g.key.object; })
      .def_property_readonly("strategy",
                             [](const report::EpisodeGroup& g) { return g.key.strategy; })
      .def_property_readonly("depth", [](const report::EpisodeGroup& g) { return g.key.depth; })
      .def_property_readonly("uncertainty",
                             [](const report::EpisodeGroup& g) { return g.key.uncertainty; })
      .def_property_readonly("target_success",
                             [](const report::EpisodeGroup& g) { return g.key.target_success; })
      .def_readonly("success", &report::EpisodeGroup::success)
      .def_readonly("in_goal", &report::EpisodeGroup::in_goal)
      .def_readonly("lifted", &report::EpisodeGroup::lifted)
      .def_readonly("actions", &report::EpisodeGroup::actions);
  DefRepr(group, "EpisodeGroup", {"suite", "object", "strategy", "depth", "success", "actions"});

  m.def(
      "read_results",
      [](const std::vector<std::filesystem::path>& folders) {
        return report::ReadResultFolders(folders);
      },
      py::arg("folders"),
      "Reads and merges the results.jsonl of `tactex experiment` folders, as `tactex report`.");
  m.def(
      "summarize_episodes",
      [](const report::ResultSet& results, const std::string& suite) {
        return report::SummarizeEpisodes(results, experiment::ParseSuite(suite));
      },
      py::arg("results"), py::kw_only(), py::arg("suite"),
      "The episodes of suite ('fig4', 'fig5', 'fig6') grouped as the report's tables.");
}

}  // namespace tactex::python
