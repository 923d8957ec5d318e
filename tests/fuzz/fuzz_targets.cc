#include "fuzz/fuzz_targets.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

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

// The 2 cm cube of FuzzObjectLoad's meshes, [x0, x1] along x, resting on z = 0. Small, so
// that the coverage check samples a few hundred points (a 30 cm box: 35,000).
constexpr double kCubeHalfM = 0.01;
geometry::TriangleMesh Cube(double x0, double x1) {
  constexpr double kHalf = kCubeHalfM;
  geometry::TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.emplace_back((i & 1) ? x1 : x0, (i & 2) ? kHalf : -kHalf,
                               (i & 4) ? 2 * kHalf : 0.0);
  }
  // Counter-clockwise seen from outside.
  mesh.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                    {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return mesh;
}

// A binary STL: 80 bytes of header, the triangle count, then per triangle a normal (left
// zero: assimp recomputes none and tactex reads none), three corners and two spare bytes.
void WriteBinaryStl(const fs::path& path, const geometry::TriangleMesh& mesh) {
  std::string bytes(80, ' ');
  const auto append = [&bytes](const auto& value) {
    bytes.append(reinterpret_cast<const char*>(&value), sizeof(value));
  };
  append(static_cast<uint32_t>(mesh.triangles.size()));
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) append(0.0f);
    for (int corner = 0; corner < 3; ++corner) {
      for (int k = 0; k < 3; ++k) append(static_cast<float>(mesh.vertices[t[corner]][k]));
    }
    append(static_cast<uint16_t>(0));
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
  TACTEX_CHECK(out.good());
}

