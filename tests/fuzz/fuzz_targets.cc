#include "fuzz/fuzz_targets.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "tactex/common/error.h"
#include "tactex/experiment/episode.h"
#include "tactex/experiment/report.h"
#include "tactex/experiment/results.h"
#include "tactex/experiment/runner.h"
#include "tactex/experiment/suite.h"
#include "tactex/geometry/mesh.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/object_model.h"
#include "tactex/planning/policy.h"

namespace tactex::fuzz {
namespace {

namespace fs = std::filesystem;

// A scratch folder of this process (in memory when /dev/shm exists), removed at exit.
class Scratch {
 public:
  Scratch() {
    std::error_code error;
    const fs::path base =
        fs::is_directory("/dev/shm", error) ? fs::path("/dev/shm") : fs::temp_directory_path();
    root_ = base / ("tactex-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(root_ / "box");
    // The box's own meshes, so that a valid object.yaml loads whole.
    const fs::path box = model::SourceDataDir() / "objects" / "box";
    fs::copy_file(box / "mesh.obj", root_ / "box" / "mesh.obj",
                  fs::copy_options::overwrite_existing);
    fs::copy_file(box / "convex_parts.obj", root_ / "box" / "convex_parts.obj",
                  fs::copy_options::overwrite_existing);
  }
  ~Scratch() {
    std::error_code ignored;
    fs::remove_all(root_, ignored);
  }
  const fs::path& root() const { return root_; }

 private:
  fs::path root_;
};

const Scratch& TheScratch() {
  static const Scratch scratch;
  return scratch;
}

void WriteFile(const fs::path& path, std::span<const uint8_t> data) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
  out.close();
  TACTEX_CHECK(out.good());
}

void CheckMesh(const geometry::TriangleMesh& mesh) {
  TACTEX_CHECK(!mesh.triangles.empty());
  const int n = static_cast<int>(mesh.vertices.size());
  for (const Eigen::Vector3d& v : mesh.vertices) TACTEX_CHECK(v.allFinite());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    TACTEX_CHECK(t.minCoeff() >= 0 && t.maxCoeff() < n);
  }
  TACTEX_CHECK(std::isfinite(mesh.Volume()));
  TACTEX_CHECK(mesh.VolumeCentroid().allFinite());
}

}  // namespace

void FuzzObjectYaml(std::span<const uint8_t> data) {
  const fs::path folder = TheScratch().root() / "box";
  WriteFile(folder / "object.yaml", data);
  try {
    const model::ObjectModel object = model::LoadObject(folder);
    TACTEX_CHECK(object.name == "box");
    TACTEX_CHECK(!object.wrts.empty());
    TACTEX_CHECK(object.goal().kind == model::WrtKind::kGoal);
    TACTEX_CHECK(object.mass_kg > 0 && std::isfinite(object.mass_kg));
    TACTEX_CHECK(object.goal_region.x_m > 0 && object.goal_region.y_m > 0 &&
                 object.goal_region.theta_rad > 0);
    TACTEX_CHECK(object.center_of_mass.allFinite());
    CheckMesh(object.mesh);
    for (const geometry::TriangleMesh& part : object.convex_parts) CheckMesh(part);
    for (const model::Wrt& wrt : object.wrts) {
      TACTEX_CHECK(!wrt.waypoints.empty());
      for (const Eigen::Isometry3d& waypoint : wrt.waypoints) {
        TACTEX_CHECK(waypoint.matrix().allFinite());
      }
    }
  } catch (const Error&) {
    // Bad input, reported as such.
  }
}

void FuzzMesh(std::span<const uint8_t> data, std::string_view extension) {
  const fs::path file = TheScratch().root() / ("mesh" + std::string(extension));
  WriteFile(file, data);
  try {
    CheckMesh(geometry::LoadMesh(file));
  } catch (const Error&) {
  }
  try {
    for (const geometry::TriangleMesh& part : geometry::LoadMeshParts(file)) CheckMesh(part);
  } catch (const Error&) {
  }
}

