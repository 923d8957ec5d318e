#include "report_command.h"

#include <fstream>
#include <iostream>
#include <string>

#include "paths.h"
#include "tactex/common/error.h"
#include "tactex/experiment/figures.h"
#include "tactex/experiment/report.h"

namespace tactex::cli {
namespace {

namespace fs = std::filesystem;
namespace report = experiment::report;

// Through a temporary file renamed into place, so a reader never sees half a report.
void WriteAtomically(const fs::path& path, const std::string& text) {
  const fs::path temporary = path.string() + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) TACTEX_THROW(temporary.string() << ": cannot be written");
  }
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error) TACTEX_THROW(path.string() << ": cannot be written (" << error.message() << ")");
}

}  // namespace

int RunReport(const ReportOptions& options) {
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

  WriteAtomically(out_dir / "report.md", report::RenderMarkdown(results, figures, note));
  std::cout << "report: " << results.records.size() << " trials from " << results.files.size()
            << " files";
  if (results.duplicates > 0) std::cout << " (" << results.duplicates << " repeats dropped)";
  std::cout << " -> " << (out_dir / "report.md").string();
  for (const report::FigureFile& figure : figures) std::cout << ", " << figure.file;
  std::cout << "\n";
  if (!failure.empty()) {
    std::cerr << "tactex: error: " << failure << "\n";
    return 2;
  }
  return 0;
}

}  // namespace tactex::cli
