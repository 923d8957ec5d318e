#include "tactex/model/hand_model.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <numbers>
#include <sstream>
#include <string_view>

#include "tactex/common/error.h"
#include "tactex/model/object_model.h"

namespace tactex::model {
namespace {

// A sample is dropped when a point this far out along its normal lies inside another geom
// rigidly attached to the same link: it is then covered (e.g. a link face under its pad).
constexpr double kCoverProbeM = 0.0005;

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

std::string FingerPrefix(int finger) { return "f" + std::to_string(finger + 1) + "_"; }

Eigen::Isometry3d PoseFromMujoco(const mjtNum* pos, const mjtNum* quat) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() =
      Eigen::Quaterniond(quat[0], quat[1], quat[2], quat[3]).normalized().toRotationMatrix();
  pose.translation() = Eigen::Vector3d(pos[0], pos[1], pos[2]);
  return pose;
}

bool EndsWith(std::string_view text, std::string_view suffix) {
  return text.size() >= suffix.size() && text.substr(text.size() - suffix.size()) == suffix;
}

const char* NameOf(const mjModel* m, int type, int id) {
  const char* name = mj_id2name(m, type, id);
  return name ? name : "";
}

// A geom in its link's frame, for sampling and for the covering test.
struct LinkGeom {
  std::string name;
  int type = mjGEOM_BOX;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Isometry3d geom_in_link = Eigen::Isometry3d::Identity();
};

// Whether `p` (geom frame) is inside or on the primitive.
bool InsidePrimitive(const LinkGeom& geom, const Eigen::Vector3d& p) {
  const Eigen::Vector3d& s = geom.size;
  switch (geom.type) {
    case mjGEOM_BOX:
      return std::abs(p.x()) <= s.x() && std::abs(p.y()) <= s.y() && std::abs(p.z()) <= s.z();
    case mjGEOM_SPHERE:
      return p.norm() <= s.x();
    case mjGEOM_CYLINDER:
      return p.head<2>().norm() <= s.x() && std::abs(p.z()) <= s.y();
    case mjGEOM_CAPSULE: {
      const double z = std::clamp(p.z(), -s.y(), s.y());
      return (p - Eigen::Vector3d(0, 0, z)).norm() <= s.x();
    }
    default:
      return false;
  }
}

struct PointNormal {
  Eigen::Vector3d point;
  Eigen::Vector3d normal;
};

// Points on a primitive's surface (geom frame), about `spacing` apart, at cell centres so
// that none falls on an edge.
std::vector<PointNormal> SamplePrimitive(const LinkGeom& geom, double spacing) {
  std::vector<PointNormal> out;
  const Eigen::Vector3d& s = geom.size;
  const auto cells = [spacing](double length) {
    return std::max(1, static_cast<int>(std::ceil(length / spacing - 1e-9)));
  };
  // A flat disc of radius r at height z with normal n_z = ±1: concentric rings.
  const auto disc = [&](double r, double z, double nz) {
    const int rings = cells(r);
    for (int k = 0; k < rings; ++k) {
      const double rk = (k + 0.5) * r / rings;
      const int count =
          std::max(1, static_cast<int>(std::round(2 * std::numbers::pi * rk / spacing)));
      for (int j = 0; j < count; ++j) {
        const double phi = 2 * std::numbers::pi * (j + 0.5 * (k % 2)) / count;
        out.push_back({{rk * std::cos(phi), rk * std::sin(phi), z}, {0, 0, nz}});
      }
    }
  };
  // The side of a cylinder of radius r, half length h, about z.
  const auto tube = [&](double r, double h) {
    const int around = cells(2 * std::numbers::pi * r);
    const int along = cells(2 * h);
    for (int i = 0; i < along; ++i) {
      const double z = -h + (i + 0.5) * 2 * h / along;
      for (int j = 0; j < around; ++j) {
        const double phi = 2 * std::numbers::pi * (j + 0.5) / around;
        const Eigen::Vector3d n(std::cos(phi), std::sin(phi), 0);
        out.push_back({Eigen::Vector3d(r * n.x(), r * n.y(), z), n});
      }
    }
  };
  // A spherical cap: the part of a sphere of radius r centred at (0, 0, z0) whose normal
  // has z in [z_min, 1] (z_min = -1 whole sphere, 0 a hemisphere), flipped by `sign`.
  const auto sphere = [&](double r, double z0, double z_min, double sign) {
    const double area = 2 * std::numbers::pi * r * r * (1 - z_min);
    const int count = std::max(4, static_cast<int>(std::ceil(area / (spacing * spacing))));
    const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
    for (int i = 0; i < count; ++i) {
      const double nz = 1 - (1 - z_min) * (i + 0.5) / count;
      const double rho = std::sqrt(std::max(0.0, 1 - nz * nz));
      const double phi = golden * i;
      const Eigen::Vector3d n(rho * std::cos(phi), rho * std::sin(phi), sign * nz);
      out.push_back({Eigen::Vector3d(0, 0, z0) + r * n, n});
    }
  };
  switch (geom.type) {
    case mjGEOM_BOX:
      for (int axis = 0; axis < 3; ++axis) {
        const int u = (axis + 1) % 3;
        const int v = (axis + 2) % 3;
        const int nu = cells(2 * s[u]);
        const int nv = cells(2 * s[v]);
        for (double sign : {-1.0, 1.0}) {
          for (int i = 0; i < nu; ++i) {
            for (int j = 0; j < nv; ++j) {
              Eigen::Vector3d p;
              p[axis] = sign * s[axis];
              p[u] = -s[u] + (i + 0.5) * 2 * s[u] / nu;
              p[v] = -s[v] + (j + 0.5) * 2 * s[v] / nv;
              out.push_back({p, sign * Eigen::Vector3d::Unit(axis)});
            }
          }
        }
      }
      break;
    case mjGEOM_SPHERE:
      sphere(s.x(), 0, -1, 1);
      break;
    case mjGEOM_CYLINDER:
      tube(s.x(), s.y());
      disc(s.x(), s.y(), 1);
      disc(s.x(), -s.y(), -1);
      break;
    case mjGEOM_CAPSULE:
      tube(s.x(), s.y());
      sphere(s.x(), s.y(), 0, 1);
      sphere(s.x(), -s.y(), 0, -1);
      break;
    default:
      TACTEX_CHECK(false);  // Rejected when the geoms are read.
  }
  return out;
}

// MuJoCo's touch rule (engine_sensor.c, mjSENS_TOUCH): a contact counts when the ray from
// the contact point along the outward normal meets the site's box. Box in its own frame.
bool RayHitsBox(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                const Eigen::Vector3d& half_size) {
  double t_min = 0.0;
  double t_max = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(direction[k]) < 1e-12) {
      if (std::abs(origin[k]) > half_size[k]) return false;
      continue;
    }
    double t1 = (-half_size[k] - origin[k]) / direction[k];
    double t2 = (half_size[k] - origin[k]) / direction[k];
    if (t1 > t2) std::swap(t1, t2);
    t_min = std::max(t_min, t1);
    t_max = std::min(t_max, t2);
    if (t_min > t_max) return false;
  }
  return true;
}

