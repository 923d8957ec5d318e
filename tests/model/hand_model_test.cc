#include "tactex/model/hand_model.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <set>
#include <sstream>
#include <string>

#include "tactex/common/error.h"
#include "testing/expect_throws_message.h"

namespace tactex::model {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// The dimensions data/hands/bh280.xml is built with (the numbers the tests work out by hand).
// Knuckle origins in the hand frame; finger 3's knuckle frame is turned by π about z.
const Eigen::Vector3d kKnuckle1(0.025, 0.0, 0.003);
const Eigen::Vector3d kKnuckle2(-0.025, 0.0, 0.003);
const Eigen::Vector3d kKnuckle3(0.0, 0.0, 0.003);
constexpr double kKnuckleLengthM = 0.05;  // spread axis to flex axis, along -y of the knuckle
constexpr double kFlexHeightM = 0.03;     // flex axis above the knuckle origin
constexpr double kMedialLengthM = 0.07;   // flex axis to distal axis
constexpr double kDistalToTipM = 0.045;   // distal axis to the tip site (cylinder axis)
constexpr double kDistalOffsetRad = 0.0;  // straight fingertips at zero flexion
constexpr double kDistalRatio = 0.333333;

std::filesystem::path HandPath() {
  return std::filesystem::path(TACTEX_DATA_DIR) / "hands" / "bh280.xml";
}

const HandModel& Hand() {
  static const HandModel* hand = new HandModel(HandModel::Load(HandPath()));
  return *hand;
}

// Tip site in the knuckle frame: the finger lies in the knuckle's y-z plane and flexes
// toward +y; the medial link points along (0, sin φ, cos φ), the distal along
// (0, sin(φ + δ), cos(φ + δ)) with δ = φ / 3.
Eigen::Vector3d TipInKnuckle(double flex_rad) {
  const double distal = kDistalOffsetRad + kDistalRatio * flex_rad;
  return Eigen::Vector3d(0.0,
                         -kKnuckleLengthM + kMedialLengthM * std::sin(flex_rad) +
                             kDistalToTipM * std::sin(flex_rad + distal),
                         kFlexHeightM + kMedialLengthM * std::cos(flex_rad) +
                             kDistalToTipM * std::cos(flex_rad + distal));
}

Eigen::Matrix3d Rz(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).matrix();
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

ModelPtr LoadMujoco(const std::filesystem::path& path) {
  char error[1024] = "";
  ModelPtr m(mj_loadXML(path.string().c_str(), nullptr, error, sizeof(error)));
  EXPECT_TRUE(m) << error;
  return m;
}

// The pose MuJoCo computed for body `b` (after mj_kinematics or a step).
Eigen::Isometry3d MujocoBodyPose(const mjData* d, int b) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]);
  pose.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * b);
  return pose;
}

// Puts hand_base (and so the palm, identity in it) at `hand_in_world` through the free joint
// hand_free: qpos is the position, then the quaternion w, x, y, z.
void SetHandFree(const mjModel* m, mjData* d, const Eigen::Isometry3d& hand_in_world) {
  const int j = mj_name2id(m, mjOBJ_JOINT, "hand_free");
  ASSERT_GE(j, 0);
  ASSERT_EQ(m->jnt_type[j], mjJNT_FREE);
  mjtNum* qpos = d->qpos + m->jnt_qposadr[j];
  const Eigen::Quaterniond q(hand_in_world.linear());
  for (int i = 0; i < 3; ++i) qpos[i] = hand_in_world.translation()[i];
  qpos[3] = q.w();
  qpos[4] = q.x();
  qpos[5] = q.y();
  qpos[6] = q.z();
}

