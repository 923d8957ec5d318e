#include "tactex/estimation/observation_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <random>
#include <vector>

#include "tactex/belief/pose_grid.h"
#include "tactex/common/error.h"
#include "tactex/model/object_model.h"
#include "testing/execution_context.h"
#include "testing/expect_throws_message.h"
#include "testing/shipped.h"
#include "testing/test_scenes.h"

namespace tactex::estimation {
namespace {

using geometry::TablePose;
using model::HandConfiguration;
using testing::ArmObservation;
using testing::Hand;
using testing::HandAt;
using testing::StraightPath;
using testing::TipReading;

// The test box: 12 × 16 × 20 cm, faces at x = ±0.06, y = ±0.08, z = 0 and 0.20; tall and
// wide enough that fingers poking its −x face at mid-height (they hang 5 cm to either side
// of the palm's centre) end up well inside it.
constexpr double kSx = 0.12, kSy = 0.16, kSz = 0.20;
constexpr double kPalmZ = 0.10;

Eigen::Vector3d Half() { return {0.5 * kSx, 0.5 * kSy, 0.5 * kSz}; }

const testing::ObjectScene& BoxScene() { return testing::BoxScene(Half()); }

// The exact signed distance to the test box at a point in its frame.
double BoxDistance(const Eigen::Vector3d& p) { return testing::BoxDistance(Half(), p); }

// The brute-force oracle: the deepest penetration of the given links over every
// configuration of a path, with every surface sample and the exact box distance.
double BruteForcePenetration(const std::vector<HandConfiguration>& path, const TablePose& pose,
                             int finger_or_all) {
  const Eigen::Isometry3d world_to_object = pose.ToIsometry().inverse();
  double deepest = 0.0;
  for (const HandConfiguration& config : path) {
    const std::vector<Eigen::Isometry3d> links = Hand().LinkPoses(config);
    for (const model::SurfaceSample& sample : Hand().surface_samples()) {
      if (finger_or_all >= 0 && Hand().links()[sample.link].finger != finger_or_all) continue;
      const Eigen::Vector3d p = world_to_object * (links[sample.link] * sample.point_in_link);
      deepest = std::max(deepest, -BoxDistance(p));
    }
  }
  return deepest;
}

// How far the hand's samples reach along `direction` (world) at a configuration.
double Reach(const HandConfiguration& config, const Eigen::Vector3d& direction) {
  const std::vector<Eigen::Isometry3d> links = Hand().LinkPoses(config);
  double reach = -1e9;
  for (const model::SurfaceSample& sample : Hand().surface_samples()) {
    reach = std::max(reach, direction.dot(links[sample.link] * sample.point_in_link));
  }
  return reach;
}

// A fingertip-first approach along +x toward the box's −x face (x = −0.06) at height z,
// ending with the hand's foremost point `overshoot_m` past the face.
std::vector<HandConfiguration> PokeAlongX(double overshoot_m, double y = 0.0, double z = kPalmZ) {
  HandConfiguration end = HandAt({0, y, z}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());
  const double reach = Reach(end, Eigen::Vector3d::UnitX());
  end.hand_in_world.translation().x() += -0.5 * kSx + overshoot_m - reach;
  HandConfiguration start = end;
  start.hand_in_world.translation().x() -= 0.15;
  return StraightPath(start, end.hand_in_world.translation());
}

ObservationModel Model(ObservationModelConfig config = {}) {
  return ObservationModel(Hand(), BoxScene().object, BoxScene().sdf, testing::SharedContext(),
                          config);
}

// The paper's fingertip model: σl = 5 mm, σn = 30°, no outlier component.
ObservationModelConfig PapersFingertips() {
  ObservationModelConfig config;
  config.sigma_fingertip_location_m = 0.005;
  config.sigma_fingertip_normal_rad = geometry::DegToRad(30.0);
  config.fingertip_normal_outlier_weight = 0.0;
  return config;
}

TEST(ObservationModelTest, ContactOnAFaceIsMostLikelyWhereTheFaceIs) {
  const ObservationModel model = Model(PapersFingertips());
  const Observation o = ArmObservation(
      {},
      {TipReading(model::Finger::kFinger3, {0.5 * kSx, 0.0, kPalmZ}, Eigen::Vector3d::UnitX())});
  const double at_truth = model.LogLikelihood({0, 0, 0}, o);
  // Moving the box along the face's normal moves the face away from the reading...
  EXPECT_GT(at_truth, model.LogLikelihood({0.005, 0, 0}, o) + 0.4);
  EXPECT_GT(model.LogLikelihood({0.005, 0, 0}, o), model.LogLikelihood({0.01, 0, 0}, o) + 1.0);
  EXPECT_GT(at_truth, model.LogLikelihood({-0.01, 0, 0}, o) + 1.5);
  // ... and sliding it along the face changes nothing: d_l = 0 and the normal agrees.
  EXPECT_NEAR(model.LogLikelihood({0, 0.02, 0}, o), at_truth, 1e-6);
  // d_l is 5 mm at 5 mm along the normal: log G drops by (5/5)²/2 = 0.5.
  EXPECT_NEAR(at_truth - model.LogLikelihood({-0.005, 0, 0}, o), 0.5, 0.01);
}

TEST(ObservationModelTest, NormalOpposingTheNearestFaceLowersTheLikelihood) {
  const ObservationModel model = Model(PapersFingertips());
  const Eigen::Vector3d on_face(0.5 * kSx, 0.0, 0.05);
  const Observation agrees =
      ArmObservation({}, {TipReading(model::Finger::kFinger1, on_face, Eigen::Vector3d::UnitX())});
  const Observation opposes =
      ArmObservation({}, {TipReading(model::Finger::kFinger1, on_face, -Eigen::Vector3d::UnitX())});
  // An angle of π at σn = 30°: (π / (π/6))² / 2 = 18.
  EXPECT_NEAR(model.LogLikelihood({0, 0, 0}, agrees) - model.LogLikelihood({0, 0, 0}, opposes),
              18.0, 0.1);
}

TEST(ObservationModelTest, TheNormalsOutlierComponentBoundsWhatAWrongNormalCosts) {
  const ObservationModelConfig config;  // σn 13.4°, w = 0.2
  const ObservationModel model = Model(config);
  const Eigen::Vector3d on_face(0.5 * kSx, 0.0, 0.05);
  const auto reading = [&](double angle_deg) {
    const double a = geometry::DegToRad(angle_deg);
    return ArmObservation(
        {}, {TipReading(model::Finger::kFinger1, on_face, {std::cos(a), std::sin(a), 0.0})});
  };
  const double sigma = config.sigma_fingertip_normal_rad;
  const double w = config.fingertip_normal_outlier_weight;
  const double at_zero = model.LogLikelihood({0, 0, 0}, reading(0.0));
  // log((1 − w) G(d; 0, σ²) + w/π) relative to d = 0, at one σ and at 180°.
  const auto mixture = [&](double d) {
    return std::log((1 - w) * std::exp(-0.5 * d * d / (sigma * sigma)) /
                        (std::sqrt(2 * geometry::kPi) * sigma) +
                    w / geometry::kPi);
  };
  const double one_sigma = geometry::RadToDeg(sigma);
  EXPECT_NEAR(at_zero - model.LogLikelihood({0, 0, 0}, reading(one_sigma)),
              mixture(0.0) - mixture(sigma), 1e-3);
  EXPECT_NEAR(at_zero - model.LogLikelihood({0, 0, 0}, reading(180.0)),
              mixture(0.0) - mixture(geometry::kPi), 1e-3);
  // A normal turned right round costs about 3.1 nats, not the (π/σ)²/2 = 90 of a Gaussian;
  // and it is no residual (the filter does not call it unexplained).
  EXPECT_LT(at_zero - model.LogLikelihood({0, 0, 0}, reading(180.0)), 3.5);
  const ObservationLikelihood turned =
      model.EvaluatePoses(std::vector<TablePose>{{0, 0, 0}}, reading(180.0));
  ASSERT_EQ(turned.terms.size(), 1u);
  EXPECT_LT(turned.terms[0].residual_sigmas[0], 0.5);
}

TEST(ObservationModelTest, ContactResidualsAreTheReadingsDistanceAndNormalErrorAtThePose) {
  const ObservationModel model = Model();
  // A reading 3 mm outside the +x face, its normal turned 20° from the face's about z.
  const double turn = geometry::DegToRad(20.0);
  const ContactReading reading =
      TipReading(model::Finger::kFinger3, {0.5 * kSx + 0.003, 0.0, kPalmZ},
                 {std::cos(turn), std::sin(turn), 0.0});
  const ContactResiduals at_origin = model.ContactResidualsAt({0, 0, 0}, reading);
  EXPECT_NEAR(at_origin.distance_m, 0.003, 2e-4);
  EXPECT_NEAR(at_origin.angle_rad, turn, 0.01);
  // The box turned by the same 20° and moved so that the face's centre is at the reading: the
  // reading is on its face, and its normal is the face's.
  const Eigen::Vector2d face_centre = 0.5 * kSx * Eigen::Vector2d(std::cos(turn), std::sin(turn));
  const ContactResiduals at_truth = model.ContactResidualsAt(
      {0.5 * kSx + 0.003 - face_centre.x(), -face_centre.y(), turn}, reading);
  EXPECT_LT(at_truth.distance_m, 5e-4);
  EXPECT_LT(at_truth.angle_rad, 0.02);
}

// A palm pad facing −x, parallel to the box's +x face, its axis along y.
ContactReading PalmPadAt(const Eigen::Vector3d& centre) {
  ContactReading pad;
  pad.sensor = Hand().SensorIndex("palm_pad");
  pad.kind = model::SensorKind::kPad;
  pad.location_world = centre;
  pad.normal_world = Eigen::Vector3d::UnitX();  // the touched surface's: opposite the pad's
  pad.pad_axis_world = Eigen::Vector3d::UnitY();
  return pad;
}

TEST(ObservationModelTest, PadReadingsAreTouchesAnywhereOnThePadsFace) {
  const Eigen::Vector3d half = Hand().sensors()[Hand().SensorIndex("palm_pad")].half_size_m;
  ObservationModelConfig at_centre;
  at_centre.pad_contact_on_face = false;
  const ObservationModel face = Model();
  const ObservationModel centre = Model(at_centre);

  // 1 cm off the face: the pad's box is its half thickness nearer than its centre.
  const ContactReading off = PalmPadAt({0.5 * kSx + 0.01, 0.0, kPalmZ});
  EXPECT_NEAR(face.ContactResidualsAt({0, 0, 0}, off).distance_m, 0.01 - half.z(), 2e-4);
  EXPECT_NEAR(centre.ContactResidualsAt({0, 0, 0}, off).distance_m, 0.01, 2e-4);
  const ObservationLikelihood likelihood =
      face.EvaluatePoses(std::vector<TablePose>{{0, 0, 0}}, ArmObservation({}, {off}));
  ASSERT_EQ(likelihood.terms.size(), 1u);
  EXPECT_EQ(likelihood.terms[0].kind, TermKind::kContact);
  EXPECT_NEAR(likelihood.terms[0].residual_sigmas[0],
              (0.01 - half.z()) / ObservationModelConfig{}.sigma_pad_location_m, 0.02);

  // On the face with its centre past the box's +y edge by 60% of the pad's half width: the
  // face still touches, though the centre is 1.6 cm from the box.
  const ContactReading overhanging = PalmPadAt({0.5 * kSx, 0.5 * kSy + 0.6 * half.x(), kPalmZ});
  EXPECT_LT(face.ContactResidualsAt({0, 0, 0}, overhanging).distance_m, 1e-3);
  EXPECT_NEAR(centre.ContactResidualsAt({0, 0, 0}, overhanging).distance_m, 0.6 * half.x(), 1e-3);
  // Moved on until the face's edge is 1 cm past the box's: 1 cm less the half thickness,
  // which the distance takes off in every direction.
  const ContactReading past = PalmPadAt({0.5 * kSx, 0.5 * kSy + half.x() + 0.01, kPalmZ});
  EXPECT_NEAR(face.ContactResidualsAt({0, 0, 0}, past).distance_m, 0.01 - half.z(), 5e-4);

  // The face needs the pad's axis.
  ContactReading no_axis = off;
  no_axis.pad_axis_world = Eigen::Vector3d::Zero();
  EXPECT_THROWS_MESSAGE(face.LogLikelihood({0, 0, 0}, ArmObservation({}, {no_axis})), Error,
                        "needs the pad's axis");
  EXPECT_NO_THROW(centre.LogLikelihood({0, 0, 0}, ArmObservation({}, {no_axis})));
}

// The face's distance, found by projections from five probes, against the least |SDF| over
// a 1 mm grid of the pad's mid-plane, for medial pads placed at random within 2 cm of the
// concave drill (its handle meets the battery, its barrel overhangs the handle).
TEST(ObservationModelTest, PadFaceDistanceMatchesADenseScanOfTheFace) {
  const testing::ShippedScene& scene = testing::Shipped("power_drill");
  const ObservationModel model(scene.hand, scene.object, scene.sdf, testing::SharedContext());
  const int sensor = scene.hand.SensorIndex("f1_medial_pad");
  const Eigen::Vector3d half = scene.hand.sensors()[sensor].half_size_m;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const Eigen::Vector3d low = scene.sdf.origin(), high = scene.sdf.max_corner();
  int near = 0, within_1mm = 0, within_3mm = 0;
  double worst_below = 0.0;
  for (int trial = 0; trial < 400; ++trial) {
    ContactReading pad;
    pad.sensor = sensor;
    pad.kind = model::SensorKind::kPad;
    pad.location_world =
        0.5 * (low + high) +
        0.5 * (high - low).cwiseProduct(Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng)));
    pad.normal_world = Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng)).normalized();
    pad.pad_axis_world = pad.normal_world.unitOrthogonal();
    const Eigen::Vector3d u = pad.pad_axis_world, v = (-pad.normal_world).cross(u);
    double least = std::numeric_limits<double>::infinity();
    for (double a = -half.x(); a <= half.x() + 1e-9; a += 0.001) {
      for (double b = -half.y(); b <= half.y() + 1e-9; b += 0.001) {
        least = std::min(least, std::abs(scene.sdf.Distance(pad.location_world + a * u + b * v)));
      }
    }
    const double oracle = std::max(0.0, least - half.z());
    if (oracle > 0.02) continue;  // Far from the drill: ruled out either way.
    ++near;
    const double found = model.ContactResidualsAt({0, 0, 0}, pad).distance_m;
    // The projections probe points of the face, so they never find less than the face has
    // (to the oracle's 1 mm grid).
    worst_below = std::max(worst_below, oracle - found);
    within_1mm += found - oracle <= 0.001;
    within_3mm += found - oracle <= 0.003;
  }
  ASSERT_GT(near, 100);
  EXPECT_LT(worst_below, 0.0005);
  EXPECT_GE(within_1mm, 0.9 * near) << within_1mm << " of " << near;
  EXPECT_GE(within_3mm, 0.97 * near) << within_3mm << " of " << near;
  std::printf("pad face distance within 1 mm of a dense scan in %d of %d, within 3 mm in %d\n",
              within_1mm, near, within_3mm);
}