// The linear polynomial of the active joint equality `joint1 = c0 + c1 * joint2`.
// @throws tactex::Error when there is none, or it is not linear.
std::pair<double, double> LinearCoupling(const mjModel* m, const std::filesystem::path& path,
                                         int joint1, int joint2) {
  for (int e = 0; e < m->neq; ++e) {
    if (m->eq_type[e] != mjEQ_JOINT || !m->eq_active[e]) continue;
    if (m->eq_obj1id[e] != joint1 || m->eq_obj2id[e] != joint2) continue;
    const mjtNum* poly = m->eq_data + mjNEQDATA * e;
    if (std::abs(poly[2]) > 1e-12 || std::abs(poly[3]) > 1e-12 || std::abs(poly[4]) > 1e-12) {
      TACTEX_THROW(path.string() << ": the equality coupling joint "
                                 << NameOf(m, mjOBJ_JOINT, joint1) << " to "
                                 << NameOf(m, mjOBJ_JOINT, joint2)
                                 << " must be linear (polycoef \"c0 c1 0 0 0\")");
    }
    return {poly[0], poly[1]};
  }
  TACTEX_THROW(path.string() << ": joint " << NameOf(m, mjOBJ_JOINT, joint1)
                             << " must be coupled to " << NameOf(m, mjOBJ_JOINT, joint2)
                             << " by an active <equality><joint joint1=\""
                             << NameOf(m, mjOBJ_JOINT, joint1) << "\" joint2=\""
                             << NameOf(m, mjOBJ_JOINT, joint2) << "\" .../>");
}