// A file in the temp directory, removed when it goes out of scope.
class TempFile {
 public:
  TempFile(const std::string& name, const std::string& text)
      : path_(std::filesystem::temp_directory_path() /
              ("tactex_hand_test_" + std::to_string(::getpid()) + "_" + name)) {
    std::ofstream(path_) << text;
  }
  ~TempFile() { std::filesystem::remove(path_); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// ---------------------------------------------------------------------------------------
// Kinematics

TEST(HandModelTest, FingertipsAtZeroFlexAndSpreadMatchTheLinkLengths) {
  const HandModel& hand = Hand();
  HandConfiguration config;
  // φ = 0, δ = 0 (the finger straight along +z): tip at y = -0.05 + 0.07 sin 0 + 0.045 sin 0
  // = -0.05, z = 0.003 + 0.03 + 0.07 + 0.045 = 0.148 (finger 3 mirrored in y).
  const Eigen::Vector3d expected1(0.025, -0.05, 0.148);
  EXPECT_TRUE(TipInKnuckle(0.0).isApprox(Eigen::Vector3d(0, -0.05, 0.145), 1e-5));
  EXPECT_TRUE(hand.FingertipPosition(config, Finger::kFinger1).isApprox(expected1, 1e-5))
      << hand.FingertipPosition(config, Finger::kFinger1).transpose();
  EXPECT_TRUE(hand.FingertipPosition(config, Finger::kFinger2)
                  .isApprox(Eigen::Vector3d(-0.025, -0.05, 0.148), 1e-5));
  EXPECT_TRUE(hand.FingertipPosition(config, Finger::kFinger3)
                  .isApprox(Eigen::Vector3d(0.0, 0.05, 0.148), 1e-5));
}

TEST(HandModelTest, AtNinetyDegreeSpreadFingersOneAndTwoFaceEachOtherAcrossX) {
  const HandModel& hand = Hand();
  HandConfiguration config;
  config.spread_rad = 90 * kDeg;
  config.flex_rad = {90 * kDeg, 90 * kDeg, 0.0};
  // φ = 90°, δ = 30°: in the knuckle frame y = -0.05 + 0.07 + 0.045 sin 120° = 0.058971,
  // z = 0.03 + 0.045 cos 120° = 0.0075. Finger 1 turns by +90° about z (knuckle -y →
  // hand +x, flexing toward -x), finger 2 by -90°: finger 1's tip is at
  // x = 0.025 - 0.058971 = -0.033971, z = 0.003 + 0.0075 = 0.0105.
  const Eigen::Vector3d tip = TipInKnuckle(90 * kDeg);
  EXPECT_NEAR(tip.y(), 0.058971, 1e-5);
  EXPECT_NEAR(tip.z(), 0.0075, 1e-5);
  const Eigen::Vector3d expected1 = kKnuckle1 + Rz(90 * kDeg) * tip;
  const Eigen::Vector3d expected2 = kKnuckle2 + Rz(-90 * kDeg) * tip;
  EXPECT_TRUE(expected1.isApprox(Eigen::Vector3d(-0.033971, 0.0, 0.0105), 1e-4));
  EXPECT_TRUE(hand.FingertipPosition(config, Finger::kFinger1).isApprox(expected1, 1e-5))
      << hand.FingertipPosition(config, Finger::kFinger1).transpose();
  EXPECT_TRUE(hand.FingertipPosition(config, Finger::kFinger2).isApprox(expected2, 1e-5))
      << hand.FingertipPosition(config, Finger::kFinger2).transpose();

  // Open (flex 0) at spread 90°, the medial links face each other: finger 1's inner pad
  // normal is -x, finger 2's +x.
  config.flex_rad = {0.0, 0.0, 0.0};
  const std::vector<Eigen::Isometry3d> poses = hand.LinkPoses(config);
  const auto pad_normal = [&](const std::string& name) -> Eigen::Vector3d {
    const SensorInfo& pad = hand.sensors()[hand.SensorIndex(name)];
    return (poses[pad.link] * pad.site_in_link).linear().col(2);
  };
  EXPECT_TRUE(pad_normal("f1_medial_pad").isApprox(-Eigen::Vector3d::UnitX(), 1e-9));
  EXPECT_TRUE(pad_normal("f2_medial_pad").isApprox(Eigen::Vector3d::UnitX(), 1e-9));
}

TEST(HandModelTest, FingerThreeAtFortyFiveDegreesFlexesTowardMinusY) {
  const HandModel& hand = Hand();
  HandConfiguration config;
  config.flex_rad = {0.0, 0.0, 45 * kDeg};
  // φ = 45°, δ = 15°: knuckle frame y = -0.05 + 0.07 sin 45° + 0.045 sin 60° = 0.038469,
  // z = 0.03 + 0.07 cos 45° + 0.045 cos 60° = 0.101997; turned by π about z.
  const Eigen::Vector3d expected(0.0, -0.038469, 0.003 + 0.101997);
  EXPECT_TRUE((kKnuckle3 + Rz(kPi) * TipInKnuckle(45 * kDeg)).isApprox(expected, 1e-5));
  EXPECT_TRUE(hand.FingertipPosition(config, Finger::kFinger3).isApprox(expected, 1e-5))
      << hand.FingertipPosition(config, Finger::kFinger3).transpose();
  // The other fingers did not move.
  EXPECT_TRUE(hand.FingertipPosition(config, Finger::kFinger1)
                  .isApprox(Eigen::Vector3d(0.025, -0.05, 0.148), 1e-5));
}

TEST(HandModelTest, DistalJointFollowsTheCoupling) {
  const HandModel& hand = Hand();
  EXPECT_NEAR(hand.DistalAngle(0.0), 0.0, 1e-5);  // straight fingertips when open
  EXPECT_NEAR(hand.DistalAngle(90 * kDeg), 30 * kDeg, 1e-5);
  EXPECT_NEAR(hand.DistalAngle(140 * kDeg), 140.0 / 3 * kDeg, 1e-5);
  EXPECT_NEAR(hand.max_flex_rad(), 140 * kDeg, 1e-6);
  EXPECT_NEAR(hand.max_spread_rad(), kPi, 1e-6);

  // The distal link's pose relative to the medial link turns by exactly DistalAngle.
  HandConfiguration config;
  config.flex_rad = {60 * kDeg, 0.0, 0.0};
  const std::vector<Eigen::Isometry3d> poses = hand.LinkPoses(config);
  const Eigen::Isometry3d distal_in_medial =
      poses[hand.LinkIndex("f1_medial")].inverse() * poses[hand.LinkIndex("f1_distal")];
  EXPECT_NEAR(Eigen::AngleAxisd(distal_in_medial.linear()).angle(), 60 * kDeg / 3, 1e-5);
  EXPECT_TRUE(distal_in_medial.translation().isApprox(Eigen::Vector3d(0, 0, kMedialLengthM), 1e-9));
}

TEST(HandModelTest, LinkPosesFollowTheHandInWorld) {
  const HandModel& hand = Hand();
  HandConfiguration config;
  config.spread_rad = 0.4;
  config.flex_rad = {0.3, 1.0, 0.7};
  const std::vector<Eigen::Isometry3d> in_hand = hand.LinkPoses(config);
  config.hand_in_world = Eigen::Translation3d(0.1, 0.2, 0.3) *
                         Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()) *
                         Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY());
  const std::vector<Eigen::Isometry3d> in_world = hand.LinkPoses(config);
  ASSERT_EQ(in_world.size(), hand.links().size());
  EXPECT_TRUE(in_world[hand.LinkIndex("palm")].isApprox(config.hand_in_world, 1e-12));
  for (size_t i = 0; i < in_world.size(); ++i) {
    EXPECT_TRUE(in_world[i].isApprox(config.hand_in_world * in_hand[i], 1e-9))
        << hand.links()[i].name;
  }

