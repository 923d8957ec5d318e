// `tactex report --views N`: re-runs a sample of the failed episodes with view recording and
// writes their viewer pages beside report.html (docs/report.md).
#include "report_views.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "commands.h"
#include "paths.h"
#include "tactex/common/error.h"
#include "tactex/common/execution_context.h"
#include "tactex/experiment/episode.h"
#include "tactex/experiment/results.h"
#include "tactex/experiment/runner.h"
#include "tactex/experiment/suite.h"
#include "tactex/io/config_json.h"
#include "view_command.h"

namespace tactex::cli {
namespace {

namespace fs = std::filesystem;
namespace report = experiment::report;
using nlohmann::json;

// How the trials of one results folder ran, read from its manifest.json, or why they cannot
// be run again.
struct FolderSettings {
  std::optional<experiment::Manifest> manifest;
  std::string error;
  /// The library's BaseTrialConfig differs from the one the manifest recorded: a re-run
  /// runs today's defaults and may differ for that reason alone.
  bool config_changed = false;
};

FolderSettings ReadSettings(const fs::path& folder) {
  FolderSettings settings;
  const fs::path path = folder / experiment::ResultsFolder::kManifestFile;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    settings.error = "no " + path.string() + ", so the trial's settings are unknown";
    return settings;
  }
  const json manifest = json::parse(in, nullptr, /*allow_exceptions=*/false);
  try {
    if (manifest.is_discarded()) TACTEX_THROW("manifest.json: not valid JSON");
    settings.manifest = experiment::Manifest::FromJson(manifest);
  } catch (const Error& e) {
    settings.error = path.string() + ": " + e.what();
    return settings;
  }
  const json& recorded = settings.manifest->config;
  settings.config_changed =
      !recorded.is_null() &&
      recorded != io::ConfigToJson(experiment::BaseTrialConfig(), io::ConfigFields::kResults);
  return settings;
}

// The suite of one trial of a folder, as `tactex experiment` built it: the manifest's
// options with this trial's object and id alone, which leave its id and seed as they were
// (a trial's seed depends on the suite seed and its id only).
experiment::Suite SuiteOf(const experiment::Manifest& m, const report::TrialRecord& record,
                          const model::ObjectLibrary& library) {
  const std::vector<std::string> names = library.names();
  if (std::find(names.begin(), names.end(), record.object) == names.end()) {
    TACTEX_THROW("object '" << record.object
                            << "' is not in the object library; pass the folder that holds it "
                               "with --path");
  }
  return experiment::MakeSuite({.name = m.suite,
                                .objects = {record.object},
                                .strategies = m.strategies,
                                .trials = m.trials_per_group,
                                .seed = m.seed,
                                .only = {record.id},
                                .world = world::ParseWorldKind(m.world),
                                .adaptive_belief = ParseBeliefKind(m.belief),
                                .wrist_sensing = ParseWristSensing(m.wrist),
                                .world_options = m.world_options,
                                .aim = ParseAimRule(m.aim),
                                .contact_motion = ParseContactMotion(m.contact_motion),
                                .nominal_noise_ratio = m.nominal_noise_ratio,
                                .pad_contact_on_face = ParsePadContact(m.pad_contact),
                                .estimator_options = m.estimator_options,
                                .planner_options = m.planner_options},
                               library.names());
}

// What the page says above the viewer: which trial and line it re-ran, and whether the
// re-run reproduced that line.
std::string Banner(const report::TrialRecord& record, const std::vector<std::string>& differences,
                   bool config_changed) {
  std::string text = "Re-run of trial " + record.id + " (" + record.source.ToString() + "): ";
  if (differences.empty()) {
    text += "reproduces its results line (same true pose, actions, outcome and final estimate).";
  } else {
    text +=
        "RE-RUN DIFFERS from its results line: this page shows the re-run, not the recorded "
        "episode (";
    for (size_t i = 0; i < differences.size(); ++i) text += (i ? "; " : "") + differences[i];
    text += ")";
    if (config_changed) text += "; the library's defaults changed since the run";
    text += ".";
  }
  std::string escaped;
  for (char c : text) {
    escaped += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
  }
  const char* colour = differences.empty() ? "#e3f1e3" : "#f8d7d7";
  return std::string("<div id=\"rerun\" data-reproduced=\"") +
         (differences.empty() ? "true" : "false") + "\" style=\"background:" + colour +
         ";padding:2px 8px;border-radius:3px;font-size:0.9em\">" + escaped +
         " <a href=\"../report.html\">Back to the report</a></div>\n";
}

// The viewer page with the banner in its header.
std::string PageWithBanner(const json& episode, const std::string& banner) {
  std::string page = ViewerHtml(episode);
  const size_t at = page.find("</header>");
  TACTEX_CHECK(at != std::string::npos);
  page.insert(at, banner);
  return page;
}

// The runners of the trials, one per object and set of suite options, so that shards of one
// run share their object, distance field and planner tables.
class Runners {
 public:
  const experiment::ExperimentRunner& For(const experiment::Manifest& m,
                                          const experiment::Suite& suite,
                                          const std::string& object) {
    // Every suite option the runner holds.
    const std::string key =
        m.world + "|" + m.belief + "|" + m.wrist + "|" + m.aim + "|" + m.contact_motion + "|" +
        std::to_string(m.nominal_noise_ratio) + "|" + m.pad_contact + "|" + m.world_options.dump() +
        "|" + m.estimator_options.dump() + "|" + m.planner_options.dump() + "|" + object;
    std::unique_ptr<experiment::ExperimentRunner>& runner = runners_[key];
    if (!runner) {
      // The hand is loaded with the first runner, so that a report whose samples cannot be
      // re-run at all needs no data folder for them.
      if (!hand_) hand_ = LoadHand();
      runner = std::make_unique<experiment::ExperimentRunner>(suite, *library_, *hand_, CacheDir(),
                                                              context_);
    }
    return *runner;
  }
  void SetLibrary(const model::ObjectLibrary& library) { library_ = &library; }

