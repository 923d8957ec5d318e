#include "tactex/experiment/object_check.h"

#include <cstdio>
#include <numbers>
#include <random>
#include <sstream>

#include "tactex/belief/pose_grid.h"
#include "tactex/common/error.h"
#include "tactex/experiment/push_survey.h"
#include "tactex/geometry/signed_distance_field.h"
#include "tactex/model/motion_plan.h"

namespace tactex::experiment {
namespace {

// docs/objects.md, "Writing waypoints": the approach pose keeps the whole hand well clear.
constexpr double kPalmClearanceM = 0.10;
constexpr double kFingertipClearanceM = 0.05;
// The straight fingers' tips lie 0.159 m ahead of the palm face (data/hands/bh280.xml).
constexpr double kFingertipReachM = 0.159;
// The palm is a disc of radius 0.0445: its centre this high keeps a side approach off the
// table; the fingertips must not reach below this either.
constexpr double kPalmAboveTableM = 0.05;
constexpr double kFingertipsAboveTableM = 0.01;
// The goal WRT must be in reach at this share of the prior's poses, and a WRT may push the
// object in at most this share of its aims (issue 13's bound).
constexpr double kGoalReachShare = 0.95;
constexpr double kPushShare = 0.05;
// The footprint is the mesh within this height of the table; its centre should be within
// kFootprintOffsetM of the origin (docs/objects.md, "Frames and units").
constexpr double kFootprintHeightM = 0.01;
constexpr double kFootprintOffsetM = 0.005;

std::string Millimetres(double m) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3g mm", 1000.0 * m);
  return buffer;
}

Eigen::Vector3d Fingertips(const Eigen::Isometry3d& palm) {
  return palm.translation() + kFingertipReachM * palm.linear().col(2);
}

void CheckClearanceAndTable(const model::ObjectModel& object,
                            std::vector<ObjectWarning>* warnings) {
  std::vector<Eigen::Vector3d> points;
  for (const model::Wrt& wrt : object.wrts) {
    const Eigen::Isometry3d& first = wrt.waypoints.front();
    points.push_back(first.translation());
    points.push_back(Fingertips(first));
  }
  const std::vector<double> distances = geometry::DistancesToMesh(object.mesh, points);
  for (size_t i = 0; i < object.wrts.size(); ++i) {
    const model::Wrt& wrt = object.wrts[i];
    const double palm = distances[2 * i];
    const double tips = distances[2 * i + 1];
    if (palm < kPalmClearanceM || tips < kFingertipClearanceM) {
      warnings->push_back(
          {ObjectWarningKind::kClearance, wrt.name,
           "its first waypoint puts the palm " + Millimetres(palm) + " and the fingertips " +
               Millimetres(tips) + " from the object, under the " +
               Millimetres(kPalmClearanceM) + " and " + Millimetres(kFingertipClearanceM) +
               " an approach pose needs at prior-sized errors: move it back along the approach"});
    }
    for (size_t k = 0; k < wrt.waypoints.size(); ++k) {
      const Eigen::Isometry3d& pose = wrt.waypoints[k];
      const double palm_z = pose.translation().z();
      const double tips_z = Fingertips(pose).z();
      if (palm_z < kPalmAboveTableM || tips_z < kFingertipsAboveTableM) {
        warnings->push_back({ObjectWarningKind::kTable, wrt.name,
                             "waypoint " + std::to_string(k + 1) + " puts the palm centre " +
                                 Millimetres(palm_z) + " and the fingertips " +
                                 Millimetres(tips_z) + " above the table, under " +
                                 Millimetres(kPalmAboveTableM) + " and " +
                                 Millimetres(kFingertipsAboveTableM)});
      }
    }
  }
}

void CheckReach(const model::ObjectModel& object, const ObjectCheckOptions& options,
                std::vector<ObjectWarning>* warnings) {
  const EpisodeConfig& config = options.episode;
  const model::Workspace& workspace = config.workspace();
  for (const model::Wrt& wrt : object.wrts) {
    // A re-orientation serves an object turned round, so it is checked turned round.
    geometry::TablePose at = config.prior_mean;
    const bool turned = wrt.kind == model::WrtKind::kReorient;
    if (turned) at.theta_rad = geometry::WrapAngle(at.theta_rad + std::numbers::pi);
    if (const auto reason = model::InfeasibleReason(wrt, at, wrt.Instantiate(at), workspace)) {
      warnings->push_back({ObjectWarningKind::kReach, wrt.name,
                           std::string("out of the arm's reach at the prior's mean") +
                               (turned ? " turned by 180 deg" : "") + ": " + *reason});
    }
  }
  // The goal aimed at poses drawn from the prior, as an episode's final grasp may be.
  const model::Wrt& goal = object.goal();
  std::mt19937_64 rng(DeriveSeed(options.seed, 11));
  int reached = 0;
  for (int draw = 0; draw < options.reach_draws; ++draw) {
    const geometry::TablePose at = DrawTruePose(config, rng);
    if (!model::InfeasibleReason(goal, at, goal.Instantiate(at), workspace)) ++reached;
  }
  const double share = static_cast<double>(reached) / options.reach_draws;
  bool reorients = false;
  for (const model::Wrt& wrt : object.wrts) reorients |= wrt.kind == model::WrtKind::kReorient;
  // With a re-orientation the planner turns the object round into the goal's reach.
  if (share < kGoalReachShare && !reorients) {
    char buffer[160];
    std::snprintf(buffer, sizeof(buffer),
                  "the goal is in the arm's reach at %d of %d poses drawn from the prior "
                  "(%.0f%%, under %.0f%%): add a re-orientation or a goal from another side",
                  reached, options.reach_draws, 100.0 * share, 100.0 * kGoalReachShare);
    warnings->push_back({ObjectWarningKind::kReach, goal.name, buffer});
  }
}

void CheckCells(const model::ObjectModel& object, const ObjectCheckOptions& options,
                std::vector<ObjectWarning>* warnings) {
  const EpisodeConfig& config = options.episode;
  const Uncertainty& u = config.uncertainty;
  const belief::PoseGrid grid = belief::PoseGrid::ForPrior(
      config.prior_mean, u.sigma_x_m, u.sigma_y_m, u.sigma_theta_rad, config.belief);
  const model::GoalRegion& goal = object.goal_region;
  const auto warn = [&](const char* axis, double tolerance, double cell, bool angle) {
    if (tolerance >= cell) return;
    char buffer[320];
    const double scale = angle ? geometry::RadToDeg(1.0) : 1000.0;
    const char* unit = angle ? "deg" : "mm";
    std::snprintf(buffer, sizeof(buffer),
                  "goal tolerance %s ±%.3g %s is below the prior's belief cell (%.3g %s): the "
                  "risk falls only once the belief's mass is in one cell along %s "
                  "(--belief adaptive refines it)",
                  axis, scale * tolerance, unit, scale * cell, unit, axis);
    warnings->push_back({ObjectWarningKind::kCell, "", buffer});
  };
  warn("x", goal.x_m, grid.cell_size(belief::Axis::kX), false);
  warn("y", goal.y_m, grid.cell_size(belief::Axis::kY), false);
  if (!object.symmetric) warn("theta", goal.theta_rad, grid.cell_size(belief::Axis::kTheta), true);
}

void CheckPushes(const model::ObjectModel& object, const model::HandModel& hand,
                 const ObjectCheckOptions& options, std::vector<ObjectWarning>* warnings) {
  PushSurveyConfig survey;
  survey.episode = options.episode;
  survey.aims = options.push_aims;
  survey.seed = options.seed;
  for (const model::Wrt& wrt : object.wrts) {
    // A re-orientation moves the object on purpose.
    if (wrt.kind == model::WrtKind::kReorient) continue;
    const PushSummary summary = Summarize(SurveyPushes(object, hand, nullptr, wrt, survey));
    if (summary.feasible == 0 || summary.pushed <= kPushShare * summary.feasible) continue;
    char buffer[256];
    std::snprintf(buffer, sizeof(buffer),
                  "pushed the object more than 5 mm or 3 deg in %d of %d aims at errors drawn "
                  "from the prior (over %.0f%%); see `tactex pushes --object %s --wrt %s`",
                  summary.pushed, summary.feasible, 100.0 * kPushShare, object.name.c_str(),
                  wrt.name.c_str());
    warnings->push_back({ObjectWarningKind::kPushes, wrt.name, buffer});
  }
}

void CheckFootprint(const model::ObjectModel& object, std::vector<ObjectWarning>* warnings) {
  const std::vector<Eigen::Vector3d>& vertices = object.mesh.vertices;
  if (vertices.empty()) return;
  double bottom = vertices.front().z();
  for (const Eigen::Vector3d& v : vertices) bottom = std::min(bottom, v.z());
  Eigen::AlignedBox2d footprint;
  for (const Eigen::Vector3d& v : vertices) {
    if (v.z() <= bottom + kFootprintHeightM) footprint.extend(v.head<2>());
  }
  const Eigen::Vector2d centre = footprint.center();
  if (centre.norm() <= kFootprintOffsetM) return;
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer),
                "the footprint's centre is at (%.1f, %.1f) mm, %s from the origin, from which "
                "pose errors and goal regions are measured: mesh_offset_m: [%.4f, %.4f, 0] "
                "moves it there (then move the waypoints and center_of_mass by as much)",
                1000.0 * centre.x(), 1000.0 * centre.y(), Millimetres(centre.norm()).c_str(),
                0.0 - centre.x(), 0.0 - centre.y());
  warnings->push_back({ObjectWarningKind::kFootprint, "", buffer});
}

}  // namespace

