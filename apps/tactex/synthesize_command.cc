// `tactex synthesize`: an object folder from a mesh alone (docs/objects.md, "Synthesizing an
// object"). It parses nothing itself (main.cc does); it validates, runs and prints.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <system_error>

#include "commands.h"
#include "paths.h"
#include "tactex/common/error.h"
#include "tactex/common/execution_context.h"
#include "tactex/experiment/episode.h"
#include "tactex/experiment/goal_calibration.h"
#include "tactex/experiment/object_check.h"
#include "tactex/experiment/object_synthesis.h"
#include "tactex/experiment/runner.h"
#include "tactex/experiment/suite.h"
#include "tactex/geometry/convex_decomposition.h"
#include "tactex/geometry/mesh.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/object_model.h"

namespace tactex::cli {
namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

// A scan's few defects are tolerated (the YCB mug has 9 open edges of 24,576); more is a
// mesh with a hole, whose volume, mass and inside are all wrong.
constexpr double kMostOpenEdgeShare = 0.001;
// The friction range LoadObject accepts (docs/objects.md, "Physics that is refused").
constexpr double kLowestFriction = 0.01;
constexpr double kHighestFriction = 2.0;
// The region object.yaml holds while the goal is screened and calibrated, since both load the
// object from the folder: the high prior's belief cell (9.68 mm, 9.68 mm, 7.2°). Calibration
// replaces it; when calibration finds none, object.yaml is set aside (CalibrateRegion), so
// that no folder loads with this region.
constexpr model::GoalRegion kInterimRegion{0.00968, 0.00968, 0.12566370614359174};

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The folder's own name, also for "objects/mine/".
std::string FolderName(const fs::path& folder) {
  fs::path normal = folder.lexically_normal();
  if (normal.filename().empty()) normal = normal.parent_path();
  return normal.filename().string();
}

void CheckOptions(const SynthesizeOptions& options) {
  if (!(options.mass_kg > 0.0 && std::isfinite(options.mass_kg))) {
    TACTEX_THROW("--mass must be > 0 kg, got " << options.mass_kg);
  }
  if (!(options.friction >= kLowestFriction && options.friction <= kHighestFriction)) {
    TACTEX_THROW(
        "--friction must be in [0.01, 2], the sliding friction coefficients of real "
        "materials, got "
        << options.friction);
  }
  if (options.jobs < 1) TACTEX_THROW("--jobs must be >= 1, got " << options.jobs);
  if (options.push_aims < 0) TACTEX_THROW("--push-aims must be >= 0, got " << options.push_aims);
  if (options.screen_trials < 1) {
    TACTEX_THROW("--screen-trials must be >= 1, got " << options.screen_trials);
  }
  if (!fs::exists(options.mesh))
    TACTEX_THROW("--mesh: file '" << options.mesh.string() << "' not found");
  if (options.convex_parts && !fs::exists(*options.convex_parts)) {
    TACTEX_THROW("--convex-parts: file '" << options.convex_parts->string() << "' not found");
  }
  if (fs::exists(options.out) && !(fs::is_directory(options.out) && fs::is_empty(options.out))) {
    TACTEX_THROW("--out " << options.out.string() << " already exists and is not an empty folder");
  }
  const std::string name = FolderName(options.out);
  if (name.empty() || name == "." || name == ".." || name.front() == '.') {
    TACTEX_THROW("--out " << options.out.string()
                          << " must end in a folder name, which becomes the object's name");
  }
}

void CheckClosed(const geometry::TriangleMesh& mesh, const fs::path& file) {
  const int open = geometry::CountOpenEdges(mesh);
  const double edges = 1.5 * static_cast<double>(mesh.triangles.size());
  if (open > kMostOpenEdgeShare * edges) {
    TACTEX_THROW(file.string() << ": the mesh is not closed: " << open << " of about "
                               << static_cast<long>(edges)
                               << " edges are not shared by exactly two triangles (at most 0.1% "
                                  "are tolerated, a scan's few defects); close its holes first, "
                                  "since its volume, mass and inside would be wrong");
  }
}

// The file's extension, lower case (".obj", ".stl", ".ply").
std::string Extension(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}

struct Score {
  std::string wrt;
  int trials = 0;
  int lifted = 0;
  int infeasible = 0;
  int reached() const { return trials - infeasible; }
  double rate() const { return reached() > 0 ? static_cast<double>(lifted) / reached() : 0.0; }
};

// Each candidate as an object of its own in `scratch` (the goal WRT is the one thing that
// differs), screened by its lift rate in MuJoCo; the scores in the candidates' order.
std::vector<Score> ScreenCandidates(const experiment::SynthesizedObject& base,
                                    const std::vector<model::Wrt>& candidates, const fs::path& out,
                                    const fs::path& scratch, const SynthesizeOptions& options) {
  std::vector<std::string> names;
  for (const model::Wrt& wrt : candidates) {
    experiment::SynthesizedObject candidate = base;
    candidate.name = base.name + "-" + wrt.name;
    candidate.mesh_file = fs::absolute(out / base.mesh_file).string();
    candidate.convex_parts_file = fs::absolute(out / base.convex_parts_file).string();
    candidate.wrts = {wrt};
    fs::create_directories(scratch / candidate.name);
    WriteAtomically(scratch / candidate.name / "object.yaml", experiment::ObjectYaml(candidate));
    names.push_back(candidate.name);
  }
  const model::ObjectLibrary library({scratch});
  experiment::Suite suite{
      .name = std::string(experiment::kCalibrateSuite), .seed = options.seed, .objects = names};
  ExecutionContext context;
  const experiment::ExperimentRunner runner(suite, library, LoadHand(), CacheDir(), context);
  experiment::GraspScreenOptions screen{.trials = options.screen_trials, .seed = options.seed};
  std::vector<experiment::Trial> trials;
  for (const std::string& name : names) {
    const std::vector<experiment::Trial> more = experiment::GraspScreenTrials(name, screen);
    trials.insert(trials.end(), more.begin(), more.end());
  }
  std::map<std::string, Score> by_object;
  experiment::RunOptions run;
  run.jobs = options.jobs;
  run.on_result = [&](const nlohmann::json& line) {
    Score& score = by_object[line.at("object").get<std::string>()];
    ++score.trials;
    score.infeasible += line.value("feasible", true) ? 0 : 1;
    score.lifted += line.at("lifted").get<bool>() ? 1 : 0;
  };
  run.on_progress = [](const experiment::Progress& p) {
    if (p.done == p.total || p.done % 20 == 0) {
      std::fprintf(stderr, "tactex: synthesize: screened %d of %d grasps\n", p.done, p.total);
    }
  };
  runner.Run(trials, run);
  std::vector<Score> scores;
  for (size_t i = 0; i < candidates.size(); ++i) {
    Score score = by_object[names[i]];
    score.wrt = candidates[i].name;
    scores.push_back(score);
  }
  return scores;
}

// Steps 1 and 2: the mesh copied and placed, its convex parts copied or computed. Returns the
// seconds HACD took (0 for given parts).
double WriteMeshAndParts(const SynthesizeOptions& options, const geometry::TriangleMesh& mesh,
                         const fs::path& out, experiment::SynthesizedObject* object) {
  fs::create_directories(out);
  fs::copy_file(options.mesh, out / object->mesh_file);
  if (options.convex_parts) {
    object->convex_parts_file = "convex_parts" + Extension(*options.convex_parts);
    fs::copy_file(*options.convex_parts, out / object->convex_parts_file);
    return 0.0;
  }
  const geometry::ConvexDecomposition parts =
      geometry::DecomposeConvex(mesh, geometry::ConvexDecompositionOptions{});
  object->convex_parts_file = "convex_parts.obj";
  geometry::WriteObj(parts.parts, out / object->convex_parts_file);
  std::printf("convex parts: %zu (HACD, concavity %.3g mm, %d attempt%s, %.1f s)\n",
              parts.parts.size(), 1000 * parts.concavity_m, parts.attempts,
              parts.attempts == 1 ? "" : "s", parts.seconds);
  return parts.seconds;
}

// Step 3: the candidate that lifts most often at prior-sized errors becomes the goal.
void ChooseGoal(const SynthesizeOptions& options, const geometry::TriangleMesh& placed,
                const fs::path& out, experiment::SynthesizedObject* object) {
  const std::vector<model::Wrt> candidates = experiment::SampleGoalGrasps(placed);
  if (candidates.empty()) {
    const Eigen::Vector3d size = placed.max_corner() - placed.min_corner();
    TACTEX_THROW(options.mesh.string()
                 << ": no goal grasp fits: the object is wider than the open hand from above "
                    "and from the side ("
                 << std::lround(1000 * size.x()) << " x " << std::lround(1000 * size.y())
                 << " mm)");
  }
  const fs::path scratch = out / ".candidates";
  const std::vector<Score> scores = ScreenCandidates(*object, candidates, out, scratch, options);
  fs::remove_all(scratch);
  const experiment::GraspScreenOptions screen;
  std::printf("goal candidates, %d grasps each, errors within ±%.0f mm, ±%.0f mm, ±%.0f deg:\n",
              options.screen_trials, 1000 * screen.error.x_m, 1000 * screen.error.y_m,
              geometry::RadToDeg(screen.error.theta_rad));
  size_t best = 0;
  for (size_t i = 0; i < scores.size(); ++i) {
    std::printf("  %-12s %2d of %2d in reach lifted (%.0f%%)\n", scores[i].wrt.c_str(),
                scores[i].lifted, scores[i].reached(), 100 * scores[i].rate());
    if (scores[i].rate() > scores[best].rate()) best = i;
  }
  if (scores[best].lifted == 0) {
    TACTEX_THROW("synthesize: none of the " << scores.size()
                                            << " goal candidates lifted the object; see the "
                                               "table above (is the mass right?)");
  }
  object->wrts = {candidates[best]};
  std::printf("goal: %s\n", candidates[best].name.c_str());
  WriteAtomically(out / "object.yaml", experiment::ObjectYaml(*object));
}

// Step 4: the goal's region, measured as `tactex calibrate` measures one.
void CalibrateRegion(const SynthesizeOptions& options,
                     const experiment::GoalCalibrationOptions& calibration, const fs::path& out,
                     experiment::SynthesizedObject* object) {
  const model::ObjectLibrary library({fs::absolute(out).lexically_normal().parent_path()});
  experiment::Suite suite{.name = std::string(experiment::kCalibrateSuite),
                          .seed = options.seed,
                          .objects = {object->name},
                          .trials_per_group = options.calibration_trials};
  ExecutionContext context;
  const experiment::ExperimentRunner runner(suite, library, LoadHand(), CacheDir(), context);
  experiment::GoalCalibrationRun run;
  run.run.jobs = options.jobs;
  run.on_phase = [](std::string_view phase) {
    std::fprintf(stderr, "tactex: synthesize: calibrate, %.*s\n", static_cast<int>(phase.size()),
                 phase.data());
  };
  const experiment::GoalCalibration result =
      experiment::CalibrateGoal(runner, object->name, calibration, run);
  if (!result.region) {
    // The folder must not load with the interim region as if it were measured.
    const fs::path uncalibrated = out / "object.yaml.uncalibrated";
    fs::rename(out / "object.yaml", uncalibrated);
    TACTEX_THROW("synthesize: the goal "
                 << object->wrts.front().name
                 << " lifted in screening but no goal region held in "
                    "calibration; its object.yaml, without a measured "
                    "region, is now "
                 << uncalibrated.string() << " (rename it back and run tactex calibrate --object "
                 << object->name << " --path " << out.parent_path().string() << " for the table)");
  }
  const experiment::BoxCheck& held = result.checks.back();
  object->tolerance = *result.region;
  char comment[256];
  std::snprintf(comment, sizeof(comment),
                "tactex synthesize --seed %llu: %d of %d lifted inside, %.0f%% lower bound %.1f%%",
                static_cast<unsigned long long>(options.seed), held.lifted, held.reached(),
                100 * calibration.confidence, 100 * held.lower_bound);
  object->tolerance_comment = comment;
  WriteAtomically(out / "object.yaml", experiment::ObjectYaml(*object));
  std::printf("goal region: %s (%s; %zu box check%s)\n",
              experiment::ToleranceYaml(object->tolerance, object->symmetric).c_str(), comment,
              result.checks.size(), result.checks.size() == 1 ? "" : "s");
}

// Step 5: information WRTs for the axes the goal cannot tell (condition (1), `tactex
// diagnose`), each checked for pushes.
void AddInfoWrts(const SynthesizeOptions& options, const geometry::TriangleMesh& placed,
                 const fs::path& out, experiment::SynthesizedObject* object) {
  const model::ObjectModel goal_only = model::LoadObject(out);
  const model::HandModel hand = LoadHand();
  const geometry::SignedDistanceField sdf = experiment::LoadObjectSdf(goal_only, CacheDir());
  const experiment::InfoChoice choice =
      experiment::ChooseInfoWrts(goal_only, hand, sdf, experiment::SampleInfoWrts(placed),
                                 {.push_aims = options.push_aims, .seed = options.seed});
  std::printf("information WRTs: the goal alone %s (%d pose pairs it cannot tell apart)\n",
              choice.goal_sufficient ? "suffices" : "does not suffice", choice.goal_failures);
  for (const experiment::InfoCandidate& c : choice.candidates) {
    std::printf("  %-12s repairs %4d; %s\n", c.wrt.c_str(), c.repairs, c.why.c_str());
  }
  if (!choice.goal_sufficient) {
    std::printf("  with the %zu chosen: %s (%d pairs left)\n", choice.chosen.size(),
                choice.set_sufficient ? "sufficient" : "still not sufficient", choice.set_failures);
  }
  object->wrts.insert(object->wrts.end(), choice.chosen.begin(), choice.chosen.end());
  WriteAtomically(out / "object.yaml", experiment::ObjectYaml(*object));
}

// Step 6: what `tactex objects --check` says of the folder.
void PrintCheck(const fs::path& out) {
  const model::ObjectModel loaded = model::LoadObject(out);
  const std::vector<experiment::ObjectWarning> warnings =
      experiment::CheckObject(loaded, LoadHand(), experiment::ObjectCheckOptions{});
  std::printf("tactex objects --check: %s\n", warnings.empty()
                                                  ? "no warnings"
                                                  : (std::to_string(warnings.size()) + " warning" +
                                                     (warnings.size() == 1 ? "" : "s"))
                                                        .c_str());
  for (const experiment::ObjectWarning& w : warnings) {
    std::printf("  %-9s %s%s%s\n", std::string(experiment::ObjectWarningKindName(w.kind)).c_str(),
                w.wrt.c_str(), w.wrt.empty() ? "" : ": ", w.message.c_str());
  }
}

}  // namespace