TEST(ObservationModelTest, NoContactPenetrationMatchesABruteForceOracle) {
  const ObservationModel model = Model();
  // An arm motion that pokes 2 cm into the box at the true pose.
  const std::vector<HandConfiguration> path = PokeAlongX(0.02);
  const Observation o = ArmObservation(path);
  for (const TablePose& pose : std::vector<TablePose>{
           {0, 0, 0}, {0.01, 0, 0}, {-0.03, 0.02, 0.3}, {0.02, -0.03, -0.5}, {0.1, 0, 0}}) {
    const double oracle = BruteForcePenetration(path, pose, -1);
    // Checked configurations are 1 cm apart (vs 5 mm) and the SDF is interpolated.
    EXPECT_NEAR(model.Penetration(pose, o, Motion::kArm), std::min(oracle, 0.03), 0.006)
        << pose.ToString();
  }
  EXPECT_NEAR(model.Penetration({0, 0, 0}, o, Motion::kArm), 0.02, 0.004);
  EXPECT_EQ(model.Penetration({0.1, 0, 0}, o, Motion::kArm), 0.0);
}

TEST(ObservationModelTest, PrunedSearchFindsTheDeepestSampleWithinItsTolerance) {
  // The search without the tangent-plane bound or the tolerance: sphere bounds only.
  ObservationModelConfig exhaustive;
  exhaustive.oriented_bounds = false;
  exhaustive.penetration_tolerance_m = 0.0;
  exhaustive.penetration_tolerance_fraction = 0.0;
  const ObservationModel exact = Model(exhaustive);
  const ObservationModel pruned = Model();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> offset(-0.04, 0.04);
  std::uniform_real_distribution<double> turn(-0.6, 0.6);
  int penetrating = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Observation o = ArmObservation(PokeAlongX(0.02, offset(rng), kPalmZ + offset(rng)));
    const TablePose pose{offset(rng), offset(rng), turn(rng)};
    const double deepest = exact.Penetration(pose, o, Motion::kArm);
    const double found = pruned.Penetration(pose, o, Motion::kArm);
    EXPECT_LE(found, deepest + 1e-12);
    EXPECT_GE(found, deepest - (0.001 + 0.05 * deepest) - 1e-12) << pose.ToString();
    if (deepest > 0.0) ++penetrating;
  }
  EXPECT_GT(penetrating, 20);
}