  // Finger 3 at zero flexion with the hand at T(0.1, 0.2, 0.3) Rz(90°): the tip (0, 0.05,
  // 0.148) in the hand goes to (0.1 - 0.05, 0.2, 0.3 + 0.148).
  HandConfiguration turned;
  turned.hand_in_world =
      Eigen::Translation3d(0.1, 0.2, 0.3) * Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ());
  EXPECT_TRUE(hand.FingertipPosition(turned, Finger::kFinger3)
                  .isApprox(Eigen::Vector3d(0.05, 0.2, 0.448), 1e-5));
}

TEST(HandModelTest, LinkPosesAgreeWithMujocoKinematics) {
  const HandModel& hand = Hand();
  ModelPtr m = LoadMujoco(HandPath());
  ASSERT_TRUE(m);
  DataPtr d(mj_makeData(m.get()));
  HandConfiguration config;
  config.spread_rad = 1.1;
  config.flex_rad = {0.5, 1.3, 2.0};
  const auto set = [&](const std::string& joint, double value) {
    const int j = mj_name2id(m.get(), mjOBJ_JOINT, joint.c_str());
    ASSERT_GE(j, 0) << joint;
    d->qpos[m->jnt_qposadr[j]] = value;
  };
  set("f1_spread", config.spread_rad);
  set("f2_spread", config.spread_rad);  // the MJCF's coupling: f2_spread = f1_spread
  for (int f = 0; f < kNumFingers; ++f) {
    const std::string p = "f" + std::to_string(f + 1) + "_";
    set(p + "flex", config.flex_rad[f]);
    set(p + "distal", kDistalOffsetRad + kDistalRatio * config.flex_rad[f]);
  }

  // A general pose, and a side grasp (the hand's x axis vertical, where an Euler-angle arm
  // would be singular).
  const Eigen::Isometry3d hand_in_world[2] = {
      Eigen::Translation3d(0.12, -0.05, 0.31) *
          Eigen::AngleAxisd(0.9, Eigen::Vector3d(1.0, 2.0, -0.5).normalized()),
      Eigen::Translation3d(-0.2, 0.1, 0.05) *
          Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())};
  EXPECT_TRUE(hand_in_world[1].linear().col(0).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  for (const Eigen::Isometry3d& pose : hand_in_world) {
    config.hand_in_world = pose;
    ASSERT_NO_FATAL_FAILURE(SetHandFree(m.get(), d.get(), pose));
    mj_kinematics(m.get(), d.get());

    const std::vector<Eigen::Isometry3d> poses = hand.LinkPoses(config);
    for (size_t i = 0; i < poses.size(); ++i) {
      const int b = mj_name2id(m.get(), mjOBJ_BODY, hand.links()[i].name.c_str());
      ASSERT_GE(b, 0);
      const Eigen::Isometry3d sim = MujocoBodyPose(d.get(), b);
      EXPECT_TRUE(poses[i].translation().isApprox(sim.translation(), 1e-5)) << hand.links()[i].name;
      EXPECT_TRUE(poses[i].linear().isApprox(sim.linear(), 1e-5)) << hand.links()[i].name;
    }
  }
}

TEST(HandModelTest, LinksAreThePalmAndEveryBodyBelowIt) {
  const HandModel& hand = Hand();
  ASSERT_EQ(hand.links().size(), 1u + 3 * 4);
  EXPECT_EQ(hand.links()[0].name, "palm");
  EXPECT_EQ(hand.links()[0].finger, -1);
  for (int f = 0; f < kNumFingers; ++f) {
    for (const char* part : {"knuckle", "medial", "distal", "tip"}) {
      const std::string name = "f" + std::to_string(f + 1) + "_" + part;
      EXPECT_EQ(hand.links()[hand.LinkIndex(name)].finger, f) << name;
    }
  }
  EXPECT_THROWS_MESSAGE(hand.LinkIndex("f4_tip"), Error, "no link named 'f4_tip'");
  EXPECT_THROWS_MESSAGE(hand.SensorIndex("f1_knuckle_pad"), Error,
                        "no sensor named 'f1_knuckle_pad'");
}

// ---------------------------------------------------------------------------------------
// Sensors and surface samples

