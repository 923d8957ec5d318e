#pragma once

// Synthetic results folders for the report tests: lines in the format `tactex experiment`
// writes (one JSON object per line, "suite", "version", "trial", and the suite's fields).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "testing/temp_dir.h"

namespace tactex::experiment::testing {

/// A fresh, empty folder (tactex::testing::TempDir) with subfolders made on demand.
class TempFolder : public tactex::testing::TempDir {
 public:
  std::filesystem::path Sub(const std::string& name) const {
    std::filesystem::create_directories(path() / name);
    return path() / name;
  }
};

/// The runner's "version": the tactex version and the results format.
inline nlohmann::json Version(int results_format) {
  return {{"tactex", "0.1.0"}, {"results_format", results_format}};
}

inline nlohmann::json Trial(const std::string& id, int index, const std::string& object,
                            const std::string& strategy, int depth, const std::string& uncertainty,
                            double target_success) {
  // As the runner writes them: a depth only for rrg-info, extra fields beside.
  return {{"id", id},
          {"index", index},
          {"kind", "episode"},
          {"object", object},
          {"strategy", strategy},
          {"depth", strategy == "rrg-info" ? nlohmann::json(depth) : nlohmann::json(nullptr)},
          {"uncertainty", uncertainty},
          {"target_success", target_success},
          {"seed", 7 * index + 1}};
}

/// One episode line as `experiment::ToJson(EpisodeResult)` plus "suite" and "trial".
inline nlohmann::json EpisodeLine(const std::string& suite, const std::string& id, int index,
                                  const std::string& object, const std::string& strategy, int depth,
                                  bool success, int actions, double wall_ms = 12.5,
                                  const std::string& uncertainty = "low",
                                  double target_success = 0.9) {
  return {{"suite", suite},
          {"version", Version(1)},
          {"trial", Trial(id, index, object, strategy, depth, uncertainty, target_success)},
          {"object", object},
          {"strategy", strategy},
          {"depth", depth},
          {"seed", 1000 + index},
          {"steps", {{{"wrt", "grasp"}, {"select_ms", wall_ms / 2}, {"update_ms", 1.0}}}},
          {"outcome",
           {{"in_goal", success}, {"lifted", success}, {"success", success}, {"actions", actions}}},
          {"wall_ms", wall_ms}};
}

inline nlohmann::json CalibrationLine(const std::string& id, int index, const std::string& object,
                                      bool inside, bool lifted) {
  return {{"suite", "goal-calibration"},
          {"version", Version(1)},
          // The runner's calibration trials have no strategy, depth, prior or target.
          {"trial",
           {{"id", id},
            {"index", index},
            {"kind", "calibration"},
            {"object", object},
            {"strategy", nullptr},
            {"depth", nullptr},
            {"uncertainty", nullptr},
            {"target_success", nullptr},
            {"inside", inside}}},
          {"inside", inside},
          {"lifted", lifted},
          {"in_goal", inside}};
}

inline nlohmann::json TimingLine(const std::string& id, int index, const std::string& measure,
                                 int depth, double ms) {
  return {{"suite", "timing"},
          {"version", Version(1)},
          {"trial", Trial(id, index, "power_drill", "rrg-info", depth, "high", 0.9)},
          {"measure", measure},
          {"depth", depth},
          {"ms", ms}};
}

/// Writes `text` to `path` as it is (the caller chooses the newlines).
inline void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

/// Appends each line with its newline.
inline void AppendLines(const std::filesystem::path& path,
                        const std::vector<nlohmann::json>& lines) {
  std::ofstream out(path, std::ios::binary | std::ios::app);
  for (const nlohmann::json& line : lines) out << line.dump() << "\n";
}

}  // namespace tactex::experiment::testing