TEST(ObservationModelTest, NoContactLikelihoodFallsWithTheSquareOfTheDepth) {
  ObservationModelConfig config;
  config.max_penetration_sigmas = 100.0;
  const ObservationModel model = Model(config);
  const Observation o = ArmObservation(PokeAlongX(0.02));
  const double clear = model.LogLikelihood({0.1, 0, 0}, o);
  const double depth = model.Penetration({0, 0, 0}, o, Motion::kArm);
  EXPECT_NEAR(clear - model.LogLikelihood({0, 0, 0}, o),
              0.5 * std::pow(depth / config.sigma_penetration_m, 2), 1e-9);
}

TEST(ObservationModelTest, DeepPenetrationIsCappedAtTheConfiguredSigmas) {
  const ObservationModel model = Model();
  const Observation o = ArmObservation(PokeAlongX(0.05));
  EXPECT_DOUBLE_EQ(model.Penetration({0, 0, 0}, o, Motion::kArm), 6.0 * 0.005);
}

TEST(ObservationModelTest, SparsePathsAreInterpolatedBeforeChecking) {
  const ObservationModel model = Model();
  // Only the two ends of a sweep straight through the box, both clear of it.
  HandConfiguration start =
      HandAt({-0.4, 0, kPalmZ}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());
  HandConfiguration end = start;
  end.hand_in_world.translation().x() = 0.3;
  const Observation o = ArmObservation({start, end});
  EXPECT_GE(model.Penetration({0, 0, 0}, o, Motion::kArm), 0.03 - 1e-12);
}