// The ids of every element of the MJCF that the simulator and the estimator rely on.
struct HandElements {
  int palm_body = -1;
  int free_joint = -1;
  std::array<int, 2> spread_joint{};
  std::array<int, kNumFingers> flex_joint{}, distal_joint{}, tip_body{}, tip_site{}, tip_geom{},
      knuckle_body{};
};

// Which configuration value drives each joint: role 0 is the spread, 1 + i finger i's
// flexion; the joint angle is offset + ratio * value.
struct Drive {
  int role = -1;
  double offset = 0.0;
  double ratio = 1.0;
};

// The links: the palm and every body below it, in MuJoCo's order (parents first).
struct LinkTree {
  std::vector<int> link_of_body;  // -1 for a body outside the hand.
  std::vector<int> body_of_link;
  std::vector<int> finger_of_body;  // -1 for the palm and bodies of no finger.
};

// Compiles the MJCF. @throws tactex::Error when it is missing or does not compile.
ModelPtr CompileMjcf(const std::filesystem::path& mjcf_path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(mjcf_path, ec)) {
    TACTEX_THROW("hand MJCF not found: " << mjcf_path.string());
  }
  char error[1024] = "";
  ModelPtr owned(mj_loadXML(mjcf_path.string().c_str(), nullptr, error, sizeof(error)));
  if (!owned) {
    std::string message(error);
    std::replace(message.begin(), message.end(), '\n', ' ');
    TACTEX_THROW(mjcf_path.string() << ": MuJoCo could not load the hand: " << message);
  }
  return owned;
}

// Every name the simulator and the estimator rely on, the missing ones reported together.
HandElements FindElements(const mjModel* m, const std::string& where) {
  std::vector<std::string> missing;
  const auto require = [&](int type, const std::string& name) {
    const int id = mj_name2id(m, type, name.c_str());
    if (id < 0) missing.push_back(name);
    return id;
  };
  HandElements ids;
  ids.palm_body = require(mjOBJ_BODY, "palm");
  ids.free_joint = require(mjOBJ_JOINT, "hand_free");
  require(mjOBJ_ACTUATOR, "spread_act");
  ids.spread_joint = {require(mjOBJ_JOINT, "f1_spread"), require(mjOBJ_JOINT, "f2_spread")};
  for (int f = 0; f < kNumFingers; ++f) {
    const std::string p = FingerPrefix(f);
    ids.knuckle_body[f] = require(mjOBJ_BODY, p + "knuckle");
    require(mjOBJ_BODY, p + "medial");
    require(mjOBJ_BODY, p + "distal");
    ids.tip_body[f] = require(mjOBJ_BODY, p + "tip");
    ids.flex_joint[f] = require(mjOBJ_JOINT, p + "flex");
    ids.distal_joint[f] = require(mjOBJ_JOINT, p + "distal");
    require(mjOBJ_ACTUATOR, p + "flex_act");
    ids.tip_site[f] = require(mjOBJ_SITE, p + "tip_site");
    ids.tip_geom[f] = require(mjOBJ_GEOM, p + "tip_geom");
    require(mjOBJ_SENSOR, p + "tip_force");
    require(mjOBJ_SENSOR, p + "tip_torque");
  }
  if (!missing.empty()) {
    std::ostringstream names;
    for (size_t i = 0; i < missing.size(); ++i) names << (i ? ", " : "") << missing[i];
    TACTEX_THROW(where << ": the hand lacks required MJCF names: " << names.str());
  }
  return ids;
}