// A scratch folder of this process (in memory when /dev/shm exists), removed at exit:
// yaml/box/ for FuzzObjectYaml, load/box/ with the small meshes for FuzzObjectLoad.
class Scratch {
 public:
  Scratch() {
    std::error_code error;
    const fs::path base =
        fs::is_directory("/dev/shm", error) ? fs::path("/dev/shm") : fs::temp_directory_path();
    root_ = base / ("tactex-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(yaml_folder());
    fs::create_directories(load_folder());
    WriteBinaryStl(load_folder() / "mesh.stl", Cube(-kCubeHalfM, kCubeHalfM));
    WriteBinaryStl(load_folder() / "convex_parts.stl", Cube(-kCubeHalfM, kCubeHalfM));
    WriteBinaryStl(load_folder() / "half_parts.stl", Cube(-kCubeHalfM, 0.0));
  }
  ~Scratch() {
    std::error_code ignored;
    fs::remove_all(root_, ignored);
  }
  const fs::path& root() const { return root_; }
  fs::path yaml_folder() const { return root_ / "yaml" / "box"; }
  fs::path load_folder() const { return root_ / "load" / "box"; }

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

// What every object that loads must satisfy, whichever steps read it.
void CheckObjectFields(const model::ObjectModel& object) {
  TACTEX_CHECK(object.name == "box");
  TACTEX_CHECK(!object.wrts.empty());
  TACTEX_CHECK(object.goal().kind == model::WrtKind::kGoal);
  TACTEX_CHECK(object.mass_kg > 0 && std::isfinite(object.mass_kg));
  TACTEX_CHECK(object.friction >= model::kMinFriction && object.friction <= model::kMaxFriction);
  TACTEX_CHECK(object.table_friction >= model::kMinFriction &&
               object.table_friction <= model::kMaxFriction);
  TACTEX_CHECK(object.goal_region.x_m > 0 && object.goal_region.y_m > 0 &&
               object.goal_region.theta_rad > 0);
  for (const model::Wrt& wrt : object.wrts) {
    TACTEX_CHECK(!wrt.waypoints.empty());
    for (const Eigen::Isometry3d& waypoint : wrt.waypoints) {
      TACTEX_CHECK(waypoint.matrix().allFinite());
    }
  }
}

}  // namespace

void FuzzObjectYaml(std::span<const uint8_t> data) {
  const fs::path folder = TheScratch().yaml_folder();
  WriteFile(folder / "object.yaml", data);
  try {
    const model::ObjectModel object = model::ReadObjectFields(folder);
    CheckObjectFields(object);
    TACTEX_CHECK(object.mesh.vertices.empty() && object.convex_parts.empty());
  } catch (const Error&) {
    // Bad input, reported as such.
  }
}

void FuzzObjectLoad(std::span<const uint8_t> data) {
  const fs::path folder = TheScratch().load_folder();
  WriteFile(folder / "object.yaml", data);
  try {
    const model::ObjectModel object = model::LoadObject(folder);
    CheckObjectFields(object);
    TACTEX_CHECK(object.center_of_mass.allFinite());
    CheckMesh(object.mesh);
    TACTEX_CHECK(object.mesh.min_corner().z() >= -0.001);
    const double density = object.mass_kg / std::abs(object.mesh.Volume());
    TACTEX_CHECK(density >= model::kMinDensityKgpm3 && density <= model::kMaxDensityKgpm3);
    for (const geometry::TriangleMesh& part : object.convex_parts) CheckMesh(part);
  } catch (const Error&) {
  }
}

void FuzzMesh(std::span<const uint8_t> data, std::string_view extension) {
  const fs::path file = TheScratch().root() / ("mesh" + std::string(extension));
  WriteFile(file, data);
  // One read; then the checks of LoadMesh (the groups merged) and of LoadMeshParts.
  std::vector<geometry::TriangleMesh> parts;
  try {
    parts = geometry::ReadMeshFile(file);
  } catch (const Error&) {
    return;
  }
  try {
    const geometry::TriangleMesh merged = geometry::MergeParts(parts);
    geometry::ValidateMesh(merged, file.string());
    CheckMesh(merged);
  } catch (const Error&) {
  }
  try {
    geometry::ValidateMeshParts(parts, file.string());
    for (const geometry::TriangleMesh& part : parts) CheckMesh(part);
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

namespace {

// The run that FuzzResultsFile resumes and FuzzResultsReport reports: `tactex experiment
// --suite fig4 --objects can --strategies open-loop --trials 2`. Its manifest leaves out the
// trial config (null, as manifests of older versions have it): 4.7 KB of JSON that every
// check parses again, and not what these targets fuzz.
struct ResultsRun {
  experiment::Suite suite = experiment::MakeSuite(
      {.name = "fig4", .objects = {"can"}, .strategies = {"open-loop"}, .trials = 2}, {"can"});
  experiment::Manifest manifest = WithoutConfig(experiment::Manifest::For(suite, {}));
  std::string manifest_text = manifest.ToJson().dump(2);

  static experiment::Manifest WithoutConfig(experiment::Manifest manifest) {
    manifest.config = nullptr;
    return manifest;
  }
};

const ResultsRun& TheResultsRun() {
  static const ResultsRun run;
  return run;
}

// A results folder of the run with `data` as its results.jsonl; returns the folder. The
// manifest is written once: nothing the targets call writes to it.
fs::path WriteResultsFolder(std::span<const uint8_t> data) {
  static const fs::path dir = [] {
    const ResultsRun& run = TheResultsRun();
    const fs::path folder = TheScratch().root() / "results";
    fs::create_directories(folder);
    WriteFile(folder / experiment::ResultsFolder::kManifestFile,
              {reinterpret_cast<const uint8_t*>(run.manifest_text.data()),
               run.manifest_text.size()});
    return folder;
  }();
  WriteFile(dir / experiment::ResultsFolder::kResultsFile, data);
  return dir;
}

}  // namespace

void FuzzResultsFile(std::span<const uint8_t> data) {
  const ResultsRun& run = TheResultsRun();
  const fs::path dir = WriteResultsFolder(data);
  const fs::path results = dir / experiment::ResultsFolder::kResultsFile;

  // The folder and its manifest, which no input changes, are checked once (comparing the
  // manifests was a third of the time per input); each input is then read as Check reads it.
  static const bool folder_checked = [&] {
    experiment::ResultsFolder::Check(dir, run.manifest, /*resume=*/true);
    return true;
  }();
  TACTEX_CHECK(folder_checked);
  const std::unique_ptr<experiment::ResultsFolder> folder =
      experiment::ResultsFolder::OpenChecked(dir, run.manifest,
                                             experiment::ReadResults(results, /*outcomes_only=*/true));
  const experiment::ResultsContents& before = folder->existing();
  for (const nlohmann::json& line : before.lines) {
    TACTEX_CHECK(line.at("trial").at("id").is_string());
  }
  try {
    const experiment::ResumePoint point =
        experiment::FindResumePoint(run.suite.trials, before.lines);
    TACTEX_CHECK(point.done_ids.size() == point.lines.size());
    TACTEX_CHECK(point.done_ids.size() <= run.suite.trials.size());
    TACTEX_CHECK(point.successes >= 0 && point.successes <= point.episodes);
  } catch (const Error&) {
    // A line of one of the suite's trials without a readable outcome.
  }

  // An append after whatever the file holds: every earlier byte stays, and the new line
  // follows on a line of its own (after a torn last line too), whole. Compared as bytes
  // rather than read back with ReadResults, which would parse the whole file a second time.
  const nlohmann::json appended = {{"suite", "fig4"}, {"trial", {{"id", "fuzz/appended"}}}};
  folder->Append(appended);
  std::ifstream in(results, std::ios::binary);
  const std::string after((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string_view before_bytes(reinterpret_cast<const char*>(data.data()), data.size());
  TACTEX_CHECK(std::string_view(after).substr(0, data.size()) == before_bytes);
  std::string_view line = std::string_view(after).substr(data.size());
  if (!before_bytes.empty() && before_bytes.back() != '\n') {
    TACTEX_CHECK(!line.empty() && line.front() == '\n');
    line.remove_prefix(1);
  }
  TACTEX_CHECK(!line.empty() && line.find('\n') == line.size() - 1);
  TACTEX_CHECK(nlohmann::json::parse(line) == appended);
}

void FuzzResultsReport(std::span<const uint8_t> data) {
  const fs::path folders[] = {WriteResultsFolder(data)};
  try {
    const experiment::report::ResultSet set = experiment::report::ReadResultFolders(folders);
    for (const experiment::report::TrialRecord& record : set.records) {
      TACTEX_CHECK(!record.id.empty());
    }
  } catch (const Error&) {
    // A bad line, named with its file and line number.
  }
}

void RunTarget(std::string_view target, std::span<const uint8_t> data) {
  if (target == "object_yaml") return FuzzObjectYaml(data);
  if (target == "object_load") return FuzzObjectLoad(data);
  if (target == "mesh_obj") return FuzzMesh(data, ".obj");
  if (target == "mesh_stl") return FuzzMesh(data, ".stl");
  if (target == "mesh_ply") return FuzzMesh(data, ".ply");
  if (target == "cli_options") return FuzzCliOptions(data);
  if (target == "results_file") return FuzzResultsFile(data);
  if (target == "results_report") return FuzzResultsReport(data);
  TACTEX_THROW("unknown fuzz target '" << target << "'");
}

}  // namespace tactex::fuzz