int RunSynthesize(const SynthesizeOptions& options) {
  const auto start = Clock::now();
  // Everything a user can get wrong is refused before the folder is created.
  CheckOptions(options);
  const experiment::GoalCalibrationOptions calibration =
      CalibrationFromFlags(options.calibration_trials, options.box_trials, options.seed,
                           options.levels_mm, options.levels_deg);
  const geometry::TriangleMesh mesh = geometry::LoadMesh(options.mesh);
  CheckClosed(mesh, options.mesh);
  const fs::path out = options.out;

  experiment::SynthesizedObject object;
  object.name = FolderName(out);
  object.mass_kg = options.mass_kg;
  object.friction = options.friction;
  object.symmetric = options.symmetric;
  object.placement = experiment::PlaceOnTable(mesh);
  object.mesh_file = "mesh" + Extension(options.mesh);
  object.tolerance = kInterimRegion;
  const geometry::TriangleMesh placed = experiment::ApplyPlacement(mesh, object.placement);
  const Eigen::Vector3d size = placed.max_corner() - placed.min_corner();
  char description[512];
  std::snprintf(description, sizeof(description),
                "Synthesized by tactex synthesize from %s: %.0f x %.0f x %.0f mm (x, y, z, after "
                "the placement below), %.3g kg, hand friction %.3g.",
                options.mesh.filename().string().c_str(), 1000 * size.x(), 1000 * size.y(),
                1000 * size.z(), options.mass_kg, options.friction);
  object.description = description;

  const double decomposition_s = WriteMeshAndParts(options, mesh, out, &object);
  auto step = Clock::now();
  ChooseGoal(options, placed, out, &object);
  const double screen_s = SecondsSince(step);
  step = Clock::now();
  CalibrateRegion(options, calibration, out, &object);
  const double calibrate_s = SecondsSince(step);
  step = Clock::now();
  if (options.push_aims > 0) AddInfoWrts(options, placed, out, &object);
  const double info_s = SecondsSince(step);
  PrintCheck(out);
  std::printf(
      "wrote %s in %.0f s (convex parts %.1f s, screening %.0f s, calibration %.0f s, "
      "information WRTs %.0f s)\n",
      out.string().c_str(), SecondsSince(start), decomposition_s, screen_s, calibrate_s, info_s);
  return 0;
}

}  // namespace tactex::cli