 private:
  std::optional<model::HandModel> hand_;
  const model::ObjectLibrary* library_ = nullptr;
  ExecutionContext context_;
  std::map<std::string, std::unique_ptr<experiment::ExperimentRunner>> runners_;
};

// The pages an earlier report left, which this one may no longer link: the .html files of
// the views folder, and the folder when nothing else is in it.
void RemoveOldPages(const fs::path& views_dir) {
  std::error_code error;
  if (!fs::is_directory(views_dir, error)) return;
  std::vector<fs::path> pages;
  for (const fs::directory_entry& entry : fs::directory_iterator(views_dir, error)) {
    if (entry.path().extension() == ".html" && entry.is_regular_file(error)) {
      pages.push_back(entry.path());
    }
  }
  for (const fs::path& page : pages) fs::remove(page, error);
  fs::remove(views_dir, error);  // Only when empty.
}

}  // namespace

report::FailureViews MakeFailureViews(const report::ResultSet& results, int per_cause,
                                      const fs::path& out_dir,
                                      const std::vector<fs::path>& extra_roots) {
  const auto start = std::chrono::steady_clock::now();
  report::FailureViews views;
  views.per_cause = per_cause;
  const std::vector<const report::TrialRecord*> sample =
      report::SampleFailedEpisodes(results, per_cause);
  RemoveOldPages(out_dir / "views");
  if (sample.empty()) return views;

  std::error_code error;
  fs::create_directories(out_dir / "views", error);
  if (error) {
    TACTEX_THROW((out_dir / "views").string()
                 << ": cannot create the folder (" << error.message() << ")");
  }
  const model::ObjectLibrary library = OpenLibrary(extra_roots);
  Runners runners;
  runners.SetLibrary(library);
  std::map<fs::path, FolderSettings> folders;
  int done = 0;
  for (const report::TrialRecord* record : sample) {
    ++done;
    report::EpisodeViewLink& link = views.links[{record->suite, record->id}];
    const fs::path folder = record->source.file.parent_path();
    auto found = folders.find(folder);
    if (found == folders.end()) found = folders.emplace(folder, ReadSettings(folder)).first;
    const FolderSettings& settings = found->second;
    if (!settings.manifest) {
      link.detail = settings.error;
      continue;
    }
    json episode;
    std::vector<std::string> differences;
    try {
      const json recorded = json::parse(record->fingerprint);
      const experiment::Suite suite = SuiteOf(*settings.manifest, *record, library);
      const experiment::Trial& trial = suite.trials.at(0);
      const json* seed = report::FindField(recorded, "trial.seed");
      if (seed == nullptr || *seed != trial.seed) {
        TACTEX_THROW("the line's trial.seed " << (seed ? seed->dump() : std::string("(none)"))
                                              << " is not the seed " << trial.seed
                                              << " that its manifest and id give");
      }
      const experiment::ExperimentRunner& runner =
          runners.For(*settings.manifest, suite, record->object);
      runner.Prepare({trial}, [](std::string_view note) {
        std::fprintf(stderr, "tactex: %.*s\n", static_cast<int>(note.size()), note.data());
      });
      std::fprintf(stderr, "tactex: view %d/%zu: re-running %s\n", done, sample.size(),
                   record->id.c_str());
      episode =
          experiment::ToJson(runner.runner(record->object)
                                 .Run(runner.ConfigFor(trial), experiment::EpisodeRecord::kView));
      CheckViewableEpisode(episode, record->id);
      differences = report::EpisodeDifferences(recorded, episode);
    } catch (const std::exception& e) {
      link = {report::RerunStatus::kNotRerun, "", e.what()};
      continue;
    }
    // A page that cannot be written fails the report: the folder is not writable.
    link.file = report::ViewFileName(record->id);
    WriteAtomically(out_dir / link.file,
                    PageWithBanner(episode, Banner(*record, differences, settings.config_changed)));
    link.status =
        differences.empty() ? report::RerunStatus::kReproduced : report::RerunStatus::kDiffers;
    for (size_t i = 0; i < differences.size(); ++i) {
      link.detail += (i ? "; " : "") + differences[i];
    }
    if (!differences.empty() && settings.config_changed) {
      link.detail += " (the library's defaults changed since the run: manifest.json's config)";
    }
  }
  views.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return views;
}

}  // namespace tactex::cli
