#include "tactex/experiment/report.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>
#include <utility>

#include "tactex/common/error.h"
#include "tactex/experiment/suite.h"

namespace tactex::experiment::report {
namespace {

using nlohmann::json;

// The field at a dotted path ("trial.depth"), or nullptr when any part is absent or null.
const json* Find(const json& root, std::string_view path) {
  const json* node = &root;
  while (!path.empty()) {
    const size_t dot = path.find('.');
    const std::string key(path.substr(0, dot));
    if (!node->is_object()) return nullptr;
    const auto it = node->find(key);
    if (it == node->end() || it->is_null()) return nullptr;
    node = &*it;
    path = dot == std::string_view::npos ? std::string_view() : path.substr(dot + 1);
  }
  return node;
}

std::string Shown(const json& value, size_t limit = 40) {
  std::string text = value.dump();
  if (text.size() > limit) text = text.substr(0, limit - 3) + "...";
  return text;
}

// Equal JSON values, numbers within 1e-9 (relative above 1): what "the same episode" means
// for values read back from a results line.
bool SameValue(const json& a, const json& b) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>();
    const double y = b.get<double>();
    return std::abs(x - y) <= 1e-9 * std::max({1.0, std::abs(x), std::abs(y)});
  }
  if (a.is_object() && b.is_object()) {
    if (a.size() != b.size()) return false;
    for (auto it = a.begin(); it != a.end(); ++it) {
      const auto other = b.find(it.key());
      if (other == b.end() || !SameValue(*it, *other)) return false;
    }
    return true;
  }
  if (a.is_array() && b.is_array()) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i) {
      if (!SameValue(a[i], b[i])) return false;
    }
    return true;
  }
  return a == b;
}

class LineReader {
 public:
  LineReader(const json& root, const SourceLine& source) : root_(root), source_(source) {}

  const json& Require(std::string_view path) const {
    const json* node = Find(root_, path);
    if (node == nullptr) TACTEX_THROW(source_.ToString() << ": missing field " << path);
    return *node;
  }
  bool Has(std::string_view path) const { return Find(root_, path) != nullptr; }

  std::string String(std::string_view path) const {
    const json& value = Require(path);
    if (!value.is_string() || value.get<std::string>().empty())
      Wrong(path, "a non-empty string", value);
    return value.get<std::string>();
  }
  int64_t Integer(std::string_view path) const {
    const json& value = Require(path);
    if (!value.is_number_integer()) Wrong(path, "an integer", value);
    return value.get<int64_t>();
  }
  // A lookahead depth: the paper's go to 3; anything past 100 is not a depth.
  int Depth(std::string_view path) const {
    const int64_t depth = Integer(path);
    if (depth < 0 || depth > 100) Wrong(path, "a depth in [0, 100]", Require(path));
    return static_cast<int>(depth);
  }
  double Number(std::string_view path) const {
    const json& value = Require(path);
    if (!value.is_number() || !std::isfinite(value.get<double>())) {
      Wrong(path, "a finite number", value);
    }
    return value.get<double>();
  }
  bool Bool(std::string_view path) const {
    const json& value = Require(path);
    if (!value.is_boolean()) Wrong(path, "true or false", value);
    return value.get<bool>();
  }

 private:
  [[noreturn]] void Wrong(std::string_view path, std::string_view expected,
                          const json& value) const {
    TACTEX_THROW(source_.ToString()
                 << ": " << path << " must be " << expected << ", got " << Shown(value));
  }

  const json& root_;
  const SourceLine& source_;
};

// A table pose {"x", "y", "theta_deg"} as (metres, metres, degrees), or empty when `node`
// is absent or is not one.
std::optional<std::array<double, 3>> PoseAt(const json* node) {
  if (node == nullptr || !node->is_object()) return std::nullopt;
  std::array<double, 3> pose{};
  const char* keys[] = {"x", "y", "theta_deg"};
  for (int i = 0; i < 3; ++i) {
    const auto it = node->find(keys[i]);
    if (it == node->end() || !it->is_number() || !std::isfinite(it->get<double>())) {
      return std::nullopt;
    }
    pose[i] = it->get<double>();
  }
  return pose;
}

double WrapDegrees(double degrees) {
  double wrapped = std::fmod(degrees + 180.0, 360.0);
  if (wrapped < 0.0) wrapped += 360.0;
  return wrapped - 180.0;
}

// Fills the record's failure, displacement and aim error from an episode line's steps.
void ClassifyFailure(const json& root, TrialRecord& record) {
  const json* steps = Find(root, "steps");
  const std::optional<std::array<double, 3>> start = PoseAt(Find(root, "true_pose"));
  record.failure = record.success ? Failure::kNone : Failure::kUnknown;
  const json* diverged = Find(root, "outcome.diverged");
  if (!record.success && diverged != nullptr && diverged->is_string()) {
    record.failure = Failure::kDiverged;
    return;
  }
  if (steps == nullptr || !steps->is_array() || steps->empty() || !start) return;
  const json& last = steps->back();
  const json* final_flag = Find(last, "final_grasp");
  const bool final_grasp =
      final_flag != nullptr && final_flag->is_boolean() && final_flag->get<bool>();
  // Where the object was after each action before the final grasp (which lifts it).
  const size_t before_final = final_grasp ? steps->size() - 1 : steps->size();
  std::array<double, 3> pose = *start;
  bool poses_known = true;
  for (size_t i = 0; i < before_final; ++i) {
    const std::optional<std::array<double, 3>> after = PoseAt(Find((*steps)[i], "object_after"));
    if (!after) {
      poses_known = false;
      break;
    }
    pose = *after;
    record.moved_m =
        std::max(record.moved_m, std::hypot(pose[0] - (*start)[0], pose[1] - (*start)[1]));
    record.moved_deg = std::max(record.moved_deg, std::abs(WrapDegrees(pose[2] - (*start)[2])));
  }
  const std::optional<std::array<double, 3>> at =
      final_grasp ? PoseAt(Find(last, "at")) : std::nullopt;
  if (poses_known && at) {
    // The goal region bounds the aim error in the object's frame.
    const double theta = pose[2] * std::numbers::pi / 180.0;
    const double dx = (*at)[0] - pose[0];
    const double dy = (*at)[1] - pose[1];
    record.aim_error = std::array<double, 3>{std::cos(theta) * dx + std::sin(theta) * dy,
                                             -std::sin(theta) * dx + std::cos(theta) * dy,
                                             WrapDegrees((*at)[2] - pose[2])};
  }
  if (record.success) return;
  // At the action limit the policies grasp anyway, at whatever risk the belief still has;
  // open-loop grasps at once without looking at the risk.
  const json* risk = final_grasp ? Find(last, "risk") : nullptr;
  const bool over_risk = risk != nullptr && risk->is_number() &&
                         risk->get<double>() >= 1.0 - record.target_success &&
                         record.strategy != "open-loop";
  // A push the bump model does not cover comes first: it explains an action limit too.
  if (!poses_known) {
    record.failure = Failure::kUnknown;
  } else if (record.moved_m > kMovedM || record.moved_deg > kMovedDeg) {
    record.failure = Failure::kObjectMoved;
  } else if (!final_grasp || over_risk) {
    record.failure = Failure::kActionLimit;
  } else if (!at) {
    record.failure = Failure::kUnknown;
  } else {
    record.failure = Failure::kMissedGrasp;
  }
}

// A step's risk, which the calibration tables average: a number in [0, 1].
double StepRisk(const json& step, size_t index, const char* key, const SourceLine& source) {
  const json* value = Find(step, key);
  if (value == nullptr || !value->is_number() || !(value->get<double>() >= 0.0) ||
      !(value->get<double>() <= 1.0)) {
    TACTEX_THROW(source.ToString()
                 << ": steps[" << index << "]." << key << " must be a number in [0, 1], got "
                 << (value == nullptr ? std::string("nothing") : Shown(*value)));
  }
  return value->get<double>();
}

