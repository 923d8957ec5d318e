#include "tactex/estimation/observation_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "estimation/test_scenes.h"
#include "tactex/belief/pose_grid.h"
#include "tactex/common/error.h"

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

const model::ObjectModel& Box() {
  static const model::ObjectModel* box = new model::ObjectModel(testing::BoxObject(kSx, kSy, kSz));
  return *box;
}

const geometry::SignedDistanceField& BoxSdf() {
  static const geometry::SignedDistanceField* sdf =
      new geometry::SignedDistanceField(testing::Sdf(Box().mesh));
  return *sdf;
}

// The exact signed distance to the test box at a point in its frame.
double BoxDistance(const Eigen::Vector3d& p) {
  const Eigen::Vector3d half(0.5 * kSx, 0.5 * kSy, 0.5 * kSz);
  const Eigen::Vector3d q = (p - Eigen::Vector3d(0, 0, 0.5 * kSz)).cwiseAbs() - half;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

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
  return ObservationModel(Hand(), Box(), BoxSdf(), config);
}

TEST(ObservationModelTest, ContactOnAFaceIsMostLikelyWhereTheFaceIs) {
  const ObservationModel model = Model();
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
  const ObservationModel model = Model();
  const Eigen::Vector3d on_face(0.5 * kSx, 0.0, 0.05);
  const Observation agrees =
      ArmObservation({}, {TipReading(model::Finger::kFinger1, on_face, Eigen::Vector3d::UnitX())});
  const Observation opposes =
      ArmObservation({}, {TipReading(model::Finger::kFinger1, on_face, -Eigen::Vector3d::UnitX())});
  // An angle of π at σn = 30°: (π / (π/6))² / 2 = 18.
  EXPECT_NEAR(model.LogLikelihood({0, 0, 0}, agrees) - model.LogLikelihood({0, 0, 0}, opposes),
              18.0, 0.1);
}

TEST(ObservationModelTest, PadReadingsUseThePadsWiderSigmas) {
  const ObservationModel model = Model();
  ContactReading pad;
  pad.sensor = Hand().SensorIndex("palm_pad");
  pad.kind = model::SensorKind::kPad;
  pad.location_world = {0.5 * kSx + 0.01, 0.0, kPalmZ};  // 1 cm off the face
  pad.normal_world = Eigen::Vector3d::UnitX();
  const Observation o = ArmObservation({}, {pad});
  const ObservationLikelihood likelihood =
      model.EvaluatePoses(std::vector<TablePose>{{0, 0, 0}}, o);
  ASSERT_EQ(likelihood.terms.size(), 1u);
  EXPECT_EQ(likelihood.terms[0].kind, TermKind::kContact);
  EXPECT_NEAR(likelihood.terms[0].residual_sigmas[0], 1.0, 0.02);  // 1 cm at σl = 1 cm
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
  EXPECT_THROW(model.LogLikelihood({0, 0, 0}, ArmObservation({}, {bad})), Error);
  bad.sensor = 0;
  bad.normal_world = Eigen::Vector3d::Zero();
  EXPECT_THROW(model.LogLikelihood({0, 0, 0}, ArmObservation({}, {bad})), Error);
  Observation mislabelled = testing::EmptyObservation();
  mislabelled.motions[2].motion = Motion::kArm;
  EXPECT_THROW(model.LogLikelihood({0, 0, 0}, mislabelled), Error);
  ObservationModelConfig config;
  config.sigma_penetration_m = 0.0;
  EXPECT_THROW(Model(config), Error);
  config = {};
  config.num_threads = 0;
  EXPECT_THROW(Model(config), Error);
}

}  // namespace
}  // namespace tactex::estimation