void FuzzCliOptions(std::span<const uint8_t> data) {
  const std::string text(reinterpret_cast<const char*>(data.data()), data.size());
  try {
    const geometry::TablePose pose = geometry::ParseTablePose(text, "--at");
    TACTEX_CHECK(pose.IsFinite());
  } catch (const Error&) {
  }
  try {
    const experiment::Uncertainty u = experiment::Uncertainty::Parse(text);
    TACTEX_CHECK(std::isfinite(u.sigma_x_m) && u.sigma_x_m > 0);
    TACTEX_CHECK(std::isfinite(u.sigma_y_m) && u.sigma_y_m > 0);
    TACTEX_CHECK(std::isfinite(u.sigma_theta_rad) && u.sigma_theta_rad > 0);
  } catch (const Error&) {
  }
  try {
    const planning::Strategy strategy = planning::ParseStrategy(text);
    TACTEX_CHECK(planning::StrategyName(strategy) == text);
  } catch (const Error&) {
  }
}

void FuzzResultsFile(std::span<const uint8_t> data) {
  static const experiment::Suite suite = experiment::MakeSuite(
      {.name = "fig4", .objects = {"can"}, .strategies = {"open-loop"}, .trials = 2}, {"can"});
  static const experiment::Manifest manifest = experiment::Manifest::For(suite, {});
  const fs::path dir = TheScratch().root() / "results";
  std::error_code ignored;
  fs::remove_all(dir, ignored);
  fs::create_directories(dir);
  const std::string manifest_text = manifest.ToJson().dump(2);
  WriteFile(dir / experiment::ResultsFolder::kManifestFile,
            {reinterpret_cast<const uint8_t*>(manifest_text.data()), manifest_text.size()});
  const fs::path results = dir / experiment::ResultsFolder::kResultsFile;
  WriteFile(results, data);

  const experiment::ResultsContents before =
      experiment::ResultsFolder::Check(dir, manifest, /*resume=*/true);
  for (const nlohmann::json& line : before.lines) {
    TACTEX_CHECK(line.at("trial").at("id").is_string());
  }
  try {
    const experiment::ResumePoint point = experiment::FindResumePoint(suite.trials, before.lines);
    TACTEX_CHECK(point.done_ids.size() == point.lines.size());
    TACTEX_CHECK(point.done_ids.size() <= suite.trials.size());
    TACTEX_CHECK(point.successes >= 0 && point.successes <= point.episodes);
  } catch (const Error&) {
    // A line of one of the suite's trials without a readable outcome.
  }

  try {
    const fs::path folders[] = {dir};
    const experiment::report::ResultSet set = experiment::report::ReadResultFolders(folders);
    for (const experiment::report::TrialRecord& record : set.records) {
      TACTEX_CHECK(!record.id.empty());
    }
  } catch (const Error&) {
    // A bad line, named with its file and line number.
  }

  // An append after whatever the file holds: every earlier complete line stays, and the new
  // one reads back whole, even after a torn last line.
  const nlohmann::json appended = {{"suite", "fig4"}, {"trial", {{"id", "fuzz/appended"}}}};
  experiment::ResultsFolder::Open(dir, manifest, /*resume=*/true)->Append(appended);
  const experiment::ResultsContents after = experiment::ReadResults(results);
  TACTEX_CHECK(after.lines.size() == before.lines.size() + 1);
  TACTEX_CHECK(after.ignored_lines == before.ignored_lines);
  TACTEX_CHECK(after.lines.back() == appended);
  TACTEX_CHECK(!after.ends_mid_line);
}

void RunTarget(std::string_view target, std::span<const uint8_t> data) {
  if (target == "object_yaml") return FuzzObjectYaml(data);
  if (target == "mesh_obj") return FuzzMesh(data, ".obj");
  if (target == "mesh_stl") return FuzzMesh(data, ".stl");
  if (target == "mesh_ply") return FuzzMesh(data, ".ply");
  if (target == "cli_options") return FuzzCliOptions(data);
  if (target == "results_file") return FuzzResultsFile(data);
  TACTEX_THROW("unknown fuzz target '" << target << "'");
}

}  // namespace tactex::fuzz