// The search's predictions beside the filter's risks, and the risk at the final grasp. A
// line without steps, or written before "predicted_risk" existed, has neither.
void ReadRiskSteps(const json& root, const SourceLine& source, TrialRecord& record) {
  const json* steps = Find(root, "steps");
  if (steps == nullptr || !steps->is_array()) return;
  for (size_t i = 0; i < steps->size(); ++i) {
    const json& step = (*steps)[i];
    const json* final_flag = Find(step, "final_grasp");
    if (final_flag != nullptr && final_flag->is_boolean() && final_flag->get<bool>()) {
      // The final grasp updates nothing: its "risk" is the belief's it was made at.
      if (Find(step, "risk") != nullptr) {
        record.final_grasp_risk = StepRisk(step, i, "risk", source);
      }
      continue;
    }
    if (Find(step, "predicted_risk") == nullptr) continue;  // no search chose this action
    record.predictions.push_back(
        {StepRisk(step, i, "predicted_risk", source), StepRisk(step, i, "risk", source)});
  }
}

// Timings differ between two runs of the same trial; outcomes must not.
void DropTimings(json& node) {
  if (node.is_object()) {
    for (auto it = node.begin(); it != node.end();) {
      const std::string& key = it.key();
      const bool timing = key == "ms" || (key.size() > 3 && key.ends_with("_ms"));
      if (timing) {
        it = node.erase(it);
      } else {
        DropTimings(*it);
        ++it;
      }
    }
  } else if (node.is_array()) {
    for (json& element : node) DropTimings(element);
  }
}

// A name in a Markdown table cell: a '|' would end the cell.
std::string Cell(std::string_view text) {
  std::string cell;
  for (char c : text) {
    if (c == '|') cell += '\\';
    cell += c;
  }
  return cell;
}

std::string Percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f%%", 100.0 * fraction);
  return text;
}

std::string Fixed(double value, int digits) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.*f", digits, value);
  return text;
}

// "42 s", "12.5 min", "3.20 h".
std::string Duration(double ms) {
  const double s = ms / 1000.0;
  if (s < 120.0) return Fixed(s, 0) + " s";
  if (s < 7200.0) return Fixed(s / 60.0, 1) + " min";
  return Fixed(s / 3600.0, 2) + " h";
}

std::string Interval(const ProportionInterval& p) {
  return Percent(p.lower) + " – " + Percent(p.upper);
}

std::string MeanWithInterval(const MeanInterval& m) {
  if (!m.has_interval()) return Fixed(m.mean, 2) + " (one trial)";
  return Fixed(m.mean, 2) + " ± " + Fixed(m.half_width, 2);
}

std::string Target(double target_success) { return Fixed(100.0 * target_success, 0) + "%"; }

std::string_view SuiteTitle(SuiteKind suite) {
  switch (suite) {
    case SuiteKind::kFig4:
      return "Fig. 4 — success per object and strategy, low uncertainty";
    case SuiteKind::kFig5:
      return "Fig. 5 — success per object and strategy, high uncertainty";
    case SuiteKind::kFig6:
      return "Fig. 6 — actions against success as the target success varies";
    case SuiteKind::kTiming:
      return "Timing — action selection and belief updates";
    case SuiteKind::kGoalCalibration:
      return "Goal calibration — do the goal regions separate grasps that hold?";
  }
  return "";
}

template <typename T, typename F>
bool Varies(const std::vector<T>& rows, F field) {
  for (const T& row : rows) {
    if (field(row) != field(rows.front())) return true;
  }
  return false;
}

void AppendFigure(std::ostringstream& out, SuiteKind suite, std::span<const FigureFile> figures) {
  for (const FigureFile& figure : figures) {
    if (figure.suite == suite) out << "\n![" << SuiteName(suite) << "](" << figure.file << ")\n";
  }
}

// Figs. 4 and 5 as the figure shows them: one row per object, one column per strategy.
void RenderGlance(std::ostringstream& out, const std::vector<EpisodeGroup>& groups,
                  bool by_uncertainty, bool by_target) {
  using Column = std::tuple<int, std::string, int, std::string, double>;
  std::vector<Column> columns;
  std::vector<std::string> objects;
  std::map<std::pair<std::string, Column>, const EpisodeGroup*> cells;
  for (const EpisodeGroup& g : groups) {
    const GroupKey& k = g.key;
    const Column column{StrategyRank(k.strategy), k.strategy, k.depth, k.uncertainty,
                        k.target_success};
    if (std::find(columns.begin(), columns.end(), column) == columns.end()) {
      columns.push_back(column);
    }
    if (std::find(objects.begin(), objects.end(), k.object) == objects.end()) {
      objects.push_back(k.object);
    }
    cells[{k.object, column}] = &g;
  }
  std::sort(columns.begin(), columns.end());
  out << "Success rate (90% CI) at a glance:\n\n| object |";
  for (const Column& c : columns) {
    out << " " << Cell(StrategyLabel(std::get<1>(c), std::get<2>(c)));
    if (by_uncertainty) out << ", " << std::get<3>(c);
    if (by_target) out << ", target " << Target(std::get<4>(c));
    out << " |";
  }
  out << "\n|---|";
  for (size_t i = 0; i < columns.size(); ++i) out << "---:|";
  out << "\n";
  for (const std::string& object : objects) {
    out << "| " << Cell(object) << " |";
    for (const Column& c : columns) {
      const auto it = cells.find({object, c});
      if (it == cells.end()) {
        out << " — |";
        continue;
      }
      const ProportionInterval& p = it->second->success;
      out << " " << Percent(p.rate) << " (" << Fixed(100 * p.lower, 1) << "–"
          << Fixed(100 * p.upper, 1) << ") |";
    }
    out << "\n";
  }
  out << "\n";
}

// The columns that tell a suite's groups apart, each shown only where the groups differ in it;
// the strategy is always shown.
struct GroupColumns {
  bool object = true;
  bool uncertainty = false;
  bool target = false;

  // The header cells and the rule cells of these columns, after a row's opening "|".
  void Header(std::ostringstream& out) const {
    if (object) out << " object |";
    out << " strategy |";
    if (uncertainty) out << " uncertainty |";
    if (target) out << " target |";
  }
  void Rule(std::ostringstream& out) const {
    if (object) out << "---|";
    out << "---|";
    if (uncertainty) out << "---|";
    if (target) out << "---:|";
  }
  void Cells(std::ostringstream& out, const GroupKey& key) const {
    if (object) out << " " << Cell(key.object) << " |";
    out << " " << Cell(StrategyLabel(key.strategy, key.depth)) << " |";
    if (uncertainty) out << " " << Cell(key.uncertainty) << " |";
    if (target) out << " " << Target(key.target_success) << " |";
  }
};

GroupKey KeyOf(const TrialRecord& record) {
  return GroupKey{record.suite, record.object,      record.strategy,
                  record.depth, record.uncertainty, record.target_success};
}

// The kinds of failure whose episodes the report links to viewer pages: those the method is
// answerable for, and whose lines carry the steps to re-run and compare.
bool HasViewSample(Failure failure) {
  return failure == Failure::kObjectMoved || failure == Failure::kActionLimit ||
         failure == Failure::kMissedGrasp;
}