TEST(HandModelTest, SensorsAreThreeFingertipsAndSevenPads) {
  const HandModel& hand = Hand();
  ASSERT_EQ(hand.sensors().size(), 10u);
  int fingertips = 0;
  for (const SensorInfo& s : hand.sensors()) {
    if (s.kind == SensorKind::kFingertip) {
      ++fingertips;
      EXPECT_EQ(hand.links()[s.link].name, s.name.substr(0, 3) + "tip") << s.name;
    } else {
      EXPECT_GT(s.half_size_m.minCoeff(), 0.0) << s.name;
    }
  }
  EXPECT_EQ(fingertips, 3);
  for (const char* name :
       {"palm_pad", "f1_medial_pad", "f1_distal_pad", "f2_medial_pad", "f2_distal_pad",
        "f3_medial_pad", "f3_distal_pad", "f1_tip_site", "f2_tip_site", "f3_tip_site"}) {
    EXPECT_NO_THROW(hand.SensorIndex(name)) << name;
  }
  const SensorInfo& palm = hand.sensors()[hand.SensorIndex("palm_pad")];
  EXPECT_EQ(palm.link, 0);
  EXPECT_EQ(palm.finger, -1);
  EXPECT_TRUE(palm.site_in_link.linear().col(2).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  // A pad's +z is its outward normal: the inner face of the link, +y of the link frame.
  for (const char* name : {"f1_medial_pad", "f2_distal_pad", "f3_medial_pad"}) {
    const SensorInfo& pad = hand.sensors()[hand.SensorIndex(name)];
    EXPECT_TRUE(pad.site_in_link.linear().col(2).isApprox(Eigen::Vector3d::UnitY(), 1e-9)) << name;
  }
  EXPECT_EQ(hand.sensors()[hand.SensorIndex("f2_medial_pad")].finger, 1);
}

// Whether `p` with normal `n` (geom frame) lies on the primitive's surface with the
// outward normal there.
bool OnSurface(int type, const Eigen::Vector3d& size, const Eigen::Vector3d& p,
               const Eigen::Vector3d& n) {
  constexpr double kTol = 1e-9;
  if (type == mjGEOM_BOX) {
    if ((p.cwiseAbs() - size).maxCoeff() > kTol) return false;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(std::abs(p[k]) - size[k]) < kTol &&
          n.isApprox(std::copysign(1.0, p[k]) * Eigen::Vector3d::Unit(k), 1e-9)) {
        return true;
      }
    }
    return false;
  }
  if (type == mjGEOM_CYLINDER) {
    const double r = p.head<2>().norm();
    if (r > size.x() + kTol || std::abs(p.z()) > size.y() + kTol) return false;
    if (std::abs(r - size.x()) < kTol &&
        n.isApprox(Eigen::Vector3d(p.x() / r, p.y() / r, 0.0), 1e-9)) {
      return true;
    }
    return std::abs(std::abs(p.z()) - size.y()) < kTol &&
           n.isApprox(Eigen::Vector3d(0, 0, std::copysign(1.0, p.z())), 1e-9);
  }
  ADD_FAILURE() << "the shipped hand has only boxes and cylinders, got geom type " << type;
  return false;
}

TEST(HandModelTest, SurfaceSamplesCoverEveryLinkAndLieOnItsGeoms) {
  const HandModel& hand = Hand();
  ModelPtr m = LoadMujoco(HandPath());
  ASSERT_TRUE(m);
  EXPECT_DOUBLE_EQ(hand.sample_spacing_m(), 0.005);
  std::vector<int> count(hand.links().size(), 0);
  for (const SurfaceSample& s : hand.surface_samples()) {
    ASSERT_GE(s.link, 0);
    ASSERT_LT(s.link, static_cast<int>(hand.links().size()));
    ++count[s.link];
    EXPECT_NEAR(s.normal_in_link.norm(), 1.0, 1e-12);
    // The geoms of the link's body, as MuJoCo compiled them.
    const int body = mj_name2id(m.get(), mjOBJ_BODY, hand.links()[s.link].name.c_str());
    bool on_some_geom = false;
    for (int g = 0; g < m->ngeom && !on_some_geom; ++g) {
      if (m->geom_bodyid[g] != body) continue;
      const Eigen::Quaterniond q(m->geom_quat[4 * g], m->geom_quat[4 * g + 1],
                                 m->geom_quat[4 * g + 2], m->geom_quat[4 * g + 3]);
      const Eigen::Vector3d pos(m->geom_pos[3 * g], m->geom_pos[3 * g + 1], m->geom_pos[3 * g + 2]);
      const Eigen::Vector3d size(m->geom_size[3 * g], m->geom_size[3 * g + 1],
                                 m->geom_size[3 * g + 2]);
      on_some_geom = OnSurface(m->geom_type[g], size, q.inverse() * (s.point_in_link - pos),
                               q.inverse() * s.normal_in_link);
    }
    EXPECT_TRUE(on_some_geom) << hand.links()[s.link].name << " " << s.point_in_link.transpose();
  }
  for (size_t i = 0; i < count.size(); ++i) {
    EXPECT_GE(count[i], 20) << hand.links()[i].name;
  }
  // About 5 mm apart: the palm cylinder (r 44.5 mm, 75 mm deep) has ~ 32,000 mm² of surface.
  EXPECT_GT(count[0], 1000);
  EXPECT_LT(count[0], 2500);
}