// The palm and the bodies below it, and the checks of the tree's shape: the knuckles inside
// the palm, the palm jointless and riding rigidly on the free joint's body (the simulator
// moves the hand through the free joint and reads the palm's pose).
LinkTree BuildLinkTree(const mjModel* m, const std::string& where, const HandElements& ids) {
  LinkTree tree;
  tree.link_of_body.assign(m->nbody, -1);
  tree.finger_of_body.assign(m->nbody, -1);
  for (int f = 0; f < kNumFingers; ++f) tree.finger_of_body[ids.knuckle_body[f]] = f;
  tree.link_of_body[ids.palm_body] = 0;
  tree.body_of_link.push_back(ids.palm_body);
  for (int b = ids.palm_body + 1; b < m->nbody; ++b) {
    const int parent = m->body_parentid[b];
    if (tree.link_of_body[parent] < 0) continue;
    tree.link_of_body[b] = static_cast<int>(tree.body_of_link.size());
    tree.body_of_link.push_back(b);
    if (tree.finger_of_body[b] < 0) tree.finger_of_body[b] = tree.finger_of_body[parent];
  }
  for (int f = 0; f < kNumFingers; ++f) {
    if (tree.link_of_body[ids.knuckle_body[f]] < 0) {
      TACTEX_THROW(where << ": body " << FingerPrefix(f) << "knuckle must be inside body palm");
    }
  }
  if (m->body_jntnum[ids.palm_body] != 0) {
    TACTEX_THROW(where << ": body palm is the hand frame and must carry no joint; put the free "
                          "joint hand_free on its parent hand_base");
  }
  if (m->jnt_type[ids.free_joint] != mjJNT_FREE) {
    TACTEX_THROW(where << ": joint hand_free must be a free joint (<freejoint name=\"hand_free\"/>"
                          " on body hand_base)");
  }
  for (int b = ids.palm_body; b != m->jnt_bodyid[ids.free_joint]; b = m->body_parentid[b]) {
    if (b == 0 || (b != ids.palm_body && m->body_jntnum[b] != 0)) {
      TACTEX_THROW(where << ": body palm must be fixed (no joint between them) inside body "
                         << NameOf(m, mjOBJ_BODY, m->jnt_bodyid[ids.free_joint])
                         << ", which carries the free joint hand_free");
    }
  }
  return tree;
}

// A geom in its link's frame, with its link's geoms read for sampling.
std::vector<std::vector<LinkGeom>> GeomsOfLinks(const mjModel* m, const std::string& where,
                                                const LinkTree& tree, size_t num_links) {
  std::vector<std::vector<LinkGeom>> geoms_of_link(num_links);
  for (int g = 0; g < m->ngeom; ++g) {
    const int link = tree.link_of_body[m->geom_bodyid[g]];
    if (link < 0) continue;
    LinkGeom geom;
    geom.name = NameOf(m, mjOBJ_GEOM, g);
    geom.type = m->geom_type[g];
    if (geom.type != mjGEOM_BOX && geom.type != mjGEOM_SPHERE && geom.type != mjGEOM_CYLINDER &&
        geom.type != mjGEOM_CAPSULE) {
      TACTEX_THROW(where << ": hand geom " << (geom.name.empty() ? "(unnamed)" : geom.name)
                         << " must be a box, sphere, cylinder or capsule to be sampled");
    }
    geom.size =
        Eigen::Vector3d(m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]);
    geom.geom_in_link = PoseFromMujoco(m->geom_pos + 3 * g, m->geom_quat + 4 * g);
    geoms_of_link[link].push_back(geom);
  }
  return geoms_of_link;
}

}  // namespace

// The steps of HandModel::Load, in the order their checks run; each fills members of the
// model it builds.
class HandModel::Loader {
 public:
  Loader(const std::filesystem::path& mjcf_path, const mjModel* m)
      : m_(m),
        where_(mjcf_path.string()),
        ids_(FindElements(m, where_)),
        tree_(BuildLinkTree(m, where_, ids_)) {
    hand_.mjcf_path_ = mjcf_path;
  }

  HandModel Build() && {
    ReadBodies(JointDrives());
    CheckFingerJointsAndTips();
    ReadLimits();
    ReadSensors();
    SampleSurfaces();
    ReadGeoms();
    return std::move(hand_);
  }