// SampleFailedEpisodes by group and kind of failure, in the results' order.
std::map<std::pair<GroupKey, Failure>, std::vector<const TrialRecord*>> FailureSamples(
    const ResultSet& results, int per_cause) {
  if (per_cause < 0) TACTEX_THROW("--views must be >= 0, got " << per_cause);
  std::map<std::pair<GroupKey, Failure>, std::vector<const TrialRecord*>> samples;
  for (const TrialRecord& record : results.records) {
    if (!IsEpisodeSuite(record.suite) || !HasViewSample(record.failure)) continue;
    std::vector<const TrialRecord*>& sample = samples[{KeyOf(record), record.failure}];
    if (static_cast<int>(sample.size()) < per_cause) sample.push_back(&record);
  }
  return samples;
}

// "#17": the trial's repetition, the last part of its id, names it within its cell.
std::string ShortName(std::string_view id) {
  const size_t slash = id.rfind('/');
  return "#" + std::string(slash == std::string_view::npos ? id : id.substr(slash + 1));
}

// The links of one cell's sample: "([#3](views/a.html), [#8 re-run differs](views/b.html))".
std::string SampleLinks(const std::vector<const TrialRecord*>& sample, const FailureViews& views) {
  std::string links;
  for (const TrialRecord* record : sample) {
    const auto it = views.links.find({record->suite, record->id});
    std::string link;
    if (it == views.links.end() || it->second.status == RerunStatus::kNotRerun) {
      link = ShortName(record->id) + " not re-run";
    } else if (it->second.status == RerunStatus::kDiffers) {
      link = "[" + ShortName(record->id) + " re-run differs](" + it->second.file + ")";
    } else {
      link = "[" + ShortName(record->id) + "](" + it->second.file + ")";
    }
    links += (links.empty() ? "" : ", ") + link;
  }
  return links.empty() ? "" : " (" + links + ")";
}

// The count of a cell, with the links of its sample when the report has views.
std::string CountWithViews(
    int count, const GroupKey& key, Failure failure,
    const std::map<std::pair<GroupKey, Failure>, std::vector<const TrialRecord*>>& samples,
    const FailureViews& views) {
  std::string cell = std::to_string(count);
  if (views.per_cause == 0) return cell;
  const auto it = samples.find({key, failure});
  if (it != samples.end()) cell += SampleLinks(it->second, views);
  return cell;
}

// Below a suite's failure table: which of its pages reproduced, and why the others did not.
void RenderViewNotes(
    std::ostringstream& out, SuiteKind suite,
    const std::map<std::pair<GroupKey, Failure>, std::vector<const TrialRecord*>>& samples,
    const FailureViews& views) {
  int reproduced = 0;
  std::vector<std::string> notes;
  for (const auto& [key, sample] : samples) {
    if (key.first.suite != suite) continue;
    for (const TrialRecord* record : sample) {
      const auto it = views.links.find({record->suite, record->id});
      if (it != views.links.end() && it->second.status == RerunStatus::kReproduced) {
        ++reproduced;
        continue;
      }
      const bool differs = it != views.links.end() && it->second.status == RerunStatus::kDiffers;
      const std::string detail = it == views.links.end() ? "no page was made" : it->second.detail;
      notes.push_back("- `" + record->id + "`: " + (differs ? "re-run differs: " : "not re-run: ") +
                      detail + "\n");
    }
  }
  if (reproduced == 0 && notes.empty()) return;
  out << "\nViewer pages: the first " << views.per_cause
      << " failed episodes of each cell, re-run from their results lines with view recording "
         "(the same trial, seed and world); "
      << reproduced
      << " reproduced their line (the same true pose, actions, outcome and final "
         "estimate)";
  if (notes.empty()) {
    out << ".\n";
    return;
  }
  out << ", " << notes.size() << " did not:\n\n";
  for (const std::string& note : notes) out << note;
}

// Why the failed episodes of a suite failed, per group with failures (docs/report.md).
void RenderFailures(std::ostringstream& out, const ResultSet& results, SuiteKind suite,
                    const GroupColumns& columns, const FailureViews& views) {
  const std::vector<FailureRow> rows = SummarizeFailures(results, suite);
  if (rows.empty()) return;
  const auto samples = FailureSamples(results, views.per_cause);
  out << "\nWhy episodes failed, the first that applies: the object had moved more than "
      << Fixed(1000.0 * kMovedM, 0) << " mm or " << Fixed(kMovedDeg, 0)
      << "° from where it started before the final grasp (pushed by the hand); the action limit "
         "came with the risk still at or above δ; or a final grasp missed an object that had "
         "not moved, with the median aim error of those misses in the object's frame.\n\n|";
  columns.Header(out);
  out << " failed | object moved | action limit | missed grasp | median miss x, y, θ |\n|";
  columns.Rule(out);
  out << "---:|---:|---:|---:|---|\n";
  for (const FailureRow& row : rows) {
    const int failed =
        row.action_limit + row.object_moved + row.missed_grasp + row.diverged + row.unknown;
    out << "|";
    columns.Cells(out, row.key);
    out << " " << failed << "/" << row.trials;
    if (row.diverged > 0) out << " (" << row.diverged << " simulation diverged)";
    if (row.unknown > 0) out << " (" << row.unknown << " unknown)";
    out << " | " << CountWithViews(row.object_moved, row.key, Failure::kObjectMoved, samples, views)
        << " | " << CountWithViews(row.action_limit, row.key, Failure::kActionLimit, samples, views)
        << " | " << CountWithViews(row.missed_grasp, row.key, Failure::kMissedGrasp, samples, views)
        << " | ";
    if (row.median_miss) {
      const std::array<double, 3>& m = *row.median_miss;
      out << Fixed(1000.0 * m[0], 1) << " mm, " << Fixed(1000.0 * m[1], 1) << " mm, "
          << Fixed(m[2], 1) << "°";
    } else {
      out << "—";
    }
    out << " |\n";
  }
  if (views.per_cause > 0) RenderViewNotes(out, suite, samples, views);
}

void RenderEpisodeSuite(std::ostringstream& out, const ResultSet& results, SuiteKind suite,
                        std::span<const FigureFile> figures, const FailureViews& views) {
  const std::vector<EpisodeGroup> groups = SummarizeEpisodes(results, suite);
  int trials = 0;
  for (const EpisodeGroup& g : groups) trials += g.success.trials;
  const bool by_object = suite != SuiteKind::kFig6 ||
                         Varies(groups, [](const EpisodeGroup& g) { return g.key.object; });
  const bool by_uncertainty =
      Varies(groups, [](const EpisodeGroup& g) { return g.key.uncertainty; });
  const bool by_target = suite == SuiteKind::kFig6 ||
                         Varies(groups, [](const EpisodeGroup& g) { return g.key.target_success; });

  out << trials << " episodes";
  if (!by_object) out << " of " << groups.front().key.object;
  if (!by_uncertainty) out << ", uncertainty " << groups.front().key.uncertainty;
  if (!by_target) out << ", target success " << Target(groups.front().key.target_success);
  out << ". Success is the paper's criterion (the final grasp ended in the goal region); "
         "lifted is reported beside it.";
  double wall_ms = 0.0;
  int timed = 0;
  for (const TrialRecord& record : results.records) {
    if (record.suite != suite || !record.wall_ms) continue;
    wall_ms += *record.wall_ms;
    ++timed;
  }
  if (timed > 0) {
    out << " An episode took " << Fixed(wall_ms / timed / 1000.0, 2) << " s on average, "
        << Duration(wall_ms) << " of worker time in all.";
  }
  out << "\n\n";

  if (suite != SuiteKind::kFig6) RenderGlance(out, groups, by_uncertainty, by_target);

  const GroupColumns columns{
      .object = by_object, .uncertainty = by_uncertainty, .target = by_target};
  out << "|";
  columns.Header(out);
  out << " successes | rate | 90% CI | lifted | mean actions ± 90% CI |\n|";
  columns.Rule(out);
  out << "---:|---:|---|---:|---|\n";
  for (const EpisodeGroup& g : groups) {
    out << "|";
    columns.Cells(out, g.key);
    out << " " << g.success.successes << "/" << g.success.trials << " | " << Percent(g.success.rate)
        << " | " << Interval(g.success) << " | " << g.lifted << "/" << g.success.trials << " | "
        << MeanWithInterval(g.actions) << " |\n";
  }
  RenderFailures(out, results, suite, columns, views);
  AppendFigure(out, suite, figures);
}

