#include "tactex/experiment/figures.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "tactex/common/error.h"

namespace tactex::experiment::report {
namespace {

namespace fs = std::filesystem;

// Bar and line colours, one per series in the paper's strategy order.
constexpr const char* kColours[] = {"#9e9e9e", "#4878cf", "#d65f5f", "#6acc65",
                                    "#b47cc7", "#c4ad66", "#77bedb", "#333333"};

// One bar series (Figs. 4, 5) or one line (Fig. 6).
struct Series {
  std::string strategy;
  int depth = 0;
  std::string uncertainty;
  double target_success = 0.0;
  auto operator<=>(const Series&) const = default;
};

std::string Quoted(const std::string& text) {
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') quoted += '\\';
    quoted += c;
  }
  return quoted + "\"";
}

void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) TACTEX_THROW(path.string() << ": cannot be written");
}

std::string Number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.4f", value);
  return text;
}

// Chooses the PNG terminal when gnuplot was built with cairo, SVG otherwise.
std::string TerminalPreamble(const std::string& stem, int width, int height) {
  std::ostringstream out;
  out << "if (strstrt(GPVAL_TERMINALS, \"pngcairo\") > 0) {\n"
      << "  set terminal pngcairo size " << width << "," << height
      << " font \"sans,11\" noenhanced\n"
      << "  set output \"" << stem << ".png\"\n"
      << "} else {\n"
      << "  set terminal svg size " << width << "," << height << " font \"sans,11\" noenhanced\n"
      << "  set output \"" << stem << ".svg\"\n"
      << "}\n";
  return out.str();
}

std::string SeriesTitle(const Series& series, bool with_uncertainty, bool with_target) {
  std::string title = StrategyLabel(series.strategy, series.depth);
  if (with_uncertainty) title += ", " + series.uncertainty;
  if (with_target) title += ", target " + Number(series.target_success);
  return title;
}

FigureScript WriteBars(const ResultSet& results, SuiteKind suite, const fs::path& out_dir) {
  const std::vector<EpisodeGroup> groups = SummarizeEpisodes(results, suite);
  std::vector<std::string> objects;
  std::vector<Series> series;
  std::map<std::pair<std::string, Series>, const EpisodeGroup*> cell;
  for (const EpisodeGroup& g : groups) {
    const Series s{g.key.strategy, g.key.depth, g.key.uncertainty, g.key.target_success};
    if (std::find(objects.begin(), objects.end(), g.key.object) == objects.end()) {
      objects.push_back(g.key.object);
    }
    if (std::find(series.begin(), series.end(), s) == series.end()) series.push_back(s);
    cell[{g.key.object, s}] = &g;
  }
  std::sort(series.begin(), series.end(), [](const Series& a, const Series& b) {
    return std::make_tuple(StrategyRank(a.strategy), a.strategy, a.depth, a.uncertainty,
                           a.target_success) < std::make_tuple(StrategyRank(b.strategy), b.strategy,
                                                               b.depth, b.uncertainty,
                                                               b.target_success);
  });
  bool mixed_uncertainty = false, mixed_target = false;
  for (const Series& s : series) {
    mixed_uncertainty |= s.uncertainty != series.front().uncertainty;
    mixed_target |= s.target_success != series.front().target_success;
  }

  const std::string stem(SuiteName(suite));
  std::ostringstream data;
  data << "# " << stem << ": percent success per object (rows) and strategy (3 columns each: "
       << "rate, 90% Clopper-Pearson lower, upper); ? = no trials\n# object";
  for (const Series& s : series) {
    data << " \"" << SeriesTitle(s, mixed_uncertainty, mixed_target) << "\" lower upper";
  }
  data << "\n";
  for (const std::string& object : objects) {
    data << Quoted(object);
    for (const Series& s : series) {
      const auto it = cell.find({object, s});
      if (it == cell.end()) {
        data << " ? ? ?";
      } else {
        const ProportionInterval& p = it->second->success;
        data << " " << Number(100 * p.rate) << " " << Number(100 * p.lower) << " "
             << Number(100 * p.upper);
      }
    }
    data << "\n";
  }

  // The paper's two priors (docs/experiments.md); another name is shown as it is.
  std::string uncertainty = groups.front().key.uncertainty;
  if (uncertainty == "low")
    uncertainty = "low uncertainty (σ 1 cm, 1 cm, 3°)";
  else if (uncertainty == "high")
    uncertainty = "high uncertainty (σ 5 cm, 5 cm, 30°)";
  else
    uncertainty += " uncertainty";
  if (mixed_uncertainty) uncertainty = "the uncertainties in the key";
  std::ostringstream script;
  script << "# Written by `tactex report`: the paper's Fig. " << (suite == SuiteKind::kFig4 ? 4 : 5)
         << ". Rerun with `gnuplot " << stem << ".gp` inside this folder.\n"
         << TerminalPreamble(stem, 1200, 520) << "set title "
         << Quoted(std::string("Fig. ") + (suite == SuiteKind::kFig4 ? "4" : "5") +
                   ": successful grasps at " + uncertainty + ", with 90% Clopper-Pearson bounds")
         << "\n"
         << "set ylabel \"successful grasps (%)\"\n"
         << "set yrange [0:105]\n"
         << "set ytics 0,10,100\n"
         << "set grid ytics lc rgb \"#dddddd\"\n"
         << "set style data histogram\n"
         << "set style histogram errorbars gap 1 lw 1.5\n"
         << "set style fill solid 0.85 border rgb \"#333333\"\n"
         << "set boxwidth 0.9 relative\n"
         << "set bars 0.5\n"
         << "set xtics nomirror rotate by 20 right\n"
         << "set key outside bottom center horizontal\n"
         << "set datafile missing \"?\"\n"
         << "plot ";
  for (size_t i = 0; i < series.size(); ++i) {
    const int column = 2 + 3 * static_cast<int>(i);
    if (i > 0) script << ", \\\n     ";
    script << (i == 0 ? Quoted(stem + ".dat") : std::string("\"\"")) << " using " << column << ":"
           << column + 1 << ":" << column + 2 << (i == 0 ? ":xtic(1)" : "") << " title "
           << Quoted(SeriesTitle(series[i], mixed_uncertainty, mixed_target)) << " lc rgb \""
           << kColours[std::min<size_t>(i, std::size(kColours) - 1)] << "\"";
  }
  script << "\n";

  FigureScript figure{suite, out_dir / (stem + ".gp"), out_dir / (stem + ".dat"), stem};
  WriteFile(figure.data, data.str());
  WriteFile(figure.script, script.str());
  return figure;
}