 private:
  // The joint couplings: f2_spread on f1_spread, every finger's distal joint on its flexion
  // (the same coupling for all three).
  std::vector<Drive> JointDrives() {
    std::vector<Drive> drive_of_joint(m_->njnt);
    const std::filesystem::path& path = hand_.mjcf_path_;
    drive_of_joint[ids_.spread_joint[0]] = {0, 0.0, 1.0};
    const auto [spread2_offset, spread2_ratio] =
        LinearCoupling(m_, path, ids_.spread_joint[1], ids_.spread_joint[0]);
    drive_of_joint[ids_.spread_joint[1]] = {0, spread2_offset, spread2_ratio};
    for (int f = 0; f < kNumFingers; ++f) {
      const auto [offset, ratio] =
          LinearCoupling(m_, path, ids_.distal_joint[f], ids_.flex_joint[f]);
      if (f == 0) {
        hand_.distal_offset_rad_ = offset;
        hand_.distal_ratio_ = ratio;
      } else if (std::abs(offset - hand_.distal_offset_rad_) > 1e-9 ||
                 std::abs(ratio - hand_.distal_ratio_) > 1e-9) {
        TACTEX_THROW(where_ << ": every finger's distal coupling must be the same; f1 has "
                            << hand_.distal_offset_rad_ << " + " << hand_.distal_ratio_
                            << " * flex, " << FingerPrefix(f) << " has " << offset << " + " << ratio
                            << " * flex");
      }
      drive_of_joint[ids_.flex_joint[f]] = {1 + f, 0.0, 1.0};
      drive_of_joint[ids_.distal_joint[f]] = {1 + f, offset, ratio};
    }
    return drive_of_joint;
  }

  // Each link's name, finger, pose in its parent and hinge (at most one, a hand joint).
  void ReadBodies(const std::vector<Drive>& drive_of_joint) {
    for (size_t link = 0; link < tree_.body_of_link.size(); ++link) {
      const int b = tree_.body_of_link[link];
      hand_.links_.push_back({NameOf(m_, mjOBJ_BODY, b), tree_.finger_of_body[b]});
      KinematicBody body;
      if (link > 0) {
        body.parent = tree_.link_of_body[m_->body_parentid[b]];
        body.body_in_parent = PoseFromMujoco(m_->body_pos + 3 * b, m_->body_quat + 4 * b);
      }
      if (m_->body_jntnum[b] > 1) {
        TACTEX_THROW(where_ << ": body " << hand_.links_.back().name
                            << " has several joints; a hand link may have at most one hinge");
      }
      if (m_->body_jntnum[b] == 1) {
        const int j = m_->body_jntadr[b];
        if (m_->jnt_type[j] != mjJNT_HINGE || drive_of_joint[j].role < 0) {
          TACTEX_THROW(where_ << ": joint " << NameOf(m_, mjOBJ_JOINT, j) << " on body "
                              << hand_.links_.back().name
                              << " is not a hand joint (f1_spread, f2_spread, fi_flex, "
                                 "fi_distal)");
        }
        body.joint_role = drive_of_joint[j].role;
        body.joint_offset_rad = drive_of_joint[j].offset - m_->qpos0[m_->jnt_qposadr[j]];
        body.joint_ratio = drive_of_joint[j].ratio;
        body.joint_axis_in_body =
            Eigen::Vector3d(m_->jnt_axis[3 * j], m_->jnt_axis[3 * j + 1], m_->jnt_axis[3 * j + 2])
                .normalized();
        body.joint_pos_in_body =
            Eigen::Vector3d(m_->jnt_pos[3 * j], m_->jnt_pos[3 * j + 1], m_->jnt_pos[3 * j + 2]);
      }
      hand_.bodies_.push_back(body);
    }
  }

