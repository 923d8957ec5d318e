#include "world/scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <utility>
#include <vector>

#include "tactex/common/error.h"

namespace tactex::world {
namespace {

// Collision bits (data/hands/bh280.xml): the hand's geoms have contype 1 and conaffinity 2,
// so they never collide with each other; the table and the object have contype 1 and
// conaffinity 1, so they collide with the hand and with each other.
constexpr const char* kSceneCollision = "contype=\"1\" conaffinity=\"1\"";

// The softness of the hand–object contacts. With the object's geoms of higher priority
// their solref and solimp rule those contacts; these are what MuJoCo's mixing of two geoms
// of one priority gave them before (solmix 1 each: the mean of the bh280's 0.005 1 and
// 0.95 0.99 0.001 and MuJoCo's defaults 0.02 1 and 0.9 0.95 0.001), so that giving each
// pair its friction changes the friction alone. Softer contacts (the defaults) turned the
// cup by 23° in its own goal grasp, against 1° with these.
constexpr const char* kHandObjectSoftness = "solref=\"0.0125 1\" solimp=\"0.925 0.97 0.001\"";

void AppendVertices(std::ostringstream& out, const geometry::TriangleMesh& part) {
  out.precision(9);
  for (size_t i = 0; i < part.vertices.size(); ++i) {
    const Eigen::Vector3d& v = part.vertices[i];
    out << (i == 0 ? "" : " ") << v.x() << ' ' << v.y() << ' ' << v.z();
  }
}

// One explicit pair of CompileXmlWithExplicitPairs: a geom pair of the dynamic detection, or
// one of the MJCF's own pairs (its index in the dynamic model).
struct ExplicitPair {
  int geom1 = -1;
  int geom2 = -1;
  int mjcf_pair = -1;
};

// MuJoCo 2.2's filter of a dynamic geom pair (mj_contactFilter, engine_collision_driver.c),
// applied as mj_collideGeoms applies it: whether the pair is collided at all.
bool DynamicPairCollides(const mjModel& m, int g1, int g2) {
  if (m.geom_type[g1] > m.geom_type[g2]) std::swap(g1, g2);
  const int weld1 = m.body_weldid[m.geom_bodyid[g1]];
  const int weld2 = m.body_weldid[m.geom_bodyid[g2]];
  const int parent1 = m.body_weldid[m.body_parentid[weld1]];
  const int parent2 = m.body_weldid[m.body_parentid[weld2]];
  if (!(m.geom_contype[g1] & m.geom_conaffinity[g2]) &&
      !(m.geom_contype[g2] & m.geom_conaffinity[g1])) {
    return false;
  }
  if (weld1 == weld2) return false;
  const bool filter_parent = !(m.opt.disableflags & mjDSBL_FILTERPARENT) && weld1 && weld2;
  return !(filter_parent && (weld1 == parent2 || weld2 == parent1));
}

bool Excluded(const mjModel& m, int signature) {
  for (int e = 0; e < m.nexclude; ++e) {
    if (m.exclude_signature[e] == signature) return true;
  }
  return false;
}

// The pairs of mj_collision's dynamic mode (mjCOL_ALL) in the order it collides them: body
// pairs by increasing signature, each after the MJCF pairs whose signature is not larger,
// then its geom pairs (outer loop over the first body's geoms) that no MJCF pair of the same
// signature covers; the MJCF pairs left over last. Every body pair is listed, not only those
// the broadphase passes: a pair it rejects has bounding boxes apart, so it makes no contact.
std::vector<ExplicitPair> DynamicCollisionOrder(const mjModel& m) {
  std::vector<ExplicitPair> pairs;
  int next_mjcf = 0;
  for (int b1 = 0; b1 < m.nbody; ++b1) {
    for (int b2 = b1 + 1; b2 < m.nbody; ++b2) {
      const int signature = ((b1 + 1) << 16) + (b2 + 1);
      const int first_mjcf = next_mjcf;
      bool merged = false;
      for (; next_mjcf < m.npair && m.pair_signature[next_mjcf] <= signature; ++next_mjcf) {
        merged = merged || m.pair_signature[next_mjcf] == signature;
        pairs.push_back({m.pair_geom1[next_mjcf], m.pair_geom2[next_mjcf], next_mjcf});
      }
      if (Excluded(m, signature)) continue;
      for (int g1 = m.body_geomadr[b1]; g1 < m.body_geomadr[b1] + m.body_geomnum[b1]; ++g1) {
        for (int g2 = m.body_geomadr[b2]; g2 < m.body_geomadr[b2] + m.body_geomnum[b2]; ++g2) {
          bool covered = false;
          for (int p = first_mjcf; merged && p < next_mjcf && !covered; ++p) {
            covered = (m.pair_geom1[p] == g1 && m.pair_geom2[p] == g2) ||
                      (m.pair_geom1[p] == g2 && m.pair_geom2[p] == g1);
          }
          if (!covered && DynamicPairCollides(m, g1, g2)) pairs.push_back({g1, g2, -1});
        }
      }
    }
  }
  for (; next_mjcf < m.npair; ++next_mjcf) {
    pairs.push_back({m.pair_geom1[next_mjcf], m.pair_geom2[next_mjcf], next_mjcf});
  }
  return pairs;
}

// Pair p of `out` becomes the dynamic geom pair (g1, g2) with what mj_collideGeoms (MuJoCo
// 2.2) gives such a pair: condim, friction, solref and solimp of the geom of higher priority,
// or else the largest condim and friction and solref and solimp mixed by solmix; the largest
// margin and gap. The mixing's arithmetic is MuJoCo's, in its order, so the values are equal
// bit for bit; the friction is clamped to mjMINMU at run time in either mode.
void SetDynamicPair(const mjModel& m, int g1, int g2, int p, mjModel* out) {
  out->pair_geom1[p] = g1;
  out->pair_geom2[p] = g2;
  out->pair_signature[p] = ((m.geom_bodyid[g1] + 1) << 16) + m.geom_bodyid[g2] + 1;
  if (m.geom_type[g1] > m.geom_type[g2]) std::swap(g1, g2);
  out->pair_margin[p] = std::max(m.geom_margin[g1], m.geom_margin[g2]);
  out->pair_gap[p] = std::max(m.geom_gap[g1], m.geom_gap[g2]);
  mjtNum friction[3];
  mjtNum* solref = out->pair_solref + mjNREF * p;
  mjtNum* solimp = out->pair_solimp + mjNIMP * p;
  if (m.geom_priority[g1] != m.geom_priority[g2]) {
    const int g = m.geom_priority[g1] > m.geom_priority[g2] ? g1 : g2;
    out->pair_dim[p] = m.geom_condim[g];
    for (int i = 0; i < 3; ++i) friction[i] = m.geom_friction[3 * g + i];
    for (int i = 0; i < mjNREF; ++i) solref[i] = m.geom_solref[mjNREF * g + i];
    for (int i = 0; i < mjNIMP; ++i) solimp[i] = m.geom_solimp[mjNIMP * g + i];
  } else {
    out->pair_dim[p] = std::max(m.geom_condim[g1], m.geom_condim[g2]);
    for (int i = 0; i < 3; ++i) {
      friction[i] = std::max(m.geom_friction[3 * g1 + i], m.geom_friction[3 * g2 + i]);
    }
    const mjtNum mix1 = m.geom_solmix[g1];
    const mjtNum mix2 = m.geom_solmix[g2];
    mjtNum mix = 0.5;
    if (mix1 >= mjMINVAL && mix2 >= mjMINVAL) {
      mix = mix1 / (mix1 + mix2);
    } else if (mix1 < mjMINVAL && mix2 >= mjMINVAL) {
      mix = 0.0;
    } else if (mix1 >= mjMINVAL && mix2 < mjMINVAL) {
      mix = 1.0;
    }
    const mjtNum* ref1 = m.geom_solref + mjNREF * g1;
    const mjtNum* ref2 = m.geom_solref + mjNREF * g2;
    for (int i = 0; i < mjNREF; ++i) {
      solref[i] = ref1[0] > 0 && ref2[0] > 0 ? mix * ref1[i] + (1 - mix) * ref2[i]
                                             : std::min(ref1[i], ref2[i]);
    }
    // mju_scl, then mju_addToScl.
    for (int i = 0; i < mjNIMP; ++i) {
      solimp[i] = m.geom_solimp[mjNIMP * g1 + i] * mix;
      solimp[i] = solimp[i] + m.geom_solimp[mjNIMP * g2 + i] * (1 - mix);
    }
  }
  mjtNum* five = out->pair_friction + 5 * p;
  five[0] = five[1] = friction[0];
  five[2] = friction[1];
  five[3] = five[4] = friction[2];
}

void CopyMjcfPair(const mjModel& m, int from, int p, mjModel* out) {
  out->pair_geom1[p] = m.pair_geom1[from];
  out->pair_geom2[p] = m.pair_geom2[from];
  out->pair_signature[p] = m.pair_signature[from];
  out->pair_dim[p] = m.pair_dim[from];
  out->pair_margin[p] = m.pair_margin[from];
  out->pair_gap[p] = m.pair_gap[from];
  std::copy_n(m.pair_friction + 5 * from, 5, out->pair_friction + 5 * p);
  std::copy_n(m.pair_solref + mjNREF * from, mjNREF, out->pair_solref + mjNREF * p);
  std::copy_n(m.pair_solimp + mjNIMP * from, mjNIMP, out->pair_solimp + mjNIMP * p);
}

}  // namespace

std::string BuildSceneXml(const std::string& hand_mjcf, const model::ObjectModel& object,
                          const geometry::TablePose& object_pose,
                          const MujocoWorldOptions& options) {
  const size_t close = hand_mjcf.rfind("</mujoco>");
  if (close == std::string::npos) TACTEX_THROW("hand MJCF has no closing </mujoco> tag");

  std::vector<double> volumes;
  double total_volume = 0.0;
  for (const auto& part : object.convex_parts) {
    volumes.push_back(std::max(std::abs(part.Volume()), 1e-12));
    total_volume += volumes.back();
  }

  std::ostringstream scene;
  scene.precision(9);
  // MuJoCo 2.2 allocates njmax x njmax dense constraint matrices and clears them every step:
  // keep njmax to what the hand and an object can need (condim 3: 4 rows per contact).
  scene << "\n  <size njmax=\"800\" nconmax=\"200\"/>\n  <asset>\n";
  for (size_t i = 0; i < object.convex_parts.size(); ++i) {
    scene << "    <mesh name=\"object_part_" << i << "\" vertex=\"";
    AppendVertices(scene, object.convex_parts[i]);
    scene << "\"/>\n";
  }
  scene << "  </asset>\n  <worldbody>\n";
  // The table top is a plane: a mesh resting on a box geom gets a single contact point in
  // MuJoCo 2.2 and creeps across it, while a plane gives it a stable contact patch. MuJoCo
  // gives a contact between geoms of one priority the larger of their frictions: the
  // table's is the least a material has, so the hand's own friction rules the hand on it.
  scene << "    <geom name=\"" << kTableGeom << "\" type=\"plane\" size=\"0.6 0.6 0.01\" "
        << "friction=\"" << model::kMinFriction << " 0.005 0.0001\" " << kSceneCollision
        << "/>\n";
  const double half = 0.5 * object_pose.theta_rad;
  scene << "    <body name=\"" << kObjectBody << "\" pos=\"" << object_pose.x_m << ' '
        << object_pose.y_m << " 0\" quat=\"" << std::cos(half) << " 0 0 " << std::sin(half)
        << "\">\n      <freejoint name=\"" << kObjectJoint << "\"/>\n";
  // A geom of higher priority gives a contact its own friction, solref and solimp: the
  // object's rule its contacts with the hand.
  const double mass_kg = object.mass_kg * options.object_mass_scale;
  const double hand_friction = object.friction * options.object_friction_scale;
  for (size_t i = 0; i < object.convex_parts.size(); ++i) {
    scene << "      <geom name=\"object_part_" << i << "\" type=\"mesh\" mesh=\"object_part_" << i
          << "\" mass=\"" << mass_kg * volumes[i] / total_volume << "\" friction=\""
          << hand_friction << " 0.005 0.0001\" priority=\"" << kObjectGeomPriority << "\" "
          << kHandObjectSoftness << ' ' << kSceneCollision << "/>\n";
  }
  scene << "    </body>\n  </worldbody>\n";
  // An explicit pair sets every contact parameter itself, and MuJoCo then skips the geom
  // pair in its dynamic contacts: the object's own friction on the table, with MuJoCo's
  // default softness (what the two geoms' default solref and solimp gave before).
  const double table_friction = object.table_friction * options.table_friction_scale;
  scene << "  <contact>\n";
  for (size_t i = 0; i < object.convex_parts.size(); ++i) {
    scene << "    <pair geom1=\"" << kTableGeom << "\" geom2=\"object_part_" << i
          << "\" condim=\"3\" friction=\"" << table_friction << ' ' << table_friction
          << " 0.005 0.0001 0.0001\"/>\n";
  }
  scene << "  </contact>\n";

  std::string xml = hand_mjcf;
  xml.insert(close, scene.str());
  return xml;
}

MjModelPtr CompileXml(const std::string& xml, const std::string& what) {
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* kFileName = "tactex_scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), kFileName, static_cast<int>(xml.size())) != 0) {
    mj_deleteVFS(vfs.get());
    TACTEX_THROW(what << ": could not allocate a MuJoCo virtual file");
  }
  const int index = mj_findFileVFS(vfs.get(), kFileName);
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  char error[1024] = "";
  mjModel* model = mj_loadXML(kFileName, vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (model == nullptr) {
    std::string message = error;
    for (char& c : message) {
      if (c == '\n') c = ' ';
    }
    TACTEX_THROW(what << ": MuJoCo could not compile the scene: " << message);
  }
  return MjModelPtr(model);
}

MjModelPtr CompileXmlWithExplicitPairs(const std::string& xml, const std::string& what) {
  MjModelPtr dynamic = CompileXml(xml, what);
  // The pairs' order and mixing are MuJoCo 2.2.2's dynamic mode without a user filter.
  if (mj_version() != 222 || dynamic->opt.collision != mjCOL_ALL || mjcb_contactfilter) {
    return dynamic;
  }
  const std::vector<ExplicitPair> pairs = DynamicCollisionOrder(*dynamic);
  // The compiler needs the pairs by name; it sorts them by signature with an unstable sort,
  // so their order and parameters are set once it has compiled them.
  std::ostringstream contact;
  contact << "\n  <contact>\n";
  for (const ExplicitPair& pair : pairs) {
    if (pair.mjcf_pair >= 0) continue;
    const char* name1 = mj_id2name(dynamic.get(), mjOBJ_GEOM, pair.geom1);
    const char* name2 = mj_id2name(dynamic.get(), mjOBJ_GEOM, pair.geom2);
    if (name1 == nullptr || name2 == nullptr || *name1 == '\0' || *name2 == '\0') return dynamic;
    contact << "    <pair geom1=\"" << name1 << "\" geom2=\"" << name2 << "\"/>\n";
  }
  contact << "  </contact>\n";
  const size_t close = xml.rfind("</mujoco>");
  if (close == std::string::npos) TACTEX_THROW(what << ": the MJCF has no closing </mujoco> tag");
  std::string paired = xml;
  paired.insert(close, contact.str());
  MjModelPtr model = CompileXml(paired, what);
  TACTEX_CHECK(model->npair == static_cast<int>(pairs.size()) && model->ngeom == dynamic->ngeom &&
               model->nbody == dynamic->nbody);
  for (size_t p = 0; p < pairs.size(); ++p) {
    const int index = static_cast<int>(p);
    if (pairs[p].mjcf_pair >= 0) {
      CopyMjcfPair(*dynamic, pairs[p].mjcf_pair, index, model.get());
    } else {
      SetDynamicPair(*dynamic, pairs[p].geom1, pairs[p].geom2, index, model.get());
    }
  }
  model->opt.collision = mjCOL_PAIR;
  return model;
}

SceneStepper::SceneStepper(mjModel* model) : model_(model) {
  const mjModel& m = *model;
  const int kUnsupportedFlags = mjENBL_ENERGY | mjENBL_FWDINV | mjENBL_OVERRIDE;
  culling_ = mj_version() == 222 && m.opt.collision == mjCOL_PAIR &&
             m.opt.integrator == mjINT_EULER && (m.opt.enableflags & kUnsupportedFlags) == 0;
  if (!culling_) return;
  boxes_.resize(m.ngeom);
  for (int g = 0; g < m.ngeom; ++g) boxes_[g] = BoxOf(m, g);
  for (int p = 0; p < m.npair; ++p) {
    pairs_.push_back(PairOf(m, p));
    active_.push_back(p);
  }
}

SceneStepper::GeomBox SceneStepper::BoxOf(const mjModel& m, int g) {
  GeomBox box;
  const mjtNum* size = m.geom_size + 3 * g;
  box.has_box = true;
  switch (m.geom_type[g]) {
    case mjGEOM_SPHERE:
      box.half[0] = box.half[1] = box.half[2] = size[0];
      break;
    case mjGEOM_CAPSULE:
      box.half[0] = box.half[1] = size[0];
      box.half[2] = size[1] + size[0];
      break;
    case mjGEOM_CYLINDER:
      box.half[0] = box.half[1] = size[0];
      box.half[2] = size[1];
      break;
    case mjGEOM_ELLIPSOID:
    case mjGEOM_BOX:
      for (int i = 0; i < 3; ++i) box.half[i] = size[i];
      break;
    case mjGEOM_MESH: {
      // The vertices MuJoCo's convex detection supports the mesh by, in the geom's frame.
      const int mesh = m.geom_dataid[g];
      const float* vertices = m.mesh_vert + 3 * m.mesh_vertadr[mesh];
      for (int i = 0; i < 3; ++i) {
        mjtNum low = vertices[i], high = vertices[i];
        for (int v = 1; v < m.mesh_vertnum[mesh]; ++v) {
          low = std::min<mjtNum>(low, vertices[3 * v + i]);
          high = std::max<mjtNum>(high, vertices[3 * v + i]);
        }
        box.centre[i] = 0.5 * (low + high);
        box.half[i] = 0.5 * (high - low);
      }
      break;
    }
    default:
      box.has_box = false;
  }
  return box;
}

SceneStepper::Pair SceneStepper::PairOf(const mjModel& m, int p) const {
  Pair pair;
  pair.geom1 = m.pair_geom1[p];
  pair.geom2 = m.pair_geom2[p];
  pair.signature = m.pair_signature[p];
  pair.dim = m.pair_dim[p];
  pair.margin = m.pair_margin[p];
  pair.gap = m.pair_gap[p];
  std::copy_n(m.pair_friction + 5 * p, 5, pair.friction);
  std::copy_n(m.pair_solref + mjNREF * p, mjNREF, pair.solref);
  std::copy_n(m.pair_solimp + mjNIMP * p, mjNIMP, pair.solimp);
  pair.first = pair.geom1;
  pair.second = pair.geom2;
  if (m.geom_type[pair.first] > m.geom_type[pair.second]) std::swap(pair.first, pair.second);
  // A plane or height field has no bounding sphere (rbound 0): MuJoCo's own tests decide.
  const mjtNum r1 = m.geom_rbound[pair.first], r2 = m.geom_rbound[pair.second];
  pair.always = !(r1 > 0 && r2 > 0);
  pair.plane = m.geom_type[pair.first] == mjGEOM_PLANE && r2 > 0;
  pair.plane_reach = pair.margin + r2 + kCullingSlackM;
  const mjtNum reach = r1 + r2 + pair.margin + kCullingSlackM;
  pair.reach_squared = reach * reach;
  pair.boxes = pair.margin == 0 && boxes_[pair.first].has_box && boxes_[pair.second].has_box;
  return pair;
}

// Not for a pair whose geoms' bounding spheres (MuJoCo's geom_rbound, the test mj_collideGeoms
// makes first), or a plane and a geom's bounding sphere, or two boxes, are apart by more than
// the slack.
bool SceneStepper::MayTouch(const Pair& pair, const mjData& data) const {
  if (pair.plane) {
    // mj_collideGeoms's plane test: the other geom's centre above the plane (its z axis).
    const mjtNum* plane = data.geom_xmat + 9 * pair.first;
    const mjtNum* x1 = data.geom_xpos + 3 * pair.first;
    const mjtNum* x2 = data.geom_xpos + 3 * pair.second;
    const mjtNum height =
        (x2[0] - x1[0]) * plane[2] + (x2[1] - x1[1]) * plane[5] + (x2[2] - x1[2]) * plane[8];
    return height <= pair.plane_reach;
  }
  if (pair.always) return true;
  const mjtNum* x1 = data.geom_xpos + 3 * pair.first;
  const mjtNum* x2 = data.geom_xpos + 3 * pair.second;
  const mjtNum dx = x1[0] - x2[0], dy = x1[1] - x2[1], dz = x1[2] - x2[2];
  if (dx * dx + dy * dy + dz * dz > pair.reach_squared) return false;
  return !pair.boxes || !BoxesApart(pair.first, pair.second, data);
}

// Whether a face axis of either geom's box separates the two boxes by more than the slack.
bool SceneStepper::BoxesApart(int g1, int g2, const mjData& data) const {
  const GeomBox& box1 = boxes_[g1];
  const GeomBox& box2 = boxes_[g2];
  const mjtNum* rotation1 = data.geom_xmat + 9 * g1;  // row-major: local to world
  const mjtNum* rotation2 = data.geom_xmat + 9 * g2;
  mjtNum centre1[3], centre2[3], offset[3];
  mju_rotVecMat(centre1, box1.centre, rotation1);
  mju_rotVecMat(centre2, box2.centre, rotation2);
  for (int i = 0; i < 3; ++i) {
    offset[i] =
        (data.geom_xpos[3 * g2 + i] + centre2[i]) - (data.geom_xpos[3 * g1 + i] + centre1[i]);
  }
  // The extent of a box of half-sizes `half` and axes the columns of `rotation` along `axis`.
  const auto extent = [](const mjtNum* half, const mjtNum* rotation, const mjtNum* axis) {
    mjtNum r = 0;
    for (int j = 0; j < 3; ++j) {
      const mjtNum along =
          rotation[j] * axis[0] + rotation[3 + j] * axis[1] + rotation[6 + j] * axis[2];
      r += half[j] * std::abs(along);
    }
    return r;
  };
  for (const auto& [rotation, other] :
       {std::pair{rotation1, rotation2}, std::pair{rotation2, rotation1}}) {
    for (int j = 0; j < 3; ++j) {
      const mjtNum axis[3] = {rotation[j], rotation[3 + j], rotation[6 + j]};
      const mjtNum distance = std::abs(mju_dot3(offset, axis));
      const mjtNum reach = extent(rotation == rotation1 ? box1.half : box2.half, rotation, axis) +
                           extent(other == rotation1 ? box1.half : box2.half, other, axis);
      if (distance > reach + kCullingSlackM) return true;
    }
  }
  return false;
}

void SceneStepper::SetPair(int index, const Pair& pair) {
  mjModel* m = model_;
  m->pair_geom1[index] = pair.geom1;
  m->pair_geom2[index] = pair.geom2;
  m->pair_signature[index] = pair.signature;
  m->pair_dim[index] = pair.dim;
  m->pair_margin[index] = pair.margin;
  m->pair_gap[index] = pair.gap;
  std::copy_n(pair.friction, 5, m->pair_friction + 5 * index);
  std::copy_n(pair.solref, mjNREF, m->pair_solref + mjNREF * index);
  std::copy_n(pair.solimp, mjNIMP, m->pair_solimp + mjNIMP * index);
}

// The model's pair list becomes the pairs that may touch at the geoms' current poses, in the
// full list's order; only what changed since the last step is written.
void SceneStepper::SelectPairs(const mjData& data) {
  next_.clear();
  for (size_t p = 0; p < pairs_.size(); ++p) {
    if (MayTouch(pairs_[p], data)) next_.push_back(static_cast<int>(p));
  }
  for (size_t k = 0; k < next_.size(); ++k) {
    if (k < active_.size() && active_[k] == next_[k]) continue;
    SetPair(static_cast<int>(k), pairs_[next_[k]]);
  }
  active_.swap(next_);
  model_->npair = static_cast<int>(active_.size());
}

// mj_forwardSkip(m, d, mjSTAGE_NONE, 0) of MuJoCo 2.2.2 (engine_forward.c), its position stage
// (mj_fwdPosition) spelled out to select the pairs before mj_collision. The energy stages
// are off (culling_ requires it).
void SceneStepper::Forward(mjData* d) {
  const mjModel* m = model_;
  if (!culling_) {
    mj_forward(m, d);
    return;
  }
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_camlight(m, d);
  mj_tendon(m, d);
  mj_crb(m, d);
  mj_factorM(m, d);
  SelectPairs(*d);
  mj_collision(m, d);
  mj_makeConstraint(m, d);
  mj_transmission(m, d);
  mj_projectConstraint(m, d);
  mj_sensorPos(m, d);
  mj_fwdVelocity(m, d);
  mj_sensorVel(m, d);
  if (mjcb_control) mjcb_control(m, d);
  mj_fwdActuation(m, d);
  mj_fwdAcceleration(m, d);
  mj_fwdConstraint(m, d);
  mj_sensorAcc(m, d);
}

// mj_step of MuJoCo 2.2.2 with the Euler integrator, its mj_forward this one.
void SceneStepper::Step(mjData* d) {
  const mjModel* m = model_;
  if (!culling_) {
    mj_step(m, d);
    return;
  }
  mj_checkPos(m, d);
  mj_checkVel(m, d);
  Forward(d);
  mj_checkAcc(m, d);
  mj_Euler(m, d);
}

}  // namespace tactex::world