TEST(ObservationModelTest, TheLastStretchOfAContactMotionIsNotChecked) {
  const ObservationModel model = Model();
  // The fingertips end 1 cm inside the face, within the 1.5 cm tail.
  const std::vector<HandConfiguration> path = PokeAlongX(0.01);
  const Observation without_contact = ArmObservation(path);
  const Observation with_contact = ArmObservation(
      path,
      {TipReading(model::Finger::kFinger1, {-0.5 * kSx, 0.0, kPalmZ}, -Eigen::Vector3d::UnitX())});
  EXPECT_NEAR(model.Penetration({0, 0, 0}, without_contact, Motion::kArm), 0.01, 0.003);
  EXPECT_EQ(model.Penetration({0, 0, 0}, with_contact, Motion::kArm), 0.0);
  // A box 2 cm nearer the hand is penetrated 3 − 1.5 cm deep by the checked part, [ψ].
  EXPECT_NEAR(model.Penetration({-0.02, 0, 0}, with_contact, Motion::kArm), 0.015, 0.003);
}

// A guarded move along +x toward the box's −x face that the wrist felt: it stopped with the
// hand's foremost point on the face, no tactile reading.
Observation FeltPoke() {
  Observation felt = ArmObservation(PokeAlongX(0.0));
  felt.motions[0].felt = true;
  return felt;
}

