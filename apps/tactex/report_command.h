#pragma once

#include <filesystem>
#include <optional>
#include <vector>

namespace tactex::cli {

/// `tactex report DIR... [--out DIR] [--no-figures]`: merges results folders and writes
/// report.md with the tables of every suite present, and the figures drawn with gnuplot.
struct ReportOptions {
  std::vector<std::filesystem::path> folders;    ///< Results folders, merged in this order.
  std::optional<std::filesystem::path> out_dir;  ///< Default: the first folder's report/.
  bool no_figures = false;  ///< Write report.md and the figures' data and scripts only.
};

/// Exit status 0, or 2 after writing report.md when the figures could not be drawn (gnuplot
/// missing or failing) and --no-figures was not given.
/// @throws tactex::Error for unreadable or malformed results.
int RunReport(const ReportOptions& options);

}  // namespace tactex::cli
