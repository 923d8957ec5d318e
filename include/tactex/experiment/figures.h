#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tactex/experiment/report.h"

namespace tactex::experiment::report {

/// A gnuplot script and the data file it plots, written into the report folder.
struct FigureScript {
  SuiteKind suite = SuiteKind::kFig4;
  std::filesystem::path script;  ///< "fig4.gp"
  std::filesystem::path data;    ///< "fig4.dat"
  std::string stem;              ///< "fig4": the figure is stem.png, or stem.svg without cairo.
};

/// Writes the data and gnuplot script of each figure whose suite is in `results`, in the
/// style of the paper's: Figs. 4 and 5 as bars of percent success per object, one bar per
/// strategy, with 90% Clopper–Pearson error bars; Fig. 6 as mean actions (y) against
/// percent success (x), one line per strategy through its target-success points, with the
/// 90% intervals of both as error bars. Each script draws a PNG with the pngcairo terminal
/// when gnuplot has it, and an SVG otherwise. The fig4/5/6 .png, .svg, .dat and .gp files an
/// earlier report left in `out_dir` are removed first.
/// @throws tactex::Error when a file cannot be written.
std::vector<FigureScript> WriteFigureScripts(const ResultSet& results,
                                             const std::filesystem::path& out_dir);

/// The `gnuplot` executable in `search_path` (a PATH: folders separated by ':'; the caller
/// reads the environment), if there is one.
std::optional<std::filesystem::path> FindGnuplot(std::string_view search_path);

/// Runs `gnuplot` on each script inside `out_dir` (its output goes to out_dir/gnuplot.log)
/// and returns the figures it drew, relative to `out_dir`.
/// @throws tactex::Error when gnuplot cannot be started, exits non-zero, or draws nothing.
std::vector<FigureFile> RunGnuplot(const std::filesystem::path& gnuplot,
                                   const std::vector<FigureScript>& scripts,
                                   const std::filesystem::path& out_dir);

}  // namespace tactex::experiment::report
