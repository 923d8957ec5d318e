#pragma once

#include <Eigen/Geometry>
#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tactex/belief/belief.h"
#include "tactex/belief/pose_grid.h"
#include "tactex/estimation/observation.h"
#include "tactex/geometry/mesh.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"
#include "tactex/planning/risk.h"

namespace tactex::experiment {

/// What an episode records beyond its summary: nothing more (kSummary, what experiments
/// write), or also what `tactex view` draws (kView: EpisodeResult::view).
enum class EpisodeRecord { kSummary, kView };

/// The most triangles of the object mesh a view embeds; a larger mesh is replaced by its
/// convex parts, or decimated (ViewMesh).
inline constexpr int kMaxViewTriangles = 20000;
/// The most points of one motion's swept path a view keeps (evenly subsampled, both ends kept).
inline constexpr int kMaxViewPathPoints = 48;

/// A belief as the viewer draws it: its grid (belief::PoseGrid's centre, counts and cell
/// widths: metres, metres, radians), the pose the goal WRT is aimed at (planning::Aim under
/// the episode's rule), the risk there and the entropy (as the episode's steps measure them),
/// and its marginals.
struct BeliefView {
  geometry::TablePose centre;
  std::array<int, belief::kNumAxes> counts{};
  std::array<double, belief::kNumAxes> cells{};
  geometry::TablePose aim;
  double risk = 0.0;       ///< planning::RiskAt the aim.
  double entropy = 0.0;    ///< Nats.
  std::vector<double> xy;  ///< The x–y marginal: n_x · n_y masses, x fastest (summed over θ).
  std::vector<double> theta;  ///< The θ marginal: n_θ masses.
};

/// One motion of an action as the viewer draws it, in the world frame.
struct MotionView {
  estimation::Motion motion = estimation::Motion::kArm;
  /// link_in_world at the motion's stop (model::HandModel::LinkPoses, links() order).
  std::vector<Eigen::Isometry3d> stop_links;
  /// The swept path, metres: the palm's origin for the arm, the fingertip site for a finger,
  /// at most kMaxViewPathPoints of its configurations.
  std::vector<Eigen::Vector3d> path;
  std::vector<estimation::ContactReading> contacts;
  bool felt = false;  ///< estimation::MotionObservation::felt.
};

/// One action of an episode as the viewer draws it, parallel to EpisodeStep.
struct StepView {
  std::vector<MotionView> motions;  ///< The four motions; none when the action was infeasible.
  BeliefView belief;                ///< After the action (EpisodeStep::map's belief).
};

/// Everything `tactex view` draws of an episode beyond its summary: the scene (the object's
/// mesh in its own frame, the hand's geoms, links and sensors), the prior, and each step.
struct EpisodeView {
  geometry::TriangleMesh object_mesh;  ///< Object frame; at most kMaxViewTriangles triangles.
  std::string object_mesh_source;      ///< "mesh", "convex parts" or "decimated mesh".
  nlohmann::json object;               ///< io::ToJson(object): goal WRT, tolerances, WRTs.
  std::vector<std::string> link_names;
  std::vector<model::HandGeom> hand_geoms;
  std::vector<model::SensorInfo> sensors;
  BeliefView prior;
  std::vector<StepView> steps;
};

/// The scene of a view (mesh, object, hand) and its prior, with no steps yet.
EpisodeView StartView(const model::ObjectModel& object, const model::HandModel& hand,
                      const belief::Belief& prior, planning::AimRule aim);

/// The viewer's copy of a belief: its grid, aim (planning::Aim under `rule`), risk, entropy
/// and marginals.
BeliefView ViewOf(const model::ObjectModel& object, const belief::Belief& belief,
                  planning::AimRule rule);

/// The viewer's copy of an action's observation: each motion's stop, swept path and contacts
/// (none when the action was infeasible).
std::vector<MotionView> ViewOf(const model::HandModel& hand,
                               const estimation::Observation& observation);

/// The mesh a view embeds: the object's mesh when it has at most `max_triangles` triangles,
/// else its convex parts merged when they have, else the mesh decimated by vertex clustering
/// on a grid coarse enough (`source` says which).
geometry::TriangleMesh ViewMesh(const model::ObjectModel& object, int max_triangles,
                                std::string* source);

/// The episode JSON's "view" (docs/viewer.md): {"object", "object_mesh": {"source",
/// "vertices": [x, y, z, ...], "triangles": [i, j, k, ...]}, "hand": {"links", "geoms",
/// "sensors"}, "prior": belief, "steps": [{"motions": [{"motion", "stop_links": [[x, y, z, qw,
/// qx, qy, qz], ...], "path": [[x, y, z], ...], "contacts": [{"sensor", "location", "normal",
/// "normal_measured"}], "felt"}], "belief"}]}, a belief being {"grid": {"centre", "counts",
/// "cells"}, "aim", "risk", "entropy", "xy", "theta"}. Lengths are rounded to 10 µm, quaternions to
/// 1e-5 and masses to 4 significant digits (below 1e-9 to 0), to keep the file small.
nlohmann::json ToJson(const EpisodeView& view);

}  // namespace tactex::experiment