void RenderTiming(std::ostringstream& out, const ResultSet& results) {
  const std::vector<TimingRow> rows = SummarizeTiming(results);
  out << "Milliseconds per measurement (median and 90th percentile, linear interpolation "
         "between order statistics); the last column is the median over the median of the "
         "same measure at depth 1 (the paper: ×10 at depth 2, ×60 at depth 3).\n\n";
  out << "| object | measure | depth | n | median ms | p90 ms | median vs depth 1 |\n"
         "|---|---|---:|---:|---:|---:|---:|\n";
  for (const TimingRow& row : rows) {
    std::string ratio = "";
    for (const TimingRow& base : rows) {
      if (base.object == row.object && base.measure == row.measure && base.depth == 1 &&
          base.median_ms > 0.0) {
        ratio = "×" + Fixed(row.median_ms / base.median_ms, 1);
      }
    }
    out << "| " << Cell(row.object) << " | " << Cell(row.measure) << " | "
        << (row.depth > 0 ? std::to_string(row.depth) : "—") << " | " << row.count << " | "
        << Fixed(row.median_ms, 2) << " | " << Fixed(row.p90_ms, 2) << " | " << ratio << " |\n";
  }
}

void RenderCalibration(std::ostringstream& out, const ResultSet& results) {
  const std::vector<CalibrationRow> rows = SummarizeCalibration(results);
  out << "Final grasps aimed with a pose error drawn inside or outside each object's goal "
         "region, then lifted in physics. A goal region is right when grasps inside it hold "
         "(target: at least 95% lifted) and grasps outside it mostly do not.\n\n";
  out << "| object | inside: lifted | rate | 90% CI | outside: lifted | rate | 90% CI |"
         " inside ≥ 95% |\n"
         "|---|---:|---:|---|---:|---:|---|---|\n";
  const auto cells = [](const std::optional<ProportionInterval>& p) {
    if (!p) return std::string("— | — | —");
    return std::to_string(p->successes) + "/" + std::to_string(p->trials) + " | " +
           Percent(p->rate) + " | " + Interval(*p);
  };
  for (const CalibrationRow& row : rows) {
    const std::string meets =
        !row.inside_lifted ? "—" : (row.inside_lifted->rate >= 0.95 ? "yes" : "**no**");
    out << "| " << Cell(row.object) << " | " << cells(row.inside_lifted) << " | "
        << cells(row.outside_lifted) << " | " << meets << " |\n";
  }
}

// Both risk calibration tables (docs/report.md, "Risk calibration").
void RenderRiskCalibration(std::ostringstream& out, const ResultSet& results) {
  const PredictionCalibration predictions = SummarizePredictions(results);
  out << "Does the lookahead predict the filter? For every step whose action a search chose, "
         "the search's one-step predicted risk (Σ_o Pr(o) ρ0 of its posteriors, each at its own "
         "MAP) against the filter's risk once the step was taken, binned by the prediction.\n\n";
  if (predictions.steps == 0) {
    out << "No steps with a prediction.\n";
  } else {
    out << "| predicted risk | steps | mean predicted | mean realized (filter) | "
           "predicted − realized |\n"
           "|---|---:|---:|---:|---:|\n";
    for (const PredictionBin& bin : predictions.bins) {
      char error[32];
      std::snprintf(error, sizeof(error), "%+.3f", bin.mean_error());
      out << "| " << RiskBinLabel(bin.bin) << " | " << bin.steps << " | "
          << Fixed(bin.mean_predicted, 3) << " | " << Fixed(bin.mean_realized, 3) << " | " << error
          << " |\n";
    }
    const MeanInterval& e = *predictions.signed_error;
    char mean[32];
    std::snprintf(mean, sizeof(mean), "%+.4f", e.mean);
    out << "\nOver " << predictions.steps << " steps of " << predictions.episodes
        << " episodes: mean signed error (predicted − realized) " << mean;
    if (e.has_interval()) out << " ± " << Fixed(e.half_width, 4) << " (90% CI)";
    out << ", mean absolute error " << Fixed(predictions.mean_absolute_error, 4)
        << ". Negative: the search is over-confident (it predicts less risk than the filter "
           "then reports).\n";
  }

  const GraspRiskCalibration grasps = SummarizeGraspRisk(results);
  out << "\nDoes the filter's risk predict the grasp? Every final grasp by the filter's risk "
         "when it was made, against how many of those grasps failed (90% Clopper–Pearson "
         "interval).\n\n";
  if (grasps.grasps == 0) {
    out << "No final grasps with a risk.\n";
    return;
  }
  out << "| risk at the final grasp | grasps | mean risk | failed | failure rate | 90% CI |\n"
         "|---|---:|---:|---:|---:|---|\n";
  for (const GraspRiskBin& bin : grasps.bins) {
    out << "| " << RiskBinLabel(bin.bin) << " | " << bin.failures.trials << " | "
        << Fixed(bin.mean_risk, 3) << " | " << bin.failures.successes << " | "
        << Percent(bin.failures.rate) << " | " << Interval(bin.failures) << " |\n";
  }
  out << "\nOver " << grasps.grasps << " final grasps: mean risk " << Fixed(grasps.mean_risk, 3)
      << ", " << grasps.failures << " failed ("
      << Percent(static_cast<double>(grasps.failures) / grasps.grasps) << ").\n";
}

std::string ScalarText(const json& value) {
  return value.is_string() ? value.get<std::string>() : value.dump();
}

// Scalars as they are, lists of scalars joined, objects flattened to "shard.count" two
// levels deep; anything else is left out.
void AddManifestFields(const json& node, const std::string& prefix, int level,
                       std::vector<std::pair<std::string, std::string>>& fields) {
  for (const auto& [key, value] : node.items()) {
    const std::string name = prefix.empty() ? key : prefix + "." + key;
    // The trials' base config is a hundred fields, none of which tells the folders apart.
    if (level == 0 && key == "config") continue;
    if (value.is_primitive() && !value.is_null()) {
      fields.emplace_back(name, ScalarText(value));
    } else if (value.is_array() && std::all_of(value.begin(), value.end(), [](const json& v) {
                 return v.is_primitive() && !v.is_null();
               })) {
      std::string joined;
      for (const json& v : value) joined += (joined.empty() ? "" : ",") + ScalarText(v);
      if (!joined.empty()) fields.emplace_back(name, joined);
    } else if (value.is_object() && level < 1) {
      AddManifestFields(value, name, level + 1, fields);
    }
  }
}

// A folder's manifest.json, shown in the report's sources; its schema is the runner's, so
// only its top-level strings, numbers and booleans are taken, and a bad one is a warning.
void ReadManifest(const std::filesystem::path& folder, ResultSet& results) {
  const std::filesystem::path path = folder / "manifest.json";
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return;
  std::ifstream in(path, std::ios::binary);
  const json manifest = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!manifest.is_object()) {
    results.warnings.push_back(path.string() + ": not a JSON object; not shown");
    return;
  }
  ManifestFields shown{path, {}};
  AddManifestFields(manifest, "", 0, shown.fields);
  results.manifests.push_back(std::move(shown));
}