TEST(ObservationModelTest, AFeltStopIsMostLikelyWhereTheHandTouchesTheObject) {
  const ObservationModel model = Model();
  const Observation felt = FeltPoke();
  const ObservationLikelihood likelihood = model.EvaluatePoses(
      std::vector<TablePose>{{0, 0, 0}, {0.01, 0, 0}, {0.05, 0, 0}, {-0.01, 0, 0}}, felt);
  const TermValues* factor = nullptr;
  for (const TermValues& term : likelihood.terms) {
    if (term.kind == TermKind::kFelt) factor = &term;
  }
  ASSERT_NE(factor, nullptr);
  EXPECT_EQ(factor->motion, Motion::kArm);
  // Touching at the truth; a box 1 cm farther leaves a 1 cm gap: (10/5)²/2 = 2 nats.
  EXPECT_LT(factor->residual_sigmas[0], 0.25);
  EXPECT_NEAR(factor->residual_sigmas[1], 2.0, 0.25);
  EXPECT_NEAR(factor->log_likelihood[0] - factor->log_likelihood[1], 2.0, 0.5);
  // 5 cm is beyond the cap (6 σf = 3 cm): ruled out as any farther pose.
  EXPECT_NEAR(factor->residual_sigmas[2], 6.0, 1e-9);
  // A box 1 cm nearer is penetrated at the stop, which the tail excuses as after a contact.
  EXPECT_EQ(factor->residual_sigmas[3], 0.0);
  EXPECT_EQ(model.Penetration({-0.01, 0, 0}, felt, Motion::kArm), 0.0);
  Observation unfelt = felt;
  unfelt.motions[0].felt = false;
  EXPECT_NEAR(model.Penetration({-0.01, 0, 0}, unfelt, Motion::kArm), 0.01, 0.003);
}

TEST(ObservationModelTest, AFeltStopOnTheTableSaysNothingOfTheObject) {
  const ObservationModel model = Model();
  // The hand felt the table: pointing down, its lowest point on z = 0, 30 cm from the box.
  HandConfiguration stop =
      HandAt({0.3, 0, 0.3}, -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY());
  stop.hand_in_world.translation().z() += Reach(stop, -Eigen::Vector3d::UnitZ());
  Observation felt = ArmObservation({});
  felt.motions[0].stop = stop;
  felt.motions[0].felt = true;
  EXPECT_NEAR(model.LogLikelihood({0, 0, 0}, felt), model.LogLikelihood({0.05, 0.05, 0.5}, felt),
              1e-9);
}

TEST(ObservationModelTest, FingerMotionChecksOnlyThatFingersMovingLinks) {
  const ObservationModel model = Model();
  // The palm's body lies behind its front face (x = 0 for the approach +x), the fingers in
  // front of it. The box fills x in [−0.14, −0.02]: around the palm's back, clear of the
  // fingers.
  const TablePose behind{-0.08, 0.0, 0.0};
  HandConfiguration open =
      HandAt({0, 0, kPalmZ}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());
  Observation o = testing::EmptyObservation();
  o.motions[0].swept_path = {open};
  for (double flex = 0.0; flex <= 1.0 + 1e-9; flex += 0.05) {
    HandConfiguration closing = open;
    closing.flex_rad[0] = flex;
    o.motions[1].swept_path.push_back(closing);
  }
  ASSERT_GT(BruteForcePenetration({open}, behind, -1), 0.01);  // The setup holds.
  EXPECT_GT(model.Penetration(behind, o, Motion::kArm), 0.01);
  EXPECT_EQ(model.Penetration(behind, o, Motion::kFinger1), 0.0);
  // A box in front of the palm is swept by the closing finger (capped at 6 σp = 3 cm).
  const TablePose in_front{0.11, 0.0, 0.0};
  const double oracle = BruteForcePenetration(o.motions[1].swept_path, in_front, 0);
  ASSERT_GT(oracle, 0.005);
  EXPECT_NEAR(model.Penetration(in_front, o, Motion::kFinger1), std::min(oracle, 0.03), 0.006);
}