TEST(HandModelTest, GeomsAreTheMjcfsWithTheirLinksShapesAndPlaces) {
  const HandModel& hand = Hand();
  ModelPtr m = LoadMujoco(HandPath());
  ASSERT_TRUE(m);
  // Every geom of the hand's bodies, none left out (the MJCF has geoms on hand bodies only).
  ASSERT_EQ(static_cast<int>(hand.geoms().size()), m->ngeom);
  const auto find = [&](const std::string& name) -> const HandGeom& {
    const auto it = std::find_if(hand.geoms().begin(), hand.geoms().end(),
                                 [&](const HandGeom& g) { return g.name == name; });
    EXPECT_NE(it, hand.geoms().end()) << name;
    return *it;
  };
  // The palm: a cylinder of radius 44.5 mm, 75 mm deep, behind the palm's front face.
  const HandGeom& palm = find("palm_geom");
  EXPECT_EQ(palm.link, hand.LinkIndex("palm"));
  EXPECT_EQ(palm.shape, GeomShape::kCylinder);
  EXPECT_NEAR(palm.size.x(), 0.0445, 1e-12);
  EXPECT_NEAR(palm.size.y(), 0.0375, 1e-12);
  EXPECT_TRUE(palm.geom_in_link.translation().isApprox(Eigen::Vector3d(0, 0, -0.0375), 1e-12));
  // A fingertip: fromto along the link's x axis, so the cylinder's z is the link's x.
  const HandGeom& tip = find("f2_tip_geom");
  EXPECT_EQ(tip.link, hand.LinkIndex("f2_tip"));
  EXPECT_EQ(tip.shape, GeomShape::kCylinder);
  EXPECT_NEAR(tip.size.x(), 0.011, 1e-12);
  EXPECT_NEAR(std::abs((tip.geom_in_link.linear() * Eigen::Vector3d::UnitZ()).x()), 1.0, 1e-9);
  // A pad: a box of the pad class's colour.
  const HandGeom& pad = find("f3_medial_pad_geom");
  EXPECT_EQ(pad.link, hand.LinkIndex("f3_medial"));
  EXPECT_EQ(pad.shape, GeomShape::kBox);
  EXPECT_FLOAT_EQ(pad.rgba[0], 0.2f);
  EXPECT_FLOAT_EQ(pad.rgba[3], 1.0f);
}

TEST(HandModelTest, BacksOfLinksAndKnucklesCarryNoSensor) {
  const HandModel& hand = Hand();
  std::set<int> inner_sensors;
  for (const SurfaceSample& s : hand.surface_samples()) {
    const std::string& link = hand.links()[s.link].name;
    const bool medial_or_distal =
        link.find("medial") != std::string::npos || link.find("distal") != std::string::npos;
    if (link.find("knuckle") != std::string::npos) {
      EXPECT_EQ(s.sensor, -1) << link << " " << s.point_in_link.transpose();
    } else if (link.find("tip") != std::string::npos) {
      EXPECT_EQ(s.sensor, hand.SensorIndex(link.substr(0, 3) + "tip_site")) << link;
    } else if (medial_or_distal && s.normal_in_link.y() < -0.5) {
      // The back of the link: the side away from the object when the finger closes.
      EXPECT_EQ(s.sensor, -1) << link << " " << s.point_in_link.transpose();
    } else if (medial_or_distal && s.normal_in_link.y() > 0.99 &&
               std::abs(s.point_in_link.x()) < 0.008 && s.point_in_link.z() > 0.015 &&
               s.point_in_link.z() < 0.03) {
      // The middle of the inner face: under the pad.
      EXPECT_EQ(s.sensor, hand.SensorIndex(link + "_pad"))
          << link << " " << s.point_in_link.transpose();
      inner_sensors.insert(s.sensor);
    } else if (link == "palm" &&
               (s.normal_in_link.z() < -0.99 || s.point_in_link.head<2>().norm() > 0.0445 - 1e-9)) {
      EXPECT_EQ(s.sensor, -1) << "palm back or side " << s.point_in_link.transpose();
    } else if (link == "palm" && s.point_in_link.head<2>().norm() < 0.02) {
      EXPECT_EQ(s.sensor, hand.SensorIndex("palm_pad")) << s.point_in_link.transpose();
      inner_sensors.insert(s.sensor);
    } else if (link == "palm" && s.point_in_link.head<2>().norm() > 0.038) {
      EXPECT_EQ(s.sensor, -1) << "palm rim " << s.point_in_link.transpose();
    }
  }
  EXPECT_EQ(inner_sensors.size(), 7u);  // the palm pad and all six finger pads were met
}

// ---------------------------------------------------------------------------------------
// Bad input

TEST(HandModelTest, LoadOfAMissingFileThrows) {
  EXPECT_THROWS_MESSAGE(HandModel::Load("/nonexistent/tactex/bh280.xml"), Error,
                        "hand MJCF not found: /nonexistent/tactex/bh280.xml");
}