  // The finger joints inside the palm; each tip a jointless body carrying its site and geom.
  void CheckFingerJointsAndTips() const {
    for (int f = 0; f < kNumFingers; ++f) {
      for (int j : {ids_.flex_joint[f], ids_.distal_joint[f]}) {
        if (tree_.link_of_body[m_->jnt_bodyid[j]] < 0) {
          TACTEX_THROW(where_ << ": joint " << NameOf(m_, mjOBJ_JOINT, j)
                              << " must be inside body palm");
        }
      }
      const int tip = ids_.tip_body[f];
      if (m_->body_jntnum[tip] != 0 || tree_.link_of_body[tip] < 0) {
        TACTEX_THROW(where_ << ": body " << FingerPrefix(f)
                            << "tip must be a jointless body inside palm (its force/torque "
                               "sensor reads the tip alone)");
      }
      if (m_->site_bodyid[ids_.tip_site[f]] != tip || m_->geom_bodyid[ids_.tip_geom[f]] != tip) {
        TACTEX_THROW(where_ << ": site " << FingerPrefix(f) << "tip_site and geom "
                            << FingerPrefix(f) << "tip_geom must be on body " << FingerPrefix(f)
                            << "tip");
      }
    }
  }

  // The flexion and spread limits, in radians.
  void ReadLimits() {
    if (!m_->jnt_limited[ids_.flex_joint[0]] || !m_->jnt_limited[ids_.spread_joint[0]]) {
      TACTEX_THROW(where_ << ": joints f1_flex and f1_spread must have limits (limited=\"true\")");
    }
    hand_.max_flex_rad_ = m_->jnt_range[2 * ids_.flex_joint[0] + 1];
    hand_.max_spread_rad_ = m_->jnt_range[2 * ids_.spread_joint[0] + 1];
    if (hand_.max_flex_rad_ > 2 * std::numbers::pi ||
        hand_.max_spread_rad_ > 2 * std::numbers::pi) {
      TACTEX_THROW(where_ << ": joint ranges must be in radians (<compiler angle=\"radian\"/>); "
                             "f1_flex's upper limit reads "
                          << hand_.max_flex_rad_);
    }
  }

  bool SensorOnSite(const std::string& name, int type, int site) const {
    const int s = mj_name2id(m_, mjOBJ_SENSOR, name.c_str());
    return s >= 0 && m_->sensor_type[s] == type && m_->sensor_objtype[s] == mjOBJ_SITE &&
           m_->sensor_objid[s] == site;
  }

  // Sensors: fingertip sites and pad sites (each with a touch sensor of its name), in
  // MuJoCo's site order.
  void ReadSensors() {
    for (int site = 0; site < m_->nsite; ++site) {
      const int link = tree_.link_of_body[m_->site_bodyid[site]];
      if (link < 0) continue;
      const std::string name = NameOf(m_, mjOBJ_SITE, site);
      SensorInfo info;
      info.name = name;
      info.link = link;
      info.finger = hand_.links_[link].finger;
      info.site_in_link = PoseFromMujoco(m_->site_pos + 3 * site, m_->site_quat + 4 * site);
      const auto tip = std::find(ids_.tip_site.begin(), ids_.tip_site.end(), site);
      if (tip != ids_.tip_site.end()) {
        const int f = static_cast<int>(tip - ids_.tip_site.begin());
        const std::string p = FingerPrefix(f);
        if (!SensorOnSite(p + "tip_force", mjSENS_FORCE, site) ||
            !SensorOnSite(p + "tip_torque", mjSENS_TORQUE, site)) {
          TACTEX_THROW(where_ << ": sensors " << p << "tip_force and " << p
                              << "tip_torque must be <force> and <torque> on site " << name);
        }
        info.kind = SensorKind::kFingertip;
        tip_sensor_[f] = static_cast<int>(hand_.sensors_.size());
      } else if (EndsWith(name, "_pad")) {
        if (!SensorOnSite(name, mjSENS_TOUCH, site)) {
          TACTEX_THROW(where_ << ": pad site " << name << " needs a <touch name=\"" << name
                              << "\" site=\"" << name << "\"/> sensor");
        }
        if (m_->site_type[site] != mjGEOM_BOX) {
          TACTEX_THROW(where_ << ": pad site " << name << " must be a box (type=\"box\")");
        }
        info.kind = SensorKind::kPad;
        info.half_size_m = Eigen::Vector3d(m_->site_size[3 * site], m_->site_size[3 * site + 1],
                                           m_->site_size[3 * site + 2]);
      } else {
        continue;
      }
      hand_.sensors_.push_back(info);
    }
    for (int f = 0; f < kNumFingers; ++f) hand_.tip_sensor_[f] = tip_sensor_[f];
  }