TEST(ObservationModelTest, EachCellsValueIsTheSameForAnyThreadCount) {
  const belief::PoseGrid grid = belief::PoseGrid::ForPrior({0, 0, 0}, 0.03, 0.03, 0.3);
  std::vector<int> cells(grid.num_cells());
  for (int s = 0; s < grid.num_cells(); ++s) cells[s] = s;
  const Observation o = ArmObservation(
      PokeAlongX(0.0),
      {TipReading(model::Finger::kFinger2, {-0.5 * kSx, 0.0, kPalmZ}, -Eigen::Vector3d::UnitX())});
  ObservationModelConfig one_thread;
  one_thread.num_threads = 1;
  ObservationModelConfig three_threads;
  three_threads.num_threads = 3;
  const ObservationLikelihood a = Model(one_thread).Evaluate(grid, cells, o);
  const ObservationLikelihood b = Model(three_threads).Evaluate(grid, cells, o);
  ASSERT_EQ(a.terms.size(), 2u);
  for (size_t t = 0; t < a.terms.size(); ++t) {
    EXPECT_EQ(a.terms[t].log_likelihood, b.terms[t].log_likelihood);
    EXPECT_EQ(a.terms[t].residual_sigmas, b.terms[t].residual_sigmas);
  }
}

TEST(ObservationModelTest, GridEvaluationWithoutInflationEqualsExactPoses) {
  const belief::PoseGrid grid = belief::PoseGrid::ForPrior({0, 0, 0}, 0.02, 0.02, 0.2);
  const std::vector<int> cells = {0, 100, 5000, grid.num_cells() - 1};
  std::vector<TablePose> poses;
  for (int cell : cells) poses.push_back(grid.CanonicalPose(cell));
  const Observation o = ArmObservation(
      PokeAlongX(0.005),
      {TipReading(model::Finger::kFinger1, {-0.5 * kSx, 0.01, kPalmZ}, -Eigen::Vector3d::UnitX())});
  ObservationModelConfig exact;
  exact.inflate_for_cell_size = false;
  const ObservationModel model = Model(exact);
  EXPECT_EQ(model.Evaluate(grid, cells, o).Total(), model.EvaluatePoses(poses, o).Total());
  // Inflation widens every sigma: a mismatch costs less.
  const std::vector<double> inflated = Model().Evaluate(grid, cells, o).terms[1].residual_sigmas;
  const std::vector<double> plain = model.Evaluate(grid, cells, o).terms[1].residual_sigmas;
  for (size_t n = 0; n < cells.size(); ++n) EXPECT_LE(inflated[n], plain[n]);
}

// The brute-force d* of the tree search: every sample of the moving part at every
// configuration of `path`, with the SDF's interpolant, capped. For a path whose
// consecutive configurations are exactly one path spacing apart (1 cm, 0.1 rad) these are
// the model's checked configurations, so the two see the same points. The moving part: the
// whole hand (finger < 0) or that finger's links that move along the path.
double BruteForceSweptDepth(const geometry::SignedDistanceField& sdf,
                            const std::vector<HandConfiguration>& path, int finger,
                            const TablePose& pose, double cap) {
  const std::vector<Eigen::Isometry3d> first = Hand().LinkPoses(path.front());
  const std::vector<Eigen::Isometry3d> last = Hand().LinkPoses(path.back());
  std::vector<bool> moving(Hand().links().size(), finger < 0);
  for (size_t l = 0; l < moving.size() && finger >= 0; ++l) {
    moving[l] = Hand().links()[l].finger == finger &&
                !first[l].isApprox(last[l], 1e-9);  // closing moves every link it moves
  }
  const Eigen::Isometry3d world_to_object = pose.ToIsometry().inverse();
  double deepest = 0.0;
  for (const HandConfiguration& config : path) {
    const std::vector<Eigen::Isometry3d> links = Hand().LinkPoses(config);
    for (const model::SurfaceSample& sample : Hand().surface_samples()) {
      if (!moving[sample.link]) continue;
      const Eigen::Vector3d p = world_to_object * (links[sample.link] * sample.point_in_link);
      deepest = std::max(deepest, -sdf.Distance(p));
    }
  }
  return std::min(deepest, cap);
}

// A straight move of the hand from `start` by `steps` steps of exactly `step` (world), so
// that no configuration is interpolated or thinned.
std::vector<HandConfiguration> ExactSteps(const HandConfiguration& start,
                                          const Eigen::Vector3d& step, int steps) {
  std::vector<HandConfiguration> path;
  for (int k = 0; k <= steps; ++k) {
    HandConfiguration config = start;
    config.hand_in_world.translation() += static_cast<double>(k) * step;
    path.push_back(config);
  }
  return path;
}