// "cup 93.0% (87.5–96.6)".
std::string RateOf(const EpisodeGroup& g) {
  return Cell(g.key.object) + " " + Percent(g.success.rate) + " (" +
         Fixed(100 * g.success.lower, 1) + "–" + Fixed(100 * g.success.upper, 1) + ")";
}

std::string Join(const std::vector<std::string>& items) {
  if (items.empty()) return "none";
  std::string joined;
  for (const std::string& item : items) joined += (joined.empty() ? "" : ", ") + item;
  return joined;
}

// The groups of one strategy; for RRG-Info, those at depth 2 (the paper's Figs. 4 and 5)
// when there are any, else at the deepest depth present.
std::vector<const EpisodeGroup*> OfStrategy(const std::vector<EpisodeGroup>& groups,
                                            std::string_view strategy) {
  int depth = -1;
  for (const EpisodeGroup& g : groups) {
    if (g.key.strategy != strategy) continue;
    if (depth != 2) depth = g.key.depth == 2 ? 2 : std::max(depth, g.key.depth);
  }
  std::vector<const EpisodeGroup*> chosen;
  for (const EpisodeGroup& g : groups) {
    if (g.key.strategy == strategy && g.key.depth == depth) chosen.push_back(&g);
  }
  return chosen;
}

// Which objects reach `threshold` (the point estimate), and which do not, with their rates.
void MetAndMissed(std::ostringstream& out, const std::vector<const EpisodeGroup*>& groups,
                  double threshold) {
  std::vector<std::string> met, missed;
  for (const EpisodeGroup* g : groups) {
    if (g->success.rate >= threshold) {
      met.push_back(Cell(g->key.object));
    } else {
      missed.push_back(RateOf(*g));
    }
  }
  out << "at or above " << Percent(threshold) << " on " << met.size() << " of " << groups.size()
      << " objects (" << Join(met) << "); below on " << Join(missed) << ".\n";
}

void FindingsForBars(std::ostringstream& out, const ResultSet& results, SuiteKind suite) {
  const std::vector<EpisodeGroup> groups = SummarizeEpisodes(results, suite);
  const bool high = suite == SuiteKind::kFig5;
  const std::string level = high ? "high" : "low";
  if (const auto open_loop = OfStrategy(groups, "open-loop"); !open_loop.empty()) {
    std::vector<double> rates;
    const EpisodeGroup* lowest = open_loop.front();
    const EpisodeGroup* highest = open_loop.front();
    for (const EpisodeGroup* g : open_loop) {
      rates.push_back(g->success.rate);
      if (g->success.rate < lowest->success.rate) lowest = g;
      if (g->success.rate > highest->success.rate) highest = g;
    }
    out << "- **Open-loop, " << level << " uncertainty.** Paper: "
        << (high ? "seldom succeeds" : "fails frequently for many objects") << ". Ours: median "
        << Percent(Quantile(rates, 0.5)) << " over " << open_loop.size() << " objects, lowest "
        << RateOf(*lowest) << ", highest " << RateOf(*highest) << ".\n";
  }
  if (const auto goal = OfStrategy(groups, "rrg-goal"); !goal.empty()) {
    out << "- **RRG-Goal, " << level << " uncertainty.** Paper: "
        << (high ? "enough for every object but the box and the power drill"
                 : "succeeds nearly all of the time")
        << ". Ours, against the target success: ";
    MetAndMissed(out, goal, goal.front()->key.target_success);
  }
  if (const auto info = OfStrategy(groups, "rrg-info"); !info.empty()) {
    out << "- **" << StrategyLabel("rrg-info", info.front()->key.depth) << ", " << level
        << " uncertainty.** Paper: "
        << (high ? "above 95% for all objects but the cup and the tea box (its 1 cm grid)"
                 : "above 97% for all objects but the tea box")
        << "; our target: " << (high ? "95%" : "97%") << " on every object. Ours: ";
    MetAndMissed(out, info, high ? 0.95 : 0.97);
  }
}

void FindingsForTradeOff(std::ostringstream& out, const ResultSet& results) {
  const std::vector<EpisodeGroup> groups = SummarizeEpisodes(results, SuiteKind::kFig6);
  // Per strategy line, in the paper's order: the first target whose success reaches 90%.
  std::map<std::tuple<int, std::string, int>, std::vector<const EpisodeGroup*>> lines;
  for (const EpisodeGroup& g : groups) {
    lines[{StrategyRank(g.key.strategy), g.key.strategy, g.key.depth}].push_back(&g);
  }
  std::vector<std::string> reached;
  for (auto& [key, points] : lines) {
    std::sort(points.begin(), points.end(), [](const EpisodeGroup* a, const EpisodeGroup* b) {
      return a->key.target_success < b->key.target_success;
    });
    const std::string label = StrategyLabel(std::get<1>(key), std::get<2>(key));
    const auto first = std::find_if(points.begin(), points.end(),
                                    [](const EpisodeGroup* g) { return g->success.rate >= 0.9; });
    if (first == points.end()) {
      const EpisodeGroup* best = *std::max_element(
          points.begin(), points.end(), [](const EpisodeGroup* a, const EpisodeGroup* b) {
            return a->success.rate < b->success.rate;
          });
      reached.push_back(label + " never (best " + Percent(best->success.rate) + " at target " +
                        Target(best->key.target_success) + ")");
    } else {
      reached.push_back(label + " in " + MeanWithInterval((*first)->actions) + " actions (target " +
                        Target((*first)->key.target_success) + ", " +
                        Percent((*first)->success.rate) + ")");
    }
  }
  out << "- **Actions to reach 90% success (Fig. 6).** Paper: depth 2 in about 4 actions, depth "
         "1 in about 7, depth 3 no better than 2, RRG-Goal poor on the drill. Ours: "
      << Join(reached) << ".\n";

  // Risk against entropy at the leaves: RRG-Info D=1 and RRG-Info-Entropy at equal targets.
  std::map<double, const EpisodeGroup*> risk, entropy;
  for (const EpisodeGroup& g : groups) {
    if (g.key.strategy == "rrg-info" && g.key.depth == 1) risk[g.key.target_success] = &g;
    if (g.key.strategy == "rrg-info-entropy") entropy[g.key.target_success] = &g;
  }
  int common = 0, more_success = 0, fewer_actions = 0;
  for (const auto& [target, g] : risk) {
    const auto it = entropy.find(target);
    if (it == entropy.end()) continue;
    ++common;
    more_success += g->success.rate > it->second->success.rate ? 1 : 0;
    fewer_actions += g->actions.mean < it->second->actions.mean ? 1 : 0;
  }
  if (common > 0) {
    out << "- **Risk against entropy at the leaves.** Paper: risk is substantially better. Ours: "
           "RRG-Info D=1 succeeds more often than RRG-Info-Entropy at "
        << more_success << " of " << common << " targets, and takes fewer actions at "
        << fewer_actions << " of " << common << ".\n";
  }
}

void FindingsForTiming(std::ostringstream& out, const ResultSet& results) {
  const std::vector<TimingRow> rows = SummarizeTiming(results);
  for (const TimingRow& base : rows) {
    if (base.measure != "select" || base.depth != 1 || base.median_ms <= 0.0) continue;
    std::vector<std::string> ratios;
    for (const TimingRow& row : rows) {
      if (row.object == base.object && row.measure == "select" && row.depth > 1) {
        ratios.push_back("×" + Fixed(row.median_ms / base.median_ms, 1) + " at depth " +
                         std::to_string(row.depth));
      }
    }
    out << "- **First action selection, " << Cell(base.object)
        << ".** Paper: 3 s at depth 1 (Python), ×10 at depth 2, ×60 at depth 3. Ours: "
        << Fixed(base.median_ms, 1) << " ms at depth 1 (median), " << Join(ratios) << ".\n";
  }
}