  // Points over every link's surface, less those another geom of the same rigid group
  // covers (a link face under its pad), each assigned the sensor that would feel a contact
  // there: the link's fingertip, else the pad whose box the normal's ray meets.
  void SampleSurfaces() {
    const std::vector<std::vector<LinkGeom>> geoms_of_link =
        GeomsOfLinks(m_, where_, tree_, hand_.links_.size());
    // A link with no joint moves with its parent, and geoms of such a rigid group can cover
    // each other's surfaces.
    const int num_links = static_cast<int>(hand_.links_.size());
    std::vector<Eigen::Isometry3d> link_in_group(num_links, Eigen::Isometry3d::Identity());
    std::vector<int> group(num_links);
    for (int link = 0; link < num_links; ++link) {
      const KinematicBody& body = hand_.bodies_[link];
      if (body.parent >= 0 && body.joint_role < 0) {
        group[link] = group[body.parent];
        link_in_group[link] = link_in_group[body.parent] * body.body_in_parent;
      } else {
        group[link] = link;
      }
    }

    for (int link = 0; link < num_links; ++link) {
      int fingertip = -1;
      for (int f = 0; f < kNumFingers; ++f) {
        if (hand_.sensors_[tip_sensor_[f]].link == link) fingertip = tip_sensor_[f];
      }
      for (const LinkGeom& geom : geoms_of_link[link]) {
        for (const PointNormal& local : SamplePrimitive(geom, hand_.sample_spacing_m_)) {
          const Eigen::Vector3d point = geom.geom_in_link * local.point;
          const Eigen::Vector3d normal = geom.geom_in_link.linear() * local.normal;
          // Covered by another geom of the same rigid group?
          const Eigen::Vector3d probe_in_group =
              link_in_group[link] * (point + kCoverProbeM * normal);
          bool covered = false;
          for (int other = 0; other < num_links && !covered; ++other) {
            if (group[other] != group[link]) continue;
            for (const LinkGeom& cover : geoms_of_link[other]) {
              if (other == link && &cover == &geom) continue;
              const Eigen::Isometry3d cover_in_group = link_in_group[other] * cover.geom_in_link;
              if (InsidePrimitive(cover, cover_in_group.inverse() * probe_in_group)) {
                covered = true;
                break;
              }
            }
          }
          if (covered) continue;
          SurfaceSample sample;
          sample.link = link;
          sample.point_in_link = point;
          sample.normal_in_link = normal;
          sample.sensor = fingertip;
          for (int s = 0; s < static_cast<int>(hand_.sensors_.size()) && sample.sensor < 0; ++s) {
            const SensorInfo& pad = hand_.sensors_[s];
            if (pad.kind != SensorKind::kPad || pad.link != link) continue;
            const Eigen::Isometry3d link_in_site = pad.site_in_link.inverse();
            if (RayHitsBox(link_in_site * point, link_in_site.linear() * normal, pad.half_size_m)) {
              sample.sensor = s;
            }
          }
          hand_.samples_.push_back(sample);
        }
      }
    }
  }

  // Every geom of the links, as the viewer draws them (SampleSurfaces has checked that each
  // is a primitive it can sample).
  void ReadGeoms() {
    for (int g = 0; g < m_->ngeom; ++g) {
      const int link = tree_.link_of_body[m_->geom_bodyid[g]];
      if (link < 0) continue;
      HandGeom geom;
      geom.name = NameOf(m_, mjOBJ_GEOM, g);
      geom.link = link;
      switch (m_->geom_type[g]) {
        case mjGEOM_BOX:
          geom.shape = GeomShape::kBox;
          break;
        case mjGEOM_SPHERE:
          geom.shape = GeomShape::kSphere;
          break;
        case mjGEOM_CYLINDER:
          geom.shape = GeomShape::kCylinder;
          break;
        case mjGEOM_CAPSULE:
          geom.shape = GeomShape::kCapsule;
          break;
        default:
          TACTEX_CHECK(false);  // Rejected by GeomsOfLinks.
      }
      geom.size =
          Eigen::Vector3d(m_->geom_size[3 * g], m_->geom_size[3 * g + 1], m_->geom_size[3 * g + 2]);
      geom.geom_in_link = PoseFromMujoco(m_->geom_pos + 3 * g, m_->geom_quat + 4 * g);
      for (int k = 0; k < 4; ++k) geom.rgba[k] = m_->geom_rgba[4 * g + k];
      hand_.geoms_.push_back(geom);
    }
  }

