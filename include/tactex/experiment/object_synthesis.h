#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "tactex/experiment/push_survey.h"
#include "tactex/experiment/suite.h"
#include "tactex/geometry/mesh.h"
#include "tactex/geometry/signed_distance_field.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"
#include "tactex/model/wrt.h"

namespace tactex::experiment {

/// How a mesh file is put into the object frame (docs/objects.md, "Frames and units"): turned
/// about z so that its longer horizontal side lies along x, then moved so that it rests on
/// z = 0 with its footprint's centre at the origin. object.yaml's mesh_rotation_deg and
/// mesh_offset_m.
struct MeshPlacement {
  double rotation_z_deg = 0.0;  ///< 0 or 90.
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
};

/// The placement of a mesh given in its file's frame, z up, in metres.
MeshPlacement PlaceOnTable(const geometry::TriangleMesh& mesh);

/// `mesh` turned and moved by `placement`, as LoadObject reads it.
geometry::TriangleMesh ApplyPlacement(const geometry::TriangleMesh& mesh,
                                      const MeshPlacement& placement);

/// The goal grasps `tactex synthesize` tries on a placed mesh (object frame), each a WRT of
/// kind goal named by what it is ("top_y_s12": top-down across y, spread 12°; "side_z55":
/// from −y at z = 55 mm): top-down pinches across y and across x at spreads 0° and 12°, a
/// top-down grasp at spread 90° (fingers 1 and 2 facing across x), and side grasps from −y at
/// 50% and 70% of the height, each only where the open hand fits around the object. Their
/// waypoints follow docs/objects.md, "Writing waypoints": the first with the fingertips 6 cm
/// clear of the mesh's extent, the last with the knuckles 5 mm short of the surface (side) or the
/// palm 9 cm above the top and the fingertips at least 1 cm above the table (top-down).
std::vector<model::Wrt> SampleGoalGrasps(const geometry::TriangleMesh& placed_mesh);

/// The information WRTs `tactex synthesize` tries on a placed mesh (object frame), each of
/// kind info, after the shipped objects' (docs/objects.md, "Writing waypoints"): `poke_top`
/// (finger 3's tip onto the top from above, as the can's), `face_poke` (a row of three
/// fingertips, spread 180°, against the −y face at 60% of the height, as the pitcher's
/// body_poke), `end_touch_px` and `end_touch_nx` (top-down over the +x or −x end at spread
/// 90°, finger 3 swinging into the end face, as the box's end_touch), `end_poke_nx` (a row of
/// fingertips against the −x end), each only where the hand fits.
std::vector<model::Wrt> SampleInfoWrts(const geometry::TriangleMesh& placed_mesh);

/// How ChooseInfoWrts checks a candidate.
struct InfoChoiceOptions {
  /// Aims of the push survey per candidate (the high prior, as `tactex pushes`).
  int push_aims = 20;
  /// A candidate may move the object at most this far (planar) in any feasible aim...
  double max_push_m = 0.005;
  /// ...and must be feasible in at least this share of the aims.
  double min_feasible_share = 0.5;
  int max_wrts = 3;
  uint64_t seed = 1;
};

/// One candidate's record.
struct InfoCandidate {
  std::string wrt;
  int repairs = 0;  ///< Of the goal's failing pose pairs, how many it repairs (diagnose).
  bool surveyed = false;
  PushSummary pushes;
  bool chosen = false;
  std::string why;  ///< Why it was left out, or "chosen: ..." with its survey.
};

struct InfoChoice {
  int goal_failures = 0;  ///< Pose pairs the goal alone cannot tell apart.
  bool goal_sufficient = false;
  bool set_sufficient = false;  ///< With the chosen WRTs.
  int set_failures = 0;
  std::vector<InfoCandidate> candidates;  ///< In the candidates' order.
  std::vector<model::Wrt> chosen;         ///< In the order chosen.
};

/// Chooses information WRTs for `object` (whose goal and region are final) among
/// `candidates` by the paper's condition (1) (planning::DiagnoseInformativeness, as `tactex
/// diagnose`): the candidates that repair the goal's failures, most repairs first, each kept
/// only when its push survey (SurveyPushes in MuJoCo at the high prior) moves the object at
/// most options.max_push_m in every feasible aim, until the set is sufficient or
/// options.max_wrts are chosen. @throws tactex::Error as DiagnoseInformativeness and
/// SurveyPushes.
InfoChoice ChooseInfoWrts(const model::ObjectModel& object, const model::HandModel& hand,
                          const geometry::SignedDistanceField& sdf,
                          const std::vector<model::Wrt>& candidates,
                          const InfoChoiceOptions& options);

/// What goes into a synthesized object.yaml.
struct SynthesizedObject {
  std::string name;
  std::string description;
  std::string mesh_file;          ///< Relative to the object's folder.
  std::string convex_parts_file;  ///< Relative to the object's folder.
  MeshPlacement placement;
  double mass_kg = 0.0;
  double friction = 0.8;
  /// A body of revolution about z: θ is meaningless, and the goal ignores it (no theta_deg).
  bool symmetric = false;
  std::vector<model::Wrt> wrts;  ///< The goal first.
  model::GoalRegion tolerance;
  std::string tolerance_comment;  ///< After the tolerance line, e.g. how it was measured.
};

/// The object.yaml text of `object` (every field LoadObject reads back).
std::string ObjectYaml(const SynthesizedObject& object);

/// How goal grasp candidates are screened: each aimed `trials` times with errors drawn
/// uniformly within ±`error` (the low prior's σ: 1 cm, 1 cm, 3°) from where the object
/// settled, the object's true pose drawn from the high prior, then lifted.
struct GraspScreenOptions {
  int trials = 24;
  geometry::TablePose error{0.01, 0.01, 0.05235987755982988};  // 3°
  uint64_t seed = 1;
};

/// The screening trials of `object` (calibration trials with a chosen error,
/// "synthesize/<object>/screen/<repetition>"), each's error drawn from its own seed.
std::vector<Trial> GraspScreenTrials(const std::string& object, const GraspScreenOptions& options);

}  // namespace tactex::experiment