TEST(HandModelTest, LoadOfAMalformedMjcfThrows) {
  const TempFile broken("broken.xml", "<mujoco model=\"x\"><worldbody><body name=\"palm\">");
  EXPECT_THROWS_MESSAGE(
      HandModel::Load(broken.path()), Error,
      broken.path().string() + ": MuJoCo could not load the hand: XML parse error");
  const TempFile bad_attr(
      "bad_attr.xml",
      "<mujoco><worldbody><geom type=\"box\" size=\"a b c\"/></worldbody></mujoco>");
  EXPECT_THROWS_MESSAGE(HandModel::Load(bad_attr.path()), Error,
                        bad_attr.path().string() + ": MuJoCo could not load the hand",
                        "problem reading attribute 'size'");
}

TEST(HandModelTest, LoadOfAnMjcfWithoutTheHandsNamesSaysWhichAreMissing) {
  const TempFile lacking("lacking.xml", R"(<mujoco><worldbody>
      <body name="hand_base">
        <body name="palm"><geom type="box" size="0.01 0.01 0.01"/></body></body>
    </worldbody></mujoco>)");
  // Every missing name, and not palm, which is there.
  EXPECT_THROWS_MESSAGE(
      HandModel::Load(lacking.path()), Error,
      testing::StartsWith(lacking.path().string() + ": the hand lacks required MJCF names: "),
      "hand_free", "f3_tip_site", "spread_act", testing::Regex("^((?!palm).)*$"));
}

// The shipped hand with its free joint's element replaced by `joint` (MJCF text).
std::string ShippedHandWithHandJoint(const std::string& joint) {
  std::ifstream in(HandPath());
  std::stringstream text;
  text << in.rdbuf();
  std::string xml = text.str();
  const std::string free = "<freejoint name=\"hand_free\"/>";
  const size_t at = xml.find(free);
  EXPECT_NE(at, std::string::npos) << "bh280.xml has no " << free;
  if (at != std::string::npos) xml.replace(at, free.size(), joint);
  return xml;
}

TEST(HandModelTest, LoadOfAHandWhoseHandFreeIsNotAFreeJointThrows) {
  const TempFile ball("ball.xml",
                      ShippedHandWithHandJoint("<joint name=\"hand_free\" type=\"ball\"/>"));
  EXPECT_THROWS_MESSAGE(HandModel::Load(ball.path()), Error,
                        ball.path().string() + ": joint hand_free must be a free joint");
  // The same file with the free joint back in loads: the failure above is the joint's type.
  const TempFile free("free.xml", ShippedHandWithHandJoint("<freejoint name=\"hand_free\"/>"));
  EXPECT_NO_THROW(HandModel::Load(free.path()));
}

TEST(HandModelTest, LoadDefaultReadsTheShippedHand) {
  const HandModel hand = HandModel::LoadDefault();
  EXPECT_EQ(hand.mjcf_path().filename(), "bh280.xml");
  EXPECT_EQ(hand.links().size(), Hand().links().size());
}

// ---------------------------------------------------------------------------------------
// The MJCF under MuJoCo's physics

// One physics step with the hand's weight cancelled, as the simulator does it.
void StepCompensated(const mjModel* m, mjData* d) {
  mj_step1(m, d);
  for (int i = 0; i < m->nv; ++i) d->qfrc_applied[i] = d->qfrc_bias[i];
  mj_step2(m, d);
}

class HandPhysicsTest : public ::testing::Test {
 protected:
  void Load(const std::filesystem::path& path) {
    m_ = LoadMujoco(path);
    ASSERT_TRUE(m_);
    m_->opt.timestep = 0.002;
    d_.reset(mj_makeData(m_.get()));
    // Start on the coupling.
    for (int f = 1; f <= 3; ++f) Qpos("f" + std::to_string(f) + "_distal") = kDistalOffsetRad;
  }
  mjtNum& Qpos(const std::string& joint) {
    const int j = mj_name2id(m_.get(), mjOBJ_JOINT, joint.c_str());
    EXPECT_GE(j, 0) << joint;
    return d_->qpos[m_->jnt_qposadr[std::max(j, 0)]];
  }
  mjtNum& Ctrl(const std::string& actuator) {
    const int a = mj_name2id(m_.get(), mjOBJ_ACTUATOR, actuator.c_str());
    EXPECT_GE(a, 0) << actuator;
    return d_->ctrl[std::max(a, 0)];
  }
  double Touch(const std::string& sensor) {
    const int s = mj_name2id(m_.get(), mjOBJ_SENSOR, sensor.c_str());
    EXPECT_GE(s, 0) << sensor;
    return d_->sensordata[m_->sensor_adr[std::max(s, 0)]];
  }
  // The y coordinate of the mocap body "anchor" of a scene from SceneWithBox.
  mjtNum& AnchorY() {
    const int b = mj_name2id(m_.get(), mjOBJ_BODY, "anchor");
    EXPECT_GE(b, 0) << "anchor";
    const int mocap = b >= 0 ? m_->body_mocapid[b] : -1;
    EXPECT_GE(mocap, 0) << "anchor is not a mocap body";
    return d_->mocap_pos[3 * std::max(mocap, 0) + 1];
  }
  void Step(int steps) {
    for (int i = 0; i < steps; ++i) StepCompensated(m_.get(), d_.get());
  }
  ModelPtr m_;
  DataPtr d_;
};