FigureScript WriteTradeOff(const ResultSet& results, const fs::path& out_dir) {
  const std::vector<EpisodeGroup> groups = SummarizeEpisodes(results, SuiteKind::kFig6);
  // One line per strategy (and object and uncertainty, should those vary), its points
  // ordered by target success.
  std::map<std::tuple<int, std::string, int, std::string, std::string>,
           std::vector<const EpisodeGroup*>>
      lines;
  std::set<std::string> objects, uncertainties;
  for (const EpisodeGroup& g : groups) {
    lines[{StrategyRank(g.key.strategy), g.key.strategy, g.key.depth, g.key.object,
           g.key.uncertainty}]
        .push_back(&g);
    objects.insert(g.key.object);
    uncertainties.insert(g.key.uncertainty);
  }

  std::ostringstream data, plot;
  data << "# fig6: one block per strategy; columns: target success, percent success, its 90% "
          "Clopper-Pearson lower and upper, mean actions, its 90% Student-t lower and upper\n";
  int index = 0;
  for (auto& [key, points] : lines) {
    std::sort(points.begin(), points.end(), [](const EpisodeGroup* a, const EpisodeGroup* b) {
      return a->key.target_success < b->key.target_success;
    });
    std::string title = StrategyLabel(std::get<1>(key), std::get<2>(key));
    if (objects.size() > 1) title += ", " + std::get<3>(key);
    if (uncertainties.size() > 1) title += ", " + std::get<4>(key);
    if (index > 0) data << "\n\n";
    data << "# " << title << "\n";
    for (const EpisodeGroup* g : points) {
      const MeanInterval& a = g->actions;
      const double low = a.has_interval() ? a.lower() : a.mean;
      const double high = a.has_interval() ? a.upper() : a.mean;
      data << Number(g->key.target_success) << " " << Number(100 * g->success.rate) << " "
           << Number(100 * g->success.lower) << " " << Number(100 * g->success.upper) << " "
           << Number(a.mean) << " " << Number(low) << " " << Number(high) << "\n";
    }
    if (index > 0) plot << ", \\\n     ";
    plot << "\"fig6.dat\" index " << index << " using 2:5:3:4:6:7 with xyerrorlines title "
         << Quoted(title) << " lc rgb \""
         << kColours[std::min<size_t>(static_cast<size_t>(index) + 1, std::size(kColours) - 1)]
         << "\" lw 2 pt " << 5 + 2 * (index % 5) << " ps 1.2";
    ++index;
  }

  std::string subject = objects.size() == 1 ? *objects.begin() : std::string("all objects");
  if (uncertainties.size() == 1) subject += ", " + *uncertainties.begin() + " uncertainty";
  std::ostringstream script;
  script << "# Written by `tactex report`: the paper's Fig. 6. Rerun with `gnuplot fig6.gp` "
            "inside this folder.\n"
         << TerminalPreamble("fig6", 1000, 620) << "set title "
         << Quoted("Fig. 6: actions against success as the target success varies (" + subject +
                   "), 90% bounds")
         << "\n"
         << "set xlabel \"successful grasps (%)\"\n"
         << "set ylabel \"mean number of actions\"\n"
         << "set xrange [0:100]\n"
         << "set xtics 0,10,100\n"
         << "set yrange [0:*]\n"
         << "set grid lc rgb \"#dddddd\"\n"
         << "set key outside right top vertical\n"
         << "set bars 0.5\n"
         << "plot " << plot.str() << "\n";

  FigureScript figure{SuiteKind::kFig6, out_dir / "fig6.gp", out_dir / "fig6.dat", "fig6"};
  WriteFile(figure.data, data.str());
  WriteFile(figure.script, script.str());
  return figure;
}

}  // namespace

