#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <string>
#include <vector>

#include "tactex/geometry/table_pose.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"
#include "tactex/world/mujoco_world.h"

namespace tactex::world {

struct MjModelDeleter {
  void operator()(mjModel* model) const { mj_deleteModel(model); }
};
struct MjDataDeleter {
  void operator()(mjData* data) const { mj_deleteData(data); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

/// Names the scene gives its own elements.
inline constexpr const char* kTableGeom = "table";
inline constexpr const char* kObjectBody = "object";
inline constexpr const char* kObjectJoint = "object_free";
inline constexpr const char* kHandJoint = "hand_free";
/// The hand MJCF's wrist force/torque sensor site (data/hands/bh280.xml).
inline constexpr const char* kWristSite = "wrist_ft_site";

/// The priority of the object's geoms (MuJoCo's geom `priority`; the hand's geoms have 0):
/// above the hand's, so a hand–object contact takes the object's friction, which is the
/// friction of the hand's padded surfaces on the object (docs/objects.md).
inline constexpr int kObjectGeomPriority = 1;

/// The MJCF of the scene: the hand's MJCF with a table (its top the z = 0 plane) and the
/// object added as a free body at `object_pose`, one geom per convex part (inline vertex
/// meshes, which MuJoCo collides as their convex hulls), masses split by part volume.
/// Each pair of surfaces gets its own friction: hand–object contacts the object's
/// `friction` (its geoms have kObjectGeomPriority), object–table contacts its
/// `table_friction` (one explicit contact pair per part and the table), hand–table contacts
/// the hand's own (the larger of the two geoms', the table's being kMinFriction). The
/// options' object_friction_scale, object_mass_scale and table_friction_scale multiply the
/// object's friction, mass and table friction (the world's physics alone); no other field
/// is read.
std::string BuildSceneXml(const std::string& hand_mjcf, const model::ObjectModel& object,
                          const geometry::TablePose& object_pose,
                          const MujocoWorldOptions& options = {});

/// Compiles MJCF text held in memory (through a MuJoCo virtual file).
/// @throws tactex::Error with MuJoCo's message when it does not compile.
MjModelPtr CompileXml(const std::string& xml, const std::string& what);

/// Compiles MJCF text as CompileXml does, into a model that MuJoCo collides through explicit
/// pairs alone (mjCOL_PAIR) and that simulates bit for bit as CompileXml's does: one pair
/// for every geom pair MuJoCo's dynamic detection would collide (those its contype,
/// conaffinity, weld and parent filters pass), with the condim, margin, gap, friction, solref
/// and solimp that MuJoCo 2.2's mj_collideGeoms mixes for such a pair at run time, and the
/// MJCF's own pairs, all in the order in which the dynamic detection produces their contacts
/// (body pairs by signature, a body pair's MJCF pairs first, then its geoms in order). What
/// it saves is the broadphase (a covariance frame, body boxes and two sorts every step) and
/// the filtering of geom pairs that can never touch (the hand's own). A scene whose geoms
/// are not all named, that sets its own collision mode, or another MuJoCo version than 2.2.2
/// or a user contact filter (mjcb_contactfilter) keeps dynamic detection: CompileXml's model.
/// @throws tactex::Error as CompileXml.
MjModelPtr CompileXmlWithExplicitPairs(const std::string& xml, const std::string& what);

/// mj_forward and mj_step for a model of CompileXmlWithExplicitPairs, equal to MuJoCo 2.2's bit
/// for bit and cheaper: they run MuJoCo's stages in MuJoCo's order, and before the collision
/// stage they leave out of the model's pair list (keeping the order of the rest) the pairs
/// that cannot make a contact at this step:
/// - geoms whose bounding spheres (geom_rbound, MuJoCo's first test) are apart by more than
///   kCullingSlackM and the pair's margin, or a geom whose sphere is that far above a plane:
///   MuJoCo would reject them itself;
/// - geoms whose boxes (a primitive's own, a mesh's vertices' box in its frame) are apart by
///   more than kCullingSlackM along one of their six face axes, with no margin: MuJoCo's
///   convex detection (libccd's MPR) would run and find them apart.
/// Every contact MuJoCo's collision would make is made, in its order, so the state after a
/// step is MuJoCo's. Another model (dynamic collision, another integrator than Euler, the
/// energy, forward-inverse or override flags on) or another MuJoCo version than 2.2.2 is
/// stepped by mj_forward and mj_step themselves.
/// The model's pair list is the stepper's from its construction on: forward the model
/// through it, never through mj_forward (which would see the last step's pairs only).
class SceneStepper {
 public:
  /// The least gap between two geoms' boxes that leaves the geoms' pair out: far above
  /// libccd's tolerance (MuJoCo's mpr_tolerance, 1e-6 m).
  static constexpr double kCullingSlackM = 1e-3;

  explicit SceneStepper(mjModel* model);

  /// mj_forward(model, data).
  void Forward(mjData* data);
  /// mj_step(model, data).
  void Step(mjData* data);
  /// Whether pairs are culled (false: mj_forward and mj_step run).
  bool culling() const { return culling_; }

 private:
  // A geom's box in its own frame: centre and half-sizes; has_box false for planes and
  // height fields.
  struct GeomBox {
    bool has_box = false;
    mjtNum centre[3] = {0, 0, 0};
    mjtNum half[3] = {0, 0, 0};
  };
  // One pair of the full list, as the model held it at construction.
  struct Pair {
    int geom1, geom2, signature, dim;
    mjtNum margin, gap;
    mjtNum friction[5], solref[mjNREF], solimp[mjNIMP];
    int first, second;     // its geoms in the order mj_collideGeoms tests them (by type)
    bool plane;            // a plane and a geom with a bounding sphere: the plane test applies
    mjtNum plane_reach;    // the largest height above the plane of a geom that may touch it
    bool always;           // otherwise a plane or height field: never culled
    bool boxes;            // both geoms have boxes and the margin is 0: the box test applies
    mjtNum reach_squared;  // (sum of bounding radii + margin + slack)^2
  };

  static GeomBox BoxOf(const mjModel& model, int geom);
  Pair PairOf(const mjModel& model, int pair) const;  // needs boxes_
  bool MayTouch(const Pair& pair, const mjData& data) const;
  bool BoxesApart(int g1, int g2, const mjData& data) const;
  void SelectPairs(const mjData& data);
  void SetPair(int index, const Pair& pair);

  mjModel* model_;
  bool culling_ = false;
  std::vector<GeomBox> boxes_;
  std::vector<Pair> pairs_;
  std::vector<int> active_;  // indices into pairs_ of the model's pair list, in its order
  std::vector<int> next_;
};

}  // namespace tactex::world