TEST_F(HandPhysicsTest, CompensatedFreeHandHoldsStillAndStaysFiniteWhenTheFingersClose) {
  ASSERT_NO_FATAL_FAILURE(Load(HandPath()));
  // A side grasp: the hand's x axis vertical.
  const Eigen::Isometry3d pose = Eigen::Translation3d(0.1, -0.2, 0.3) *
                                 Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX());
  ASSERT_NO_FATAL_FAILURE(SetHandFree(m_.get(), d_.get(), pose));
  const int palm = mj_name2id(m_.get(), mjOBJ_BODY, "palm");
  ASSERT_GE(palm, 0);
  // How far the palm is from `pose`: metres, or radians of turn, whichever is larger.
  const auto drift = [&] {
    const Eigen::Isometry3d now = MujocoBodyPose(d_.get(), palm);
    return std::max((now.translation() - pose.translation()).norm(),
                    Eigen::AngleAxisd(now.linear() * pose.linear().transpose()).angle());
  };
  // Two seconds of holding: with its weight cancelled and nothing pushing it, the free hand
  // does not move.
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    Step(1);
    worst = std::max(worst, drift());
  }
  EXPECT_LT(worst, 1e-6);

  // Closing the fingers: nothing holds the palm, so the motors' reaction sets it turning and
  // drifting (centimetres here; the world's servo holds it), but the simulation stays finite
  // and the fingers get where they were sent.
  Ctrl("f1_flex_act") = Ctrl("f2_flex_act") = Ctrl("f3_flex_act") = 1.0;
  Step(1000);
  for (int i = 0; i < m_->nq; ++i) ASSERT_TRUE(std::isfinite(d_->qpos[i])) << "qpos " << i;
  for (int i = 0; i < m_->nv; ++i) ASSERT_TRUE(std::isfinite(d_->qvel[i])) << "qvel " << i;
  for (int f = 1; f <= 3; ++f) {
    EXPECT_NEAR(Qpos("f" + std::to_string(f) + "_flex"), 1.0, 2 * kDeg) << f;
  }
}

TEST_F(HandPhysicsTest, FingersCloseToTheCommandedAngleAndFollowTheCouplings) {
  ASSERT_NO_FATAL_FAILURE(Load(HandPath()));
  Ctrl("spread_act") = 90 * kDeg;
  Ctrl("f1_flex_act") = 90 * kDeg;
  Ctrl("f2_flex_act") = 60 * kDeg;
  Ctrl("f3_flex_act") = 45 * kDeg;
  Step(250);  // mid-motion (0.5 s): finger 2 mirrors finger 1's spread
  EXPECT_GT(Qpos("f1_spread"), 20 * kDeg);
  EXPECT_LT(Qpos("f1_spread"), 80 * kDeg);
  EXPECT_NEAR(Qpos("f2_spread"), Qpos("f1_spread"), 2 * kDeg);
  Step(1250);
  EXPECT_NEAR(Qpos("f1_spread"), 90 * kDeg, 2 * kDeg);
  EXPECT_NEAR(Qpos("f2_spread"), Qpos("f1_spread"), 0.5 * kDeg);
  const double target[3] = {90 * kDeg, 60 * kDeg, 45 * kDeg};
  for (int f = 0; f < 3; ++f) {
    const std::string p = "f" + std::to_string(f + 1) + "_";
    EXPECT_NEAR(Qpos(p + "flex"), target[f], 2 * kDeg) << p;
    EXPECT_NEAR(Qpos(p + "distal"), Hand().DistalAngle(Qpos(p + "flex")), 1 * kDeg) << p;
  }
  // The fingertips are where the hand model puts them.
  // The free hand recoils a little as the fingers move: compare in the palm's actual pose.
  HandConfiguration config;
  config.hand_in_world = MujocoBodyPose(d_.get(), mj_name2id(m_.get(), mjOBJ_BODY, "palm"));
  config.spread_rad = Qpos("f1_spread");
  config.flex_rad = {Qpos("f1_flex"), Qpos("f2_flex"), Qpos("f3_flex")};
  for (int f = 0; f < 3; ++f) {
    const int site =
        mj_name2id(m_.get(), mjOBJ_SITE, ("f" + std::to_string(f + 1) + "_tip_site").c_str());
    const Eigen::Vector3d sim(d_->site_xpos[3 * site], d_->site_xpos[3 * site + 1],
                              d_->site_xpos[3 * site + 2]);
    EXPECT_LT((sim - Hand().FingertipPosition(config, static_cast<Finger>(f))).norm(), 0.002) << f;
  }
}