std::vector<FigureScript> WriteFigureScripts(const ResultSet& results, const fs::path& out_dir) {
  // What an earlier report left must not pass for this one's.
  for (SuiteKind suite : {SuiteKind::kFig4, SuiteKind::kFig5, SuiteKind::kFig6}) {
    for (const char* extension : {".png", ".svg", ".dat", ".gp"}) {
      std::error_code ignored;
      fs::remove(out_dir / (std::string(SuiteName(suite)) + extension), ignored);
    }
  }
  std::vector<FigureScript> scripts;
  for (SuiteKind suite : SuitesPresent(results)) {
    if (!IsEpisodeSuite(suite)) continue;
    scripts.push_back(suite == SuiteKind::kFig6 ? WriteTradeOff(results, out_dir)
                                                : WriteBars(results, suite, out_dir));
  }
  return scripts;
}

std::optional<fs::path> FindGnuplot(std::string_view search_path) {
  std::stringstream entries{std::string(search_path)};
  std::string entry;
  while (std::getline(entries, entry, ':')) {
    if (entry.empty()) continue;
    const fs::path candidate = fs::path(entry) / "gnuplot";
    std::error_code error;
    if (::access(candidate.c_str(), X_OK) == 0 && fs::is_regular_file(candidate, error)) {
      return candidate;
    }
  }
  return std::nullopt;
}

std::vector<FigureFile> RunGnuplot(const fs::path& gnuplot,
                                   const std::vector<FigureScript>& scripts,
                                   const fs::path& out_dir) {
  const fs::path log = out_dir / "gnuplot.log";
  std::error_code ignored;
  fs::remove(log, ignored);
  std::vector<FigureFile> figures;
  for (const FigureScript& figure : scripts) {
    const std::string script_name = figure.script.filename().string();
    const pid_t child = ::fork();
    if (child < 0) TACTEX_THROW("cannot start gnuplot (fork failed)");
    if (child == 0) {
      // In the child: only async-signal-safe calls until exec.
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (fd >= 0) {
        ::dup2(fd, STDOUT_FILENO);
        ::dup2(fd, STDERR_FILENO);
      }
      const int null_fd = ::open("/dev/null", O_RDONLY);
      if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
      if (::chdir(out_dir.c_str()) != 0) ::_exit(126);
      ::execl(gnuplot.c_str(), "gnuplot", script_name.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    int status = 0;
    while (::waitpid(child, &status, 0) < 0) {
      if (errno != EINTR) TACTEX_THROW("lost track of gnuplot (waitpid failed)");
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      std::string last_line;
      std::ifstream in(log);
      for (std::string line; std::getline(in, line);) {
        if (line.find_first_not_of(" \t^") != std::string::npos) last_line = line;
      }
      TACTEX_THROW("gnuplot failed on " << (out_dir / script_name).string() << " (see "
                                        << log.string() << ")"
                                        << (last_line.empty() ? "" : ": " + last_line));
    }
    bool drawn = false;
    for (const char* extension : {".png", ".svg"}) {
      const std::string file = figure.stem + extension;
      std::error_code error;
      if (fs::is_regular_file(out_dir / file, error) && fs::file_size(out_dir / file, error) > 0 &&
          !error) {
        figures.push_back(FigureFile{figure.suite, file});
        drawn = true;
        break;
      }
    }
    if (!drawn)
      TACTEX_THROW("gnuplot ran " << script_name << " but drew no " << figure.stem
                                  << ".png or .svg");
  }
  return figures;
}

}  // namespace tactex::experiment::report