// The report's one line on its viewer pages: how many, and how many reproduced.
void RenderViewSummary(std::ostringstream& out, const ResultSet& results,
                       const FailureViews& views) {
  const std::vector<const TrialRecord*> sample = SampleFailedEpisodes(results, views.per_cause);
  if (sample.empty()) return;   // No failure of a kind with pages: nothing to say.
  std::array<int, 3> counts{};  // reproduced, differs, not re-run
  for (const TrialRecord* record : sample) {
    const auto it = views.links.find({record->suite, record->id});
    const RerunStatus status = it == views.links.end() ? RerunStatus::kNotRerun : it->second.status;
    ++counts[static_cast<int>(status)];
  }
  out << "\nViewer pages of " << sample.size() << " failed episodes (up to " << views.per_cause
      << " per cell of each \"why episodes failed\" table), re-run with view recording ("
      << (views.seconds < 120.0 ? Fixed(views.seconds, 1) + " s" : Duration(1000.0 * views.seconds))
      << "): " << counts[0] << " reproduced their results line, " << counts[1]
      << " re-run differs, " << counts[2] << " not re-run.\n";
}

void RenderFindings(std::ostringstream& out, const ResultSet& results) {
  std::ostringstream findings;
  const std::vector<SuiteKind> present = SuitesPresent(results);
  const auto has = [&present](SuiteKind suite) {
    return std::find(present.begin(), present.end(), suite) != present.end();
  };
  if (has(SuiteKind::kFig5)) FindingsForBars(findings, results, SuiteKind::kFig5);
  if (has(SuiteKind::kFig4)) FindingsForBars(findings, results, SuiteKind::kFig4);
  if (has(SuiteKind::kFig6)) FindingsForTradeOff(findings, results);
  if (has(SuiteKind::kTiming)) FindingsForTiming(findings, results);
  if (findings.str().empty()) return;
  out << "\n## Beside the paper\n\n"
      << "Each of the paper's claims (Section V-A) beside what these results show; a rate is "
         "compared by its point estimate, with the 90% interval in parentheses.\n\n"
      << findings.str();
}

}  // namespace

std::string SourceLine::ToString() const { return file.string() + ":" + std::to_string(line); }

TrialRecord ParseResultLine(std::string_view line, const SourceLine& source) {
  const json root = json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (root.is_discarded()) TACTEX_THROW(source.ToString() << ": not valid JSON");
  if (!root.is_object()) TACTEX_THROW(source.ToString() << ": not a JSON object");
  const LineReader reader(root, source);

  TrialRecord record;
  record.source = source;
  const std::string suite = reader.String("suite");
  if (suite == kCalibrateSuite) {
    TACTEX_THROW(source.ToString()
                 << ": a line of tactex calibrate, whose folders the report does not read; "
                    "tactex calibrate --object NAME --seed S --out DIR --resume prints its "
                    "table again");
  }
  try {
    record.suite = ParseSuite(suite);
  } catch (const Error& e) {
    TACTEX_THROW(source.ToString() << ": " << e.what());
  }
  record.version = reader.Require("version").dump();
  record.id = reader.String("trial.id");
  record.index = reader.Integer("trial.index");
  record.object = reader.String("trial.object");

  // Episodes are grouped by all of these; the other suites carry them when they apply.
  const bool episode = IsEpisodeSuite(record.suite);
  if (episode || reader.Has("trial.strategy")) record.strategy = reader.String("trial.strategy");
  // The runner gives a depth only to strategies that search to a chosen one (rrg-info).
  if (reader.Has("trial.depth")) record.depth = reader.Depth("trial.depth");
  if (episode || reader.Has("trial.uncertainty")) {
    record.uncertainty = reader.String("trial.uncertainty");
  }
  if (episode || reader.Has("trial.target_success")) {
    record.target_success = reader.Number("trial.target_success");
  }

  switch (record.suite) {
    case SuiteKind::kFig4:
    case SuiteKind::kFig5:
    case SuiteKind::kFig6: {
      record.success = reader.Bool("outcome.success");
      record.in_goal = reader.Bool("outcome.in_goal");
      record.lifted = reader.Bool("outcome.lifted");
      const int64_t actions = reader.Integer("outcome.actions");
      if (actions < 0)
        TACTEX_THROW(source.ToString() << ": outcome.actions must be >= 0, got " << actions);
      record.actions = static_cast<int>(actions);
      if (reader.Has("wall_ms")) record.wall_ms = reader.Number("wall_ms");
      ClassifyFailure(root, record);
      ReadRiskSteps(root, source, record);
      break;
    }
    case SuiteKind::kGoalCalibration:
      record.inside = reader.Bool("inside");
      // The grasp's outcome at the top level, or in an episode-style "outcome".
      record.lifted = reader.Has("lifted") ? reader.Bool("lifted") : reader.Bool("outcome.lifted");
      if (reader.Has("in_goal"))
        record.in_goal = reader.Bool("in_goal");
      else if (reader.Has("outcome.in_goal"))
        record.in_goal = reader.Bool("outcome.in_goal");
      break;
    case SuiteKind::kTiming: {
      record.measure = reader.String("measure");
      // Per-update measures need no depth; a missing one is shown as "—".
      if (reader.Has("depth")) record.depth = reader.Depth("depth");
      record.ms = reader.Number("ms");
      if (record.ms < 0.0)
        TACTEX_THROW(source.ToString() << ": ms must be >= 0, got " << record.ms);
      break;
    }
  }

  json stripped = root;
  DropTimings(stripped);
  // A trial's index is its place in the list it ran from: `--suite fig6` and `--suite all`
  // run the same fig6 trial at different places.
  stripped["trial"].erase("index");
  record.fingerprint = stripped.dump();
  return record;
}

ResultSet ReadResultFolders(std::span<const std::filesystem::path> folders) {
  namespace fs = std::filesystem;
  if (folders.empty()) TACTEX_THROW("no results folders given");
  ResultSet results;
  std::map<std::pair<SuiteKind, std::string>, size_t> seen;
  for (const fs::path& folder : folders) {
    std::error_code error;
    if (!fs::is_directory(folder, error)) {
      TACTEX_THROW(folder.string() << ": not a results folder (no such directory)");
    }
    std::vector<fs::path> files;
    fs::directory_iterator entries(folder, error);
    if (error) TACTEX_THROW(folder.string() << ": cannot be listed (" << error.message() << ")");
    for (const fs::directory_entry& entry : entries) {
      if (entry.path().extension() == ".jsonl" && entry.is_regular_file(error)) {
        files.push_back(entry.path());
      }
    }
    ReadManifest(folder, results);
    if (files.empty()) TACTEX_THROW(folder.string() << ": no *.jsonl results files in it");
    std::sort(files.begin(), files.end());

    for (const fs::path& file : files) {
      std::ifstream in(file, std::ios::binary);
      if (!in) TACTEX_THROW(file.string() << ": cannot be read");
      std::stringstream buffer;
      buffer << in.rdbuf();
      const std::string text = buffer.str();
      results.files.push_back(file);

      size_t start = 0;
      int line_number = 0;
      while (start < text.size()) {
        ++line_number;
        const size_t end = text.find('\n', start);
        const bool terminated = end != std::string::npos;
        std::string_view line(text.data() + start, (terminated ? end : text.size()) - start);
        start = terminated ? end + 1 : text.size();
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        if (line.find_first_not_of(" \t") == std::string_view::npos) continue;
        const SourceLine source{file, line_number};
        // A run killed mid-write leaves a last line without its newline.
        if (!terminated && json::parse(line, nullptr, false).is_discarded()) {
          results.warnings.push_back(source.ToString() +
                                     ": ignoring a torn last line (no newline, not valid JSON)");
          continue;
        }
        TrialRecord record = ParseResultLine(line, source);
        const auto key = std::make_pair(record.suite, record.id);
        const auto it = seen.find(key);
        if (it == seen.end()) {
          seen.emplace(key, results.records.size());
          results.records.push_back(std::move(record));
          continue;
        }
        const TrialRecord& first = results.records[it->second];
        if (first.fingerprint != record.fingerprint) {
          TACTEX_THROW("conflicting duplicate of trial "
                       << record.id << " of suite " << SuiteName(record.suite) << ": "
                       << first.source.ToString() << " and " << source.ToString() << " disagree");
        }
        ++results.duplicates;
      }
    }
  }

  std::map<SuiteKind, std::set<std::string>> versions;
  for (const TrialRecord& record : results.records) versions[record.suite].insert(record.version);
  for (const auto& [suite, names] : versions) {
    if (names.size() < 2) continue;
    std::string list;
    for (const std::string& name : names) list += (list.empty() ? "" : ", ") + name;
    results.warnings.push_back("suite " + std::string(SuiteName(suite)) +
                               " mixes results versions " + list);
  }

  std::sort(results.records.begin(), results.records.end(),
            [](const TrialRecord& a, const TrialRecord& b) {
              return std::tie(a.suite, a.index, a.id) < std::tie(b.suite, b.index, b.id);
            });
  return results;
}