std::string_view ObjectWarningKindName(ObjectWarningKind kind) {
  switch (kind) {
    case ObjectWarningKind::kClearance:
      return "clearance";
    case ObjectWarningKind::kTable:
      return "table";
    case ObjectWarningKind::kReach:
      return "reach";
    case ObjectWarningKind::kCell:
      return "cell";
    case ObjectWarningKind::kPushes:
      return "pushes";
    case ObjectWarningKind::kFootprint:
      return "footprint";
  }
  return "unknown";
}

std::vector<ObjectWarning> CheckObject(const model::ObjectModel& object,
                                       const model::HandModel& hand,
                                       const ObjectCheckOptions& options) {
  if (options.reach_draws < 1) {
    TACTEX_THROW("objects --check: reach draws must be >= 1, got " << options.reach_draws);
  }
  if (options.push_aims < 0) {
    TACTEX_THROW("--pushes must be >= 0, got " << options.push_aims);
  }
  std::vector<ObjectWarning> warnings;
  CheckClearanceAndTable(object, &warnings);
  CheckReach(object, options, &warnings);
  CheckCells(object, options, &warnings);
  CheckFootprint(object, &warnings);
  if (options.push_aims > 0) CheckPushes(object, hand, options, &warnings);
  return warnings;
}

}  // namespace tactex::experiment