// Finger `finger` closing from `start` in steps of exactly 0.1 rad to the hand's limit.
std::vector<HandConfiguration> ExactClosing(const HandConfiguration& start, int finger) {
  std::vector<HandConfiguration> path = {start};
  for (int k = 1; 0.1 * k < Hand().max_flex_rad(); ++k) {
    path.push_back(start);
    path.back().flex_rad[finger] = 0.1 * k;
  }
  path.push_back(start);
  path.back().flex_rad[finger] = Hand().max_flex_rad();
  return path;
}

// Checks every swept-path factor of `o` at `cells` of `grid` against the brute force: never
// deeper (the search reports a sample it found), never shallower by more than the tolerance;
// exact with no tolerance and sphere bounds only. Returns how many (cell, motion) pairs
// penetrate by more than 5 mm.
int ExpectSearchMatchesBruteForce(const ObservationModel& model, const belief::PoseGrid& grid,
                                  const std::vector<int>& cells, const Observation& o) {
  const ObservationModelConfig& config = model.config();
  EXPECT_FALSE(config.inflate_for_cell_size);  // σ is σp and the cap 6 σp
  const bool exact = config.penetration_tolerance_m == 0.0 &&
                     config.penetration_tolerance_fraction == 0.0 && !config.oriented_bounds;
  const double cap = config.max_penetration_sigmas * config.sigma_penetration_m;
  const ObservationLikelihood likelihood = model.Evaluate(grid, cells, o);
  int penetrating = 0;
  for (const TermValues& term : likelihood.terms) {
    if (term.kind != TermKind::kSweptPath) continue;
    const int m = static_cast<int>(term.motion);
    for (size_t n = 0; n < cells.size(); ++n) {
      const TablePose pose = grid.CanonicalPose(cells[n]);
      const double found = term.residual_sigmas[n] * config.sigma_penetration_m;
      const double oracle =
          BruteForceSweptDepth(model.sdf(), o.motions[m].swept_path, m - 1, pose, cap);
      const double tolerance =
          config.penetration_tolerance_m + config.penetration_tolerance_fraction * oracle;
      EXPECT_LE(found, oracle + 1e-9) << MotionName(term.motion) << " " << pose.ToString();
      EXPECT_GE(found, oracle - (exact ? 0.0 : tolerance) - 1e-9)
          << MotionName(term.motion) << " " << pose.ToString();
      if (oracle > 0.005) ++penetrating;
    }
  }
  return penetrating;
}

TEST(ObservationModelTest, TreeSearchMatchesABruteForceOnTheBox) {
  ObservationModelConfig config;
  config.inflate_for_cell_size = false;
  const ObservationModel model = Model(config);
  // Fingertips first along +x, 15 steps of 1 cm, ending 2 cm past the box's −x face; then
  // finger 3 closes.
  HandConfiguration end = HandAt({0, 0, kPalmZ}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());
  end.hand_in_world.translation().x() += -0.5 * kSx + 0.02 - Reach(end, Eigen::Vector3d::UnitX());
  HandConfiguration start = end;
  start.hand_in_world.translation().x() -= 0.15;
  Observation o = ArmObservation(ExactSteps(start, Eigen::Vector3d(0.01, 0, 0), 15));
  o.motions[3].swept_path = ExactClosing(o.motions[0].swept_path.back(), 2);
  const belief::PoseGrid grid = belief::PoseGrid::ForPrior({0, 0, 0}, 0.03, 0.03, 0.3);
  std::vector<int> cells;
  for (int cell = 0; cell < grid.num_cells(); cell += 211) cells.push_back(cell);
  EXPECT_GT(ExpectSearchMatchesBruteForce(model, grid, cells, o), 20);
  config.penetration_tolerance_m = 0.0;
  config.penetration_tolerance_fraction = 0.0;
  config.oriented_bounds = false;
  EXPECT_GT(ExpectSearchMatchesBruteForce(Model(config), grid, cells, o), 20);
}

// The power drill: concave (its handle meets its battery pack), where the tangent-plane
// bound is not exact.
struct DrillScene {
  model::ObjectModel drill =
      model::LoadObject(std::filesystem::path(TACTEX_DATA_DIR) / "objects" / "power_drill");
  geometry::SignedDistanceField sdf = testing::Sdf(drill.mesh, 0.005);
};

const DrillScene& Drill() {
  static const DrillScene* scene = new DrillScene;
  return *scene;
}