int StrategyRank(std::string_view strategy) {
  constexpr std::string_view kOrder[] = {"open-loop", "rrg-goal", "rrg-info", "rrg-info-entropy"};
  for (int i = 0; i < 4; ++i) {
    if (kOrder[i] == strategy) return i;
  }
  return 4;
}

std::string StrategyLabel(std::string_view strategy, int depth) {
  if (strategy == "open-loop") return "Open-loop";
  if (strategy == "rrg-goal") return "RRG-Goal";
  if (strategy == "rrg-info") return depth > 0 ? "RRG-Info D=" + std::to_string(depth) : "RRG-Info";
  if (strategy == "rrg-info-entropy") return "RRG-Info-Entropy";
  return std::string(strategy);
}

std::vector<EpisodeGroup> SummarizeEpisodes(const ResultSet& results, SuiteKind suite) {
  std::map<GroupKey, std::vector<const TrialRecord*>> members;
  for (const TrialRecord& record : results.records) {
    if (record.suite != suite) continue;
    members[GroupKey{record.suite, record.object, record.strategy, record.depth, record.uncertainty,
                     record.target_success}]
        .push_back(&record);
  }
  std::vector<EpisodeGroup> groups;
  for (const auto& [key, records] : members) {
    EpisodeGroup group;
    group.key = key;
    int successes = 0;
    std::vector<double> actions;
    for (const TrialRecord* record : records) {
      successes += record->success ? 1 : 0;
      group.in_goal += record->in_goal ? 1 : 0;
      group.lifted += record->lifted ? 1 : 0;
      actions.push_back(record->actions);
    }
    group.success = ClopperPearson(successes, static_cast<int>(records.size()));
    group.actions = StudentTMean(actions);
    groups.push_back(std::move(group));
  }
  std::sort(groups.begin(), groups.end(), [](const EpisodeGroup& a, const EpisodeGroup& b) {
    const GroupKey& x = a.key;
    const GroupKey& y = b.key;
    return std::make_tuple(x.object, StrategyRank(x.strategy), x.strategy, x.depth, x.uncertainty,
                           x.target_success) < std::make_tuple(y.object, StrategyRank(y.strategy),
                                                               y.strategy, y.depth, y.uncertainty,
                                                               y.target_success);
  });
  return groups;
}

std::vector<FailureRow> SummarizeFailures(const ResultSet& results, SuiteKind suite) {
  std::map<GroupKey, FailureRow> rows;
  std::map<GroupKey, std::array<std::vector<double>, 3>> misses;
  for (const TrialRecord& record : results.records) {
    if (record.suite != suite) continue;
    const GroupKey key{record.suite, record.object,      record.strategy,
                       record.depth, record.uncertainty, record.target_success};
    FailureRow& row = rows[key];
    row.key = key;
    ++row.trials;
    switch (record.failure) {
      case Failure::kNone:
        break;
      case Failure::kActionLimit:
        ++row.action_limit;
        break;
      case Failure::kObjectMoved:
        ++row.object_moved;
        break;
      case Failure::kMissedGrasp:
        ++row.missed_grasp;
        for (int axis = 0; axis < 3; ++axis) {
          misses[key][axis].push_back(std::abs((*record.aim_error)[axis]));
        }
        break;
      case Failure::kDiverged:
        ++row.diverged;
        break;
      case Failure::kUnknown:
        ++row.unknown;
        break;
    }
  }
  std::vector<FailureRow> out;
  for (const EpisodeGroup& group : SummarizeEpisodes(results, suite)) {
    FailureRow row = rows.at(group.key);
    if (row.action_limit + row.object_moved + row.missed_grasp + row.diverged + row.unknown == 0) {
      continue;
    }
    if (const auto it = misses.find(group.key); it != misses.end()) {
      std::array<double, 3> median{};
      for (int axis = 0; axis < 3; ++axis) median[axis] = Quantile(it->second[axis], 0.5);
      row.median_miss = median;
    }
    out.push_back(std::move(row));
  }
  return out;
}