// A scene as the simulator builds it: the hand included beside a worldbody with one fixed
// box of half extents `half` at `centre` (default contype/conaffinity). MuJoCo 2.2.2 joins
// the scene file's directory and the include's file name even when the latter is absolute,
// so the include names the hand relative to the (temp) directory the scene is written to.
// The test holds the free hand by a soft weld of hand_base to the mocap body "anchor" (at
// the origin, where hand_base starts) and moves the hand by moving the anchor.
std::string SceneWithBox(const Eigen::Vector3d& centre, const Eigen::Vector3d& half) {
  const std::filesystem::path hand =
      std::filesystem::relative(HandPath(), std::filesystem::temp_directory_path());
  std::ostringstream xml;
  xml << "<mujoco model=\"scene\">\n"
      << "  <default><geom rgba=\"0.5 0.5 0.5 1\"/></default>\n"
      << "  <include file=\"" << hand.string() << "\"/>\n"
      << "  <worldbody>\n"
      << "    <geom name=\"test_box\" type=\"box\" pos=\"" << centre.x() << " " << centre.y() << " "
      << centre.z() << "\" size=\"" << half.x() << " " << half.y() << " " << half.z() << "\"/>\n"
      << "    <body name=\"anchor\" mocap=\"true\" pos=\"0 0 0\"/>\n"
      << "  </worldbody>\n"
      << "  <equality>\n"
      << "    <weld name=\"test_hold\" body1=\"anchor\" body2=\"hand_base\" solref=\"0.02 1\"/>\n"
      << "  </equality>\n"
      << "</mujoco>\n";
  return xml.str();
}

// Where a box geom of the hand is at the initial configuration (spread 0, flex 0), in the
// world = hand frame: centre and half extents, axis-aligned there.
std::pair<Eigen::Vector3d, Eigen::Vector3d> HandBoxGeom(const std::string& name) {
  ModelPtr m = LoadMujoco(HandPath());
  const int g = mj_name2id(m.get(), mjOBJ_GEOM, name.c_str());
  EXPECT_GE(g, 0) << name;
  DataPtr d(mj_makeData(m.get()));
  mj_kinematics(m.get(), d.get());
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> rot(d->geom_xmat + 9 * g);
  EXPECT_TRUE(rot.isIdentity(1e-9)) << name << " is not axis-aligned at the zero pose";
  return {Eigen::Vector3d(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]),
          Eigen::Vector3d(m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2])};
}

// Total normal force of the contacts on `body`.
double ContactForceOnBody(const mjModel* m, const mjData* d, const std::string& body) {
  const int b = mj_name2id(m, mjOBJ_BODY, body.c_str());
  double total = 0.0;
  for (int i = 0; i < d->ncon; ++i) {
    if (m->geom_bodyid[d->contact[i].geom1] != b && m->geom_bodyid[d->contact[i].geom2] != b) {
      continue;
    }
    mjtNum force[6];
    mj_contactForce(m, d, i, force);
    total += force[0];
  }
  return total;
}

const char* const kTouchSensors[7] = {"palm_pad",      "f1_medial_pad", "f1_distal_pad",
                                      "f2_medial_pad", "f2_distal_pad", "f3_medial_pad",
                                      "f3_distal_pad"};

// The box sits 1 mm off finger 1's medial link, over its upper part (clear of the knuckle
// below and the distal link above), and the anchor moves 3 mm toward it along y
// over 200 steps, so the weld presses the link ~2 mm into it.
constexpr double kGapM = 0.001;
constexpr double kPushM = 0.003;
const Eigen::Vector3d kBoxHalf(0.01, 0.01, 0.014);

TEST_F(HandPhysicsTest, ABoxAgainstTheBackOfTheMedialLinkGivesNoTouchReading) {
  const auto [link_centre, link_half] = HandBoxGeom("f1_medial_geom");
  // The back face is at link_centre.y - link_half.y (the link's -y side at zero flexion).
  const Eigen::Vector3d box(link_centre.x(), link_centre.y() - link_half.y() - kGapM - kBoxHalf.y(),
                            link_centre.z() + 0.1 * link_half.z());
  const TempFile scene("back_scene.xml", SceneWithBox(box, kBoxHalf));
  ASSERT_NO_FATAL_FAILURE(Load(scene.path()));
  for (int k = 0; k < 400; ++k) {
    AnchorY() = -kPushM * std::min(1.0, k / 200.0);
    Step(1);
  }
  EXPECT_GT(ContactForceOnBody(m_.get(), d_.get(), "f1_medial"), 1.0);  // it is pressed
  for (const char* sensor : kTouchSensors) EXPECT_EQ(Touch(sensor), 0.0) << sensor;
}

TEST_F(HandPhysicsTest, ABoxAgainstTheInnerFaceOfTheMedialLinkTouchesItsPad) {
  const auto [pad_centre, pad_half] = HandBoxGeom("f1_medial_pad_geom");
  // The pad's outer face is at pad_centre.y + pad_half.y (+y, toward finger 3).
  const Eigen::Vector3d box(pad_centre.x(), pad_centre.y() + pad_half.y() + kGapM + kBoxHalf.y(),
                            pad_centre.z());
  const TempFile scene("inner_scene.xml", SceneWithBox(box, kBoxHalf));
  ASSERT_NO_FATAL_FAILURE(Load(scene.path()));
  for (int k = 0; k < 400; ++k) {
    AnchorY() = kPushM * std::min(1.0, k / 200.0);
    Step(1);
  }
  const double pressed = ContactForceOnBody(m_.get(), d_.get(), "f1_medial");
  EXPECT_GT(pressed, 1.0);
  EXPECT_NEAR(Touch("f1_medial_pad"), pressed, 1e-6 + 1e-6 * pressed);
  for (const char* sensor : kTouchSensors) {
    if (std::string(sensor) != "f1_medial_pad") {
      EXPECT_EQ(Touch(sensor), 0.0) << sensor;
    }
  }
}

}  // namespace
}  // namespace tactex::model