TEST(ObservationModelTest, TreeSearchMatchesABruteForceOnTheDrill) {
  ObservationModelConfig config;
  config.inflate_for_cell_size = false;
  const ObservationModel model(Hand(), Drill().drill, Drill().sdf, testing::SharedContext(),
                               config);
  // Palm down (finger 3 toward +x) beside the drill's barrel: 30 steps of 1 cm down to
  // 10 cm above the table, then fingers 1 and 3 close.
  HandConfiguration top =
      HandAt({-0.09, 0.0, 0.40}, -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
  Observation o = ArmObservation(ExactSteps(top, Eigen::Vector3d(0, 0, -0.01), 30));
  o.motions[1].swept_path = ExactClosing(o.motions[0].swept_path.back(), 0);
  o.motions[3].swept_path = ExactClosing(o.motions[0].swept_path.back(), 2);
  // The high-uncertainty grid: σ 5 cm, 5 cm, 30°.
  const belief::PoseGrid grid =
      belief::PoseGrid::ForPrior({0, 0, 0}, 0.05, 0.05, geometry::DegToRad(30));
  std::vector<int> cells;
  for (int cell = 0; cell < grid.num_cells(); cell += 401) cells.push_back(cell);
  EXPECT_GT(ExpectSearchMatchesBruteForce(model, grid, cells, o), 20);
  config.penetration_tolerance_m = 0.0;
  config.penetration_tolerance_fraction = 0.0;
  config.oriented_bounds = false;
  const ObservationModel exact(Hand(), Drill().drill, Drill().sdf, testing::SharedContext(),
                               config);
  EXPECT_GT(ExpectSearchMatchesBruteForce(exact, grid, cells, o), 20);
}

TEST(ObservationModelTest, EachCellsValueDependsOnlyOnTheCell) {
  // The swept points' trees depend on the observation alone, not on the cells evaluated.
  const ObservationModel model = Model();
  const belief::PoseGrid grid = belief::PoseGrid::ForPrior({0, 0, 0}, 0.03, 0.03, 0.3);
  std::vector<int> cells;
  for (int cell = 0; cell < grid.num_cells(); cell += 7) cells.push_back(cell);
  const Observation o = ArmObservation(PokeAlongX(0.02));
  const ObservationLikelihood all = model.Evaluate(grid, cells, o);
  for (size_t n = 0; n < cells.size(); n += 97) {
    const ObservationLikelihood one = model.Evaluate(grid, std::vector<int>{cells[n]}, o);
    ASSERT_EQ(one.terms.size(), all.terms.size());
    for (size_t t = 0; t < all.terms.size(); ++t) {
      EXPECT_EQ(one.terms[t].residual_sigmas[0], all.terms[t].residual_sigmas[n]);
    }
  }
}

TEST(ObservationModelTest, AnEmptyObservationHasNoFactors) {
  const ObservationLikelihood likelihood =
      Model().EvaluatePoses(std::vector<TablePose>{{0, 0, 0}}, testing::EmptyObservation());
  EXPECT_TRUE(likelihood.terms.empty());
  EXPECT_EQ(likelihood.Total(), std::vector<double>{0.0});
}

TEST(ObservationModelTest, RejectsMalformedObservationsAndConfigs) {
  const ObservationModel model = Model();
  ContactReading bad = TipReading(model::Finger::kFinger1, {0, 0, 0}, Eigen::Vector3d::UnitX());
  bad.sensor = 99;
  EXPECT_THROWS_MESSAGE(model.LogLikelihood({0, 0, 0}, ArmObservation({}, {bad})), Error,
                        "Observation: arm contact 0 names sensor 99; the hand has 10 sensors");
  bad.sensor = 0;
  bad.normal_world = Eigen::Vector3d::Zero();
  EXPECT_THROWS_MESSAGE(
      model.LogLikelihood({0, 0, 0}, ArmObservation({}, {bad})), Error,
      "Observation: arm contact 0 needs a finite location and a finite non-zero normal");
  Observation mislabelled = testing::EmptyObservation();
  mislabelled.motions[2].motion = Motion::kArm;
  EXPECT_THROWS_MESSAGE(model.LogLikelihood({0, 0, 0}, mislabelled), Error,
                        "Observation: motions[2] is labelled arm, expected finger2");
  ObservationModelConfig config;
  config.sigma_penetration_m = 0.0;
  EXPECT_THROWS_MESSAGE(
      Model(config), Error,
      "ObservationModelConfig: sigma_penetration_m must be finite and > 0, got 0");
  config = {};
  config.num_threads = 0;
  EXPECT_THROWS_MESSAGE(Model(config), Error,
                        "ObservationModelConfig: num_threads must be >= 1, got 0");
}

TEST(ObservationModelTest, AFeltStopWithAReadingOrOnAFingerIsRefused) {
  const ObservationModel model = Model();
  Observation both = ArmObservation(
      PokeAlongX(0.0),
      {TipReading(model::Finger::kFinger1, {-0.5 * kSx, 0.0, kPalmZ}, -Eigen::Vector3d::UnitX())});
  both.motions[0].felt = true;
  EXPECT_THROWS_MESSAGE(model.LogLikelihood({0, 0, 0}, both), Error,
                        "the arm motion is felt at the wrist and has contacts");
  Observation finger = FeltPoke();
  finger.motions[0].felt = false;
  finger.motions[2].felt = true;
  EXPECT_THROWS_MESSAGE(model.LogLikelihood({0, 0, 0}, finger), Error,
                        "the finger2 motion is felt; only the arm's can be");
}

}  // namespace
}  // namespace tactex::estimation