std::vector<CalibrationRow> SummarizeCalibration(const ResultSet& results) {
  // Per object: {inside, outside} × {lifted, trials}.
  std::map<std::string, std::array<std::array<int, 2>, 2>> counts;
  for (const TrialRecord& record : results.records) {
    if (record.suite != SuiteKind::kGoalCalibration) continue;
    auto& cell = counts[record.object][record.inside ? 0 : 1];
    cell[0] += record.lifted ? 1 : 0;
    cell[1] += 1;
  }
  std::vector<CalibrationRow> rows;
  for (const auto& [object, count] : counts) {
    CalibrationRow row;
    row.object = object;
    if (count[0][1] > 0) row.inside_lifted = ClopperPearson(count[0][0], count[0][1]);
    if (count[1][1] > 0) row.outside_lifted = ClopperPearson(count[1][0], count[1][1]);
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<TimingRow> SummarizeTiming(const ResultSet& results) {
  std::map<std::tuple<std::string, std::string, int>, std::vector<double>> samples;
  for (const TrialRecord& record : results.records) {
    if (record.suite != SuiteKind::kTiming) continue;
    samples[{record.object, record.measure, record.depth}].push_back(record.ms);
  }
  std::vector<TimingRow> rows;
  for (const auto& [key, ms] : samples) {
    rows.push_back(TimingRow{.object = std::get<0>(key),
                             .measure = std::get<1>(key),
                             .depth = std::get<2>(key),
                             .count = static_cast<int>(ms.size()),
                             .median_ms = Quantile(ms, 0.5),
                             .p90_ms = Quantile(ms, 0.9)});
  }
  return rows;
}

int RiskBin(double risk) {
  int bin = 0;
  while (bin + 1 < kRiskBins && risk >= (bin + 1) / 10.0) ++bin;
  return bin;
}

std::string RiskBinLabel(int bin) {
  if (bin < 0 || bin >= kRiskBins) TACTEX_THROW("risk bin must be in [0, 9], got " << bin);
  return "[" + Fixed(bin / 10.0, 1) + ", " + Fixed((bin + 1) / 10.0, 1) +
         (bin + 1 == kRiskBins ? "]" : ")");
}

PredictionCalibration SummarizePredictions(const ResultSet& results) {
  PredictionCalibration calibration;
  std::array<PredictionBin, kRiskBins> bins{};
  std::vector<double> errors;
  double absolute = 0.0;
  for (const TrialRecord& record : results.records) {
    if (!IsEpisodeSuite(record.suite) || record.predictions.empty()) continue;
    ++calibration.episodes;
    for (const RiskPrediction& p : record.predictions) {
      PredictionBin& bin = bins[RiskBin(p.predicted)];
      ++bin.steps;
      bin.mean_predicted += p.predicted;
      bin.mean_realized += p.realized;
      errors.push_back(p.predicted - p.realized);
      absolute += std::abs(p.predicted - p.realized);
    }
  }
  for (int b = 0; b < kRiskBins; ++b) {
    PredictionBin& bin = bins[b];
    if (bin.steps == 0) continue;
    bin.bin = b;
    bin.mean_predicted /= bin.steps;
    bin.mean_realized /= bin.steps;
    calibration.bins.push_back(bin);
  }
  calibration.steps = static_cast<int>(errors.size());
  if (!errors.empty()) {
    calibration.signed_error = StudentTMean(errors);
    calibration.mean_absolute_error = absolute / calibration.steps;
  }
  return calibration;
}

GraspRiskCalibration SummarizeGraspRisk(const ResultSet& results) {
  GraspRiskCalibration calibration;
  std::array<int, kRiskBins> grasps{};
  std::array<int, kRiskBins> failures{};
  std::array<double, kRiskBins> risk{};
  for (const TrialRecord& record : results.records) {
    if (!IsEpisodeSuite(record.suite) || !record.final_grasp_risk) continue;
    const int b = RiskBin(*record.final_grasp_risk);
    ++grasps[b];
    failures[b] += record.success ? 0 : 1;
    risk[b] += *record.final_grasp_risk;
    ++calibration.grasps;
    calibration.failures += record.success ? 0 : 1;
    calibration.mean_risk += *record.final_grasp_risk;
  }
  for (int b = 0; b < kRiskBins; ++b) {
    if (grasps[b] == 0) continue;
    calibration.bins.push_back({b, risk[b] / grasps[b], ClopperPearson(failures[b], grasps[b])});
  }
  if (calibration.grasps > 0) calibration.mean_risk /= calibration.grasps;
  return calibration;
}

std::vector<SuiteKind> SuitesPresent(const ResultSet& results) {
  std::set<SuiteKind> present;
  for (const TrialRecord& record : results.records) present.insert(record.suite);
  return {present.begin(), present.end()};
}

std::vector<const TrialRecord*> SampleFailedEpisodes(const ResultSet& results, int per_cause) {
  std::vector<const TrialRecord*> sample;
  for (const auto& [key, records] : FailureSamples(results, per_cause)) {
    sample.insert(sample.end(), records.begin(), records.end());
  }
  std::sort(sample.begin(), sample.end(), [](const TrialRecord* a, const TrialRecord* b) {
    return std::tie(a->suite, a->index, a->id) < std::tie(b->suite, b->index, b->id);
  });
  return sample;
}

const json* FindField(const json& root, std::string_view dotted_path) {
  return Find(root, dotted_path);
}

std::string ViewFileName(std::string_view trial_id) {
  std::string name = "views/";
  for (char c : trial_id) {
    const bool kept = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '_' || c == '-';
    name += kept ? c : '_';
  }
  return name + ".html";
}

std::vector<std::string> EpisodeDifferences(const json& recorded, const json& rerun) {
  std::vector<std::string> differences;
  const auto compare = [&](std::string_view what, const json* a, const json* b) {
    if (a == nullptr && b == nullptr) return;
    if (a != nullptr && b != nullptr && SameValue(*a, *b)) return;
    differences.push_back(std::string(what) + " " + (a ? Shown(*a, 120) : "absent") + ", re-run " +
                          (b ? Shown(*b, 120) : "absent"));
  };
  compare("true_pose", Find(recorded, "true_pose"), Find(rerun, "true_pose"));
  const json* steps_a = Find(recorded, "steps");
  const json* steps_b = Find(rerun, "steps");
  const bool arrays = steps_a && steps_b && steps_a->is_array() && steps_b->is_array();
  if (!arrays || steps_a->size() != steps_b->size()) {
    const auto count = [](const json* steps) {
      return steps && steps->is_array() ? std::to_string(steps->size()) : std::string("none");
    };
    differences.push_back("steps " + count(steps_a) + ", re-run " + count(steps_b));
  } else {
    for (size_t i = 0; i < steps_a->size(); ++i) {
      const json* wrt_a = Find((*steps_a)[i], "wrt");
      const json* wrt_b = Find((*steps_b)[i], "wrt");
      if (wrt_a && wrt_b && *wrt_a == *wrt_b) continue;
      compare("steps[" + std::to_string(i) + "].wrt", wrt_a, wrt_b);
      break;  // The episodes parted here; what follows differs as a consequence.
    }
  }
  for (const char* key :
       {"outcome.in_goal", "outcome.lifted", "outcome.success", "outcome.actions"}) {
    compare(key, Find(recorded, key), Find(rerun, key));
  }
  if (arrays && !steps_a->empty() && !steps_b->empty()) {
    compare("final estimate (last step's map)", Find(steps_a->back(), "map"),
            Find(steps_b->back(), "map"));
    compare("last step's at", Find(steps_a->back(), "at"), Find(steps_b->back(), "at"));
  }
  return differences;
}

std::string RenderMarkdown(const ResultSet& results, std::span<const FigureFile> figures,
                           std::string_view figures_note, const FailureViews& views) {
  std::ostringstream out;
  out << "# tactex experiment report\n\n"
      << results.records.size() << " trials from " << results.files.size() << " results files";
  if (results.duplicates > 0) out << " (" << results.duplicates << " repeated lines dropped)";
  out << ". Every interval is two-sided at 90%: success rates with the exact Clopper–Pearson "
         "binomial interval, mean actions with the Student-t interval (both from Boost.Math). "
         "See docs/report.md for how to read each table.\n";
  if (!figures_note.empty()) out << "\nFigures: " << figures_note << "\n";
  if (views.per_cause > 0) RenderViewSummary(out, results, views);
  for (const std::string& warning : results.warnings) out << "\nWarning: " << warning << "\n";
  RenderFindings(out, results);

  for (SuiteKind suite : SuitesPresent(results)) {
    out << "\n## " << SuiteTitle(suite) << "\n\n";
    switch (suite) {
      case SuiteKind::kFig4:
      case SuiteKind::kFig5:
      case SuiteKind::kFig6:
        RenderEpisodeSuite(out, results, suite, figures, views);
        break;
      case SuiteKind::kTiming:
        RenderTiming(out, results);
        break;
      case SuiteKind::kGoalCalibration:
        RenderCalibration(out, results);
        break;
    }
  }
  const std::vector<SuiteKind> present = SuitesPresent(results);
  if (std::any_of(present.begin(), present.end(), IsEpisodeSuite)) {
    out << "\n## Risk calibration — does the search predict the filter, and the filter the "
           "grasp?\n\n";
    RenderRiskCalibration(out, results);
  }
  out << "\n## Sources\n\n";
  for (const std::filesystem::path& file : results.files) out << "- `" << file.string() << "`\n";
  for (const ManifestFields& manifest : results.manifests) {
    out << "- `" << manifest.path.string() << "`";
    for (size_t i = 0; i < manifest.fields.size(); ++i) {
      out << (i == 0 ? ": " : ", ") << manifest.fields[i].first << " = `"
          << manifest.fields[i].second << "`";
    }
    out << "\n";
  }
  return out.str();
}

}  // namespace tactex::experiment::report