  const mjModel* m_;
  std::string where_;
  HandElements ids_;
  LinkTree tree_;
  std::array<int, kNumFingers> tip_sensor_{};
  HandModel hand_;
};

HandModel HandModel::LoadDefault() { return LoadFromDataDir(SourceDataDir()); }

HandModel HandModel::LoadFromDataDir(const std::filesystem::path& data_dir) {
  return Load(data_dir / "hands" / "bh280.xml");
}

HandModel HandModel::Load(const std::filesystem::path& mjcf_path) {
  const ModelPtr model = CompileMjcf(mjcf_path);
  return Loader(mjcf_path, model.get()).Build();
}

std::vector<Eigen::Isometry3d> HandModel::LinkPoses(const HandConfiguration& config) const {
  if (!config.hand_in_world.matrix().allFinite() || !std::isfinite(config.spread_rad) ||
      !std::all_of(config.flex_rad.begin(), config.flex_rad.end(),
                   [](double q) { return std::isfinite(q); })) {
    TACTEX_THROW("HandModel::LinkPoses: the hand configuration must be finite");
  }
  std::vector<Eigen::Isometry3d> poses(bodies_.size());
  for (size_t link = 0; link < bodies_.size(); ++link) {
    const KinematicBody& body = bodies_[link];
    if (body.parent < 0) {
      poses[link] = config.hand_in_world;
      continue;
    }
    Eigen::Isometry3d pose = poses[body.parent] * body.body_in_parent;
    if (body.joint_role >= 0) {
      const double value =
          body.joint_role == 0 ? config.spread_rad : config.flex_rad[body.joint_role - 1];
      const double angle = body.joint_offset_rad + body.joint_ratio * value;
      // MuJoCo's hinge: a rotation about the axis through the joint's anchor.
      pose = pose * Eigen::Translation3d(body.joint_pos_in_body) *
             Eigen::AngleAxisd(angle, body.joint_axis_in_body) *
             Eigen::Translation3d(-body.joint_pos_in_body);
    }
    poses[link] = pose;
  }
  return poses;
}

double HandModel::DistalAngle(double flex_rad) const {
  return distal_offset_rad_ + distal_ratio_ * flex_rad;
}

Eigen::Vector3d HandModel::FingertipPosition(const HandConfiguration& config, Finger finger) const {
  const SensorInfo& tip = sensors_[tip_sensor_[static_cast<int>(finger)]];
  return LinkPoses(config)[tip.link] * tip.site_in_link.translation();
}

int HandModel::LinkIndex(const std::string& name) const {
  for (size_t i = 0; i < links_.size(); ++i) {
    if (links_[i].name == name) return static_cast<int>(i);
  }
  std::ostringstream names;
  for (size_t i = 0; i < links_.size(); ++i) names << (i ? ", " : "") << links_[i].name;
  TACTEX_THROW("hand " << mjcf_path_.string() << " has no link named '" << name
                       << "'; links: " << names.str());
}

int HandModel::SensorIndex(const std::string& name) const {
  for (size_t i = 0; i < sensors_.size(); ++i) {
    if (sensors_[i].name == name) return static_cast<int>(i);
  }
  std::ostringstream names;
  for (size_t i = 0; i < sensors_.size(); ++i) names << (i ? ", " : "") << sensors_[i].name;
  TACTEX_THROW("hand " << mjcf_path_.string() << " has no sensor named '" << name
                       << "'; sensors: " << names.str());
}

}  // namespace tactex::model
