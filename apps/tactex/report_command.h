#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include "tactex/experiment/report.h"

namespace tactex::cli {

/// `tactex report DIR... [--out DIR] [--no-figures] [--views N]`: merges results folders and
/// writes report.md and report.html with the tables of every suite present, the figures
/// drawn with gnuplot, and viewer pages of a sample of the failed episodes.
struct ReportOptions {
  std::vector<std::filesystem::path> folders;    ///< Results folders, merged in this order.
  std::optional<std::filesystem::path> out_dir;  ///< Default: the first folder's report/.
  bool no_figures = false;  ///< Write report.md and the figures' data and scripts only.
  /// Failed episodes per group and cause re-run with view recording and linked from "why
  /// episodes failed" (MakeFailureViews); 0 for none.
  int views = kDefaultViews;
  std::vector<std::filesystem::path> extra_roots;  ///< --path: more object folders.

  static constexpr int kDefaultViews = 2;
};

/// Exit status 0, or 2 after writing report.md and report.html when the figures could not be
/// drawn (gnuplot missing or failing) and --no-figures was not given. A failed episode that
/// could not be re-run, or whose re-run differs, is marked in the report, not an error.
/// @throws tactex::Error for unreadable or malformed results, --views < 0, or a report
/// folder that cannot be written.
int RunReport(const ReportOptions& options);

}  // namespace tactex::cli
