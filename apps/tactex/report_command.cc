#include "report_command.h"

#include <cstdio>
#include <iostream>
#include <string>

#include "paths.h"
#include "report_views.h"
#include "tactex/common/error.h"
#include "tactex/experiment/figures.h"
#include "tactex/experiment/report.h"

namespace tactex::cli {
namespace {

namespace fs = std::filesystem;
namespace report = experiment::report;

}  // namespace

int RunReport(const ReportOptions& options) {
  if (options.views < 0) TACTEX_THROW("--views must be >= 0, got " << options.views);
  const report::ResultSet results = report::ReadResultFolders(options.folders);
  for (const std::string& warning : results.warnings) {
    std::cerr << "tactex: warning: " << warning << "\n";
  }
  if (results.records.empty()) {
    TACTEX_THROW("no trials in " << options.folders.front().string()
                                 << (options.folders.size() > 1 ? " and the other folders" : "")
                                 << ": the .jsonl files hold no finished trial");
  }

  const fs::path out_dir = options.out_dir.value_or(options.folders.front() / "report");
  std::error_code error;
  fs::create_directories(out_dir, error);
  if (error || !fs::is_directory(out_dir, error)) {
    TACTEX_THROW("--out " << out_dir.string() << ": cannot create the folder"
                          << (error ? " (" + error.message() + ")" : ""));
  }

  const std::vector<report::FigureScript> scripts = report::WriteFigureScripts(results, out_dir);
  std::vector<report::FigureFile> figures;
  std::string note;     // Why figures are missing, for report.md.
  std::string failure;  // The one-line error, when the figures could not be drawn.
  if (scripts.empty()) {
    // No Fig. 4-6 suite in these results: tables only.
  } else if (options.no_figures) {
    note = "not drawn (--no-figures); the gnuplot scripts and data are beside this file";
  } else if (const std::optional<fs::path> gnuplot = report::FindGnuplot(SearchPath());
             !gnuplot) {
    note = "skipped: gnuplot was not found; the scripts and data are beside this file";
    failure = "gnuplot not found on PATH, so " + (out_dir / "report.md").string() +
              " has no figures; install gnuplot-nox (scripts/install-deps.sh) or pass "
              "--no-figures";
  } else {
    try {
      figures = report::RunGnuplot(*gnuplot, scripts, out_dir);
    } catch (const Error& e) {
      note = std::string("skipped: ") + e.what();
      failure = std::string(e.what()) + "; " + (out_dir / "report.md").string() +
                " was written without figures";
    }
  }

  const report::FailureViews views =
      MakeFailureViews(results, options.views, out_dir, options.extra_roots);
  const std::string markdown = report::RenderMarkdown(results, figures, note, views);
  WriteAtomically(out_dir / "report.md", markdown);
  WriteAtomically(out_dir / "report.html", report::RenderHtml(markdown, out_dir));
  std::cout << "report: " << results.records.size() << " trials from " << results.files.size()
            << " files";
  if (results.duplicates > 0) std::cout << " (" << results.duplicates << " repeats dropped)";
  std::cout << " -> " << (out_dir / "report.md").string() << ", report.html";
  for (const report::FigureFile& figure : figures) std::cout << ", " << figure.file;
  std::cout << "\n";
  if (!views.links.empty()) {
    int counts[3] = {0, 0, 0};
    for (const auto& [id, link] : views.links) ++counts[static_cast<int>(link.status)];
    std::printf(
        "views: %zu failed episodes (%.1f s of re-runs): %d reproduced, %d re-run differs, "
        "%d not re-run (pages in %s)\n",
        views.links.size(), views.seconds, counts[0], counts[1], counts[2],
        (out_dir / "views").string().c_str());
    std::fflush(stdout);
  }
  if (!failure.empty()) {
    std::cerr << "tactex: error: " << failure << "\n";
    return 2;
  }
  return 0;
}

}  // namespace tactex::cli
