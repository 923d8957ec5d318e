#include "tactex/estimation/filter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "testing/execution_context.h"
#include "testing/test_scenes.h"

namespace tactex::estimation {
namespace {

using belief::Axis;
using belief::Belief;
using belief::PoseGrid;
using geometry::DegToRad;
using geometry::TablePose;
using model::HandConfiguration;
using testing::ArmObservation;
using testing::Hand;
using testing::HandAt;
using testing::StraightPath;
using testing::TipReading;

// The box of most tests: 12 × 16 × 20 cm (faces at x = ±0.06, y = ±0.08, top z = 0.20), big
// enough that the fingers (5 cm to either side of the palm's centre) poke well into it.
constexpr double kSx = 0.12, kSy = 0.16, kSz = 0.20;
constexpr double kPalmZ = 0.10;

using Scene = testing::ObjectScene;

Eigen::Vector3d Half() { return {0.5 * kSx, 0.5 * kSy, 0.5 * kSz}; }

const Scene& BoxScene() { return testing::BoxScene(Half()); }

// A box with a wide +x face: 12 × 30 × 20 cm.
const Scene& WideBoxScene() { return testing::BoxScene({0.06, 0.15, 0.10}, "wide_box"); }

model::Wrt InfoWrt() {
  model::Wrt wrt;
  wrt.name = "info";
  wrt.kind = model::WrtKind::kInfo;
  return wrt;
}

// A filter for a box that does not move when touched.
FilterConfig FixedObject() {
  FilterConfig config;
  config.transition.p_bump = 0.0;
  config.transition.sigma_stay_m = 0.0;
  return config;
}

Belief Prior(double sigma_xy_m, double sigma_theta_rad, const TablePose& mean = {0, 0, 0}) {
  return Belief::FromGaussian(mean, sigma_xy_m, sigma_xy_m, sigma_theta_rad,
                              PoseGrid::ForPrior(mean, sigma_xy_m, sigma_xy_m, sigma_theta_rad));
}

void ExpectNormalizedAndFinite(const Belief& belief) {
  double sum = 0.0;
  for (double p : belief.probabilities()) {
    ASSERT_TRUE(std::isfinite(p));
    ASSERT_GE(p, 0.0);
    sum += p;
  }
  EXPECT_NEAR(sum, 1.0, 1e-9);
  EXPECT_TRUE(belief.Map().IsFinite());
}

double ExactBoxDistance(const Eigen::Vector3d& p) { return testing::BoxDistance(Half(), p); }

// The smallest signed distance from any hand sample on the path to the box at `pose`.
// The hand's surface samples in the world frame at every configuration of `path`.
std::vector<Eigen::Vector3d> SweptPoints(const std::vector<HandConfiguration>& path) {
  std::vector<Eigen::Vector3d> points;
  for (const HandConfiguration& config : path) {
    const std::vector<Eigen::Isometry3d> links = Hand().LinkPoses(config);
    for (const model::SurfaceSample& sample : Hand().surface_samples()) {
      points.push_back(links[sample.link] * sample.point_in_link);
    }
  }
  return points;
}

// How far the swept points stay outside the box at `pose` (negative: how deep they go).
double Clearance(const std::vector<Eigen::Vector3d>& swept_points, const TablePose& pose) {
  const Eigen::Isometry3d world_to_object = pose.ToIsometry().inverse();
  double clearance = 1e9;
  for (const Eigen::Vector3d& point : swept_points) {
    clearance = std::min(clearance, ExactBoxDistance(world_to_object * point));
  }
  return clearance;
}

// The hand pointing along +x at mid-height, its foremost point ending at x = `front_m`.
std::vector<HandConfiguration> PokeAlongX(double front_m, double y_m = 0.0) {
  HandConfiguration end =
      HandAt({0, y_m, kPalmZ}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());
  const std::vector<Eigen::Isometry3d> links = Hand().LinkPoses(end);
  double reach = -1e9;
  for (const model::SurfaceSample& sample : Hand().surface_samples()) {
    reach = std::max(reach, (links[sample.link] * sample.point_in_link).x());
  }
  end.hand_in_world.translation().x() += front_m - reach;
  HandConfiguration start = end;
  start.hand_in_world.translation().x() -= 0.2;
  return StraightPath(start, end.hand_in_world.translation());
}

TEST(FilterTest, FingertipContactOnAFaceConcentratesTheBeliefAlongItsNormalOnly) {
  const Scene& scene = WideBoxScene();
  const Filter filter(Hand(), scene.object, scene.sdf, testing::SharedContext(), FixedObject());
  const Belief prior = Prior(0.02, DegToRad(10));
  // A reading on the +x face (x = 0.06 at the true pose, the prior's mean), normal +x.
  const Observation touch = ArmObservation(
      {}, {TipReading(model::Finger::kFinger3, {0.06, 0.0, 0.05}, Eigen::Vector3d::UnitX())});
  const UpdateResult result = filter.Update(prior, InfoWrt(), prior.Map(), touch);
  ASSERT_TRUE(result.applied);
  EXPECT_TRUE(result.explained);
  EXPECT_EQ(result.recovery, Recovery::kNone);
  const std::array<double, 3> before = prior.Variance();
  const std::array<double, 3> after = result.belief.Variance();
  // Along the normal: σ from 2 cm to about σl (5 mm) with the x–θ coupling, ~6 mm.
  EXPECT_LT(after[0], 0.15 * before[0]);
  // Along the face: as wide as before.
  EXPECT_GT(after[1], 0.95 * before[1]);
  EXPECT_NEAR(result.belief.Mean().x_m, 0.0, 0.002);
  EXPECT_NEAR(result.belief.Mean().y_m, 0.0, 0.002);
  ExpectNormalizedAndFinite(result.belief);
}

TEST(FilterTest, NoContactSweepRemovesTheSweptCellsAndKeepsTheOthersRatios) {
  const Scene& scene = BoxScene();
  const Filter filter(Hand(), scene.object, scene.sdf, testing::SharedContext());
  const Belief prior = Prior(0.03, DegToRad(15));
  // The hand's front reaches x = −0.03: 3 cm into the box at the mean, touching nothing.
  const std::vector<HandConfiguration> path = PokeAlongX(-0.03);
  const UpdateResult result = filter.Update(prior, InfoWrt(), prior.Map(), ArmObservation(path));
  EXPECT_TRUE(result.explained);
  EXPECT_EQ(result.transition_dropped_mass, 0.0);  // No contact: the identity transition.
  ExpectNormalizedAndFinite(result.belief);

  const std::vector<Eigen::Vector3d> swept_points = SweptPoints(path);
  std::vector<double> clearances(prior.num_cells());
  for (int s = 0; s < prior.num_cells(); s += 41) {
    clearances[s] = Clearance(swept_points, prior.grid().CanonicalPose(s));
  }
  double untouched_ratio = -1.0;
  int swept = 0, untouched = 0;
  for (int s = 0; s < prior.num_cells(); s += 41) {
    const double clearance = clearances[s];
    const double ratio = result.belief.probability(s) / prior.probability(s);
    if (clearance >= 0.01) {
      // Cells the hand stayed 1 cm clear of all scale alike.
      if (untouched_ratio < 0) untouched_ratio = ratio;
      EXPECT_NEAR(ratio / untouched_ratio, 1.0, 1e-9) << prior.grid().CanonicalPose(s).ToString();
      ++untouched;
    }
  }
  ASSERT_GT(untouched, 50);
  for (int s = 0; s < prior.num_cells(); s += 41) {
    const double clearance = clearances[s];
    if (clearance <= -0.025) {
      // Cells the hand went 2.5 cm deep into lose (almost) all their mass.
      EXPECT_LT(result.belief.probability(s) / prior.probability(s), 1e-4 * untouched_ratio);
      ++swept;
    }
  }
  ASSERT_GT(swept, 50);
  // The mass moved toward +x, away from the hand.
  EXPECT_GT(result.belief.Mean().x_m, prior.Mean().x_m + 0.01);
}

TEST(FilterTest, SweepThatTouchesNoCellLeavesTheBeliefAsItWas) {
  const Scene& scene = BoxScene();
  const Filter filter(Hand(), scene.object, scene.sdf, testing::SharedContext());
  const Belief prior = Prior(0.02, DegToRad(10));
  const std::vector<HandConfiguration> far_away = PokeAlongX(-0.3, 0.4);
  const UpdateResult result =
      filter.Update(prior, InfoWrt(), prior.Map(), ArmObservation(far_away));
  EXPECT_TRUE(result.explained);
  for (int s = 0; s < prior.num_cells(); ++s) {
    ASSERT_NEAR(result.belief.probability(s), prior.probability(s),
                1e-15 + 1e-12 * prior.probability(s));
  }
}

TEST(FilterTest, InfeasibleObservationLeavesTheBeliefUnchanged) {
  const Scene& scene = BoxScene();
  const Filter filter(Hand(), scene.object, scene.sdf, testing::SharedContext());
  const Belief prior = Prior(0.02, DegToRad(10));
  Observation infeasible = ArmObservation(
      PokeAlongX(0.0),
      {TipReading(model::Finger::kFinger1, {-0.06, 0, 0.05}, -Eigen::Vector3d::UnitX())});
  infeasible.feasible = false;
  infeasible.infeasible_reason = "out of reach";
  const UpdateResult result = filter.Update(prior, InfoWrt(), prior.Map(), infeasible);
  EXPECT_FALSE(result.applied);
  EXPECT_TRUE(std::equal(prior.probabilities().begin(), prior.probabilities().end(),
                         result.belief.probabilities().begin()));
}

TEST(FilterTest, ContactFarFromEverySurfaceIsDroppedAndTheRestApplied) {
  const Scene& scene = WideBoxScene();
  const Filter filter(Hand(), scene.object, scene.sdf, testing::SharedContext(), FixedObject());
  const Belief prior = Prior(0.02, DegToRad(10));
  // A good reading on the +x face and one 10 cm from anything the belief allows.
  const Observation o = ArmObservation(
      {}, {TipReading(model::Finger::kFinger3, {0.06, 0.0, 0.05}, Eigen::Vector3d::UnitX()),
           TipReading(model::Finger::kFinger1, {0.3, 0.3, 0.05}, Eigen::Vector3d::UnitX())});
  const UpdateResult result = filter.Update(prior, InfoWrt(), prior.Map(), o);
  EXPECT_FALSE(result.explained);
  EXPECT_GT(result.best_residual_sigmas, 10.0);
  EXPECT_EQ(result.recovery, Recovery::kDroppedTerms);
  ASSERT_EQ(result.dropped_terms.size(), 1u);
  EXPECT_EQ(result.dropped_terms[0].contact, 1);
  EXPECT_EQ(result.dropped_terms[0].sensor, Hand().SensorIndex("f1_tip_site"));
  EXPECT_NE(result.message.find("f1_tip_site"), std::string::npos) << result.message;
  EXPECT_EQ(result.temper, 1.0);
  // The good reading still pins x.
  EXPECT_LT(result.belief.Variance()[0], 0.15 * prior.Variance()[0]);
  ExpectNormalizedAndFinite(result.belief);
}

// A stop felt at the wrist carries no tactile sensor; dropping it names it as such (the
// message once indexed the hand's sensors with the term's sensor, -1, and read past them).
TEST(FilterTest, AFeltStopFarFromEverySurfaceIsDroppedAndNamedAsTheWrists) {
  const Scene& scene = WideBoxScene();
  const Filter filter(Hand(), scene.object, scene.sdf, testing::SharedContext(), FixedObject());
  const Belief prior = Prior(0.02, DegToRad(10));
  Observation felt = ArmObservation(PokeAlongX(-0.3, 0.4));
  felt.motions[0].felt = true;
  const UpdateResult result = filter.Update(prior, InfoWrt(), prior.Map(), felt);
  EXPECT_FALSE(result.explained);
  EXPECT_EQ(result.recovery, Recovery::kDroppedTerms);
  ASSERT_EQ(result.dropped_terms.size(), 1u);
  EXPECT_EQ(result.dropped_terms[0].kind, estimation::TermKind::kFelt);
  EXPECT_EQ(result.dropped_terms[0].sensor, -1);
  EXPECT_NE(result.message.find("arm stop felt at the wrist"), std::string::npos) << result.message;
  ExpectNormalizedAndFinite(result.belief);
}

TEST(FilterTest, ReadingsNoSingleCellExplainsTogetherAreTempered) {
  const Scene& scene = BoxScene();
  const Filter filter(Hand(), scene.object, scene.sdf, testing::SharedContext(), FixedObject());
  const Belief prior = Prior(0.03, DegToRad(10));
  // Readings on the ±x faces 22 cm apart: each fits a box moved 5 cm, never both at once.
  const Observation o = ArmObservation(
      {}, {TipReading(model::Finger::kFinger1, {0.11, 0.0, 0.05}, Eigen::Vector3d::UnitX()),
           TipReading(model::Finger::kFinger2, {-0.11, 0.0, 0.05}, -Eigen::Vector3d::UnitX())});
  const UpdateResult result = filter.Update(prior, InfoWrt(), prior.Map(), o);
  EXPECT_FALSE(result.explained);
  EXPECT_EQ(result.recovery, Recovery::kTempered);
  EXPECT_TRUE(result.dropped_terms.empty());
  EXPECT_GT(result.temper, 0.0);
  EXPECT_LT(result.temper, 1.0);
  ExpectNormalizedAndFinite(result.belief);
  // Symmetric readings about x = 0: the belief stays centred.
  EXPECT_NEAR(result.belief.Mean().x_m, 0.0, 0.003);
}

TEST(FilterTest, AReadingNoPoseExplainsAfterAPushWidensTheBeliefInsteadOfStayingConfident) {
  const Scene& scene = BoxScene();
  FilterConfig push;
  push.transition.contact_motion = ContactMotion::kPush;
  const Filter pushing(Hand(), scene.object, scene.sdf, testing::SharedContext(), push);
  const Filter bumping(Hand(), scene.object, scene.sdf, testing::SharedContext());
  // Confident (3 mm, 2 deg) about the origin on a grid wide enough for the truth, and a
  // reading on the +x face 5 cm beyond where that belief puts it (its support, above the
  // threshold, reaches ~2 cm): the box moved unseen.
  const Belief prior = Belief::FromGaussian({0, 0, 0}, 0.003, 0.003, DegToRad(2.0),
                                            PoseGrid::ForPrior({0, 0, 0}, 0.03, 0.03, 0.2));
  const Observation o = ArmObservation(
      {}, {TipReading(model::Finger::kFinger3, {0.11, 0.0, 0.05}, Eigen::Vector3d::UnitX())});
  const UpdateResult bumped = bumping.Update(prior, InfoWrt(), prior.Map(), o);
  const UpdateResult widened = pushing.Update(prior, InfoWrt(), prior.Map(), o);
  EXPECT_FALSE(bumped.explained);
  EXPECT_FALSE(bumped.widened);
  ASSERT_TRUE(widened.widened);
  EXPECT_GT(widened.unexplained_before_widening_sigmas, bumped.best_residual_sigmas - 1e-9);
  // The bump model drops the reading and stays where it was; the widened belief moves toward
  // the reading and is less sure of x.
  EXPECT_NEAR(bumped.belief.Mean().x_m, 0.0, 0.002);
  EXPECT_GT(widened.belief.Mean().x_m, 0.03);
  EXPECT_LT(widened.best_residual_sigmas, bumped.best_residual_sigmas);
  ExpectNormalizedAndFinite(widened.belief);
}

TEST(FilterTest, BeliefStaysNormalizedAndFiniteThroughTenUpdates) {
  const Scene& scene = BoxScene();
  const Filter filter(Hand(), scene.object, scene.sdf, testing::SharedContext());
  Belief belief = Prior(0.03, DegToRad(15));
  const auto touch = [](model::Finger finger, const Eigen::Vector3d& at, const Eigen::Vector3d& n) {
    return ArmObservation({}, {TipReading(finger, at, n)});
  };
  const std::vector<Observation> observations = {
      touch(model::Finger::kFinger1, {0.06, 0.0, 0.05}, Eigen::Vector3d::UnitX()),
      ArmObservation(PokeAlongX(-0.2)),
      // Ten centimetres from any surface the belief allows.
      touch(model::Finger::kFinger2, {0.3, 0.3, 0.05}, Eigen::Vector3d::UnitY()),
      touch(model::Finger::kFinger3, {0.0, 0.08, 0.05}, Eigen::Vector3d::UnitY()),
      // On the table, far from the box.
      touch(model::Finger::kFinger1, {0.0, 0.25, 0.0}, Eigen::Vector3d::UnitZ()),
      ArmObservation(PokeAlongX(-0.065), {TipReading(model::Finger::kFinger1, {-0.06, 0.0, 0.06},
                                                     -Eigen::Vector3d::UnitX())}),
      // A sweep straight through where the belief now puts the box, touching nothing.
      ArmObservation(PokeAlongX(0.1)),
      touch(model::Finger::kFinger2, {0.0, -0.04, 0.2}, Eigen::Vector3d::UnitZ()),
      touch(model::Finger::kFinger3, {0.06, 0.0, 0.05}, Eigen::Vector3d::UnitX()),
      testing::EmptyObservation(),
  };
  int unexplained = 0;
  for (const Observation& o : observations) {
    const UpdateResult result = filter.Update(belief, InfoWrt(), belief.Map(), o);
    ExpectNormalizedAndFinite(result.belief);
    EXPECT_TRUE(std::isfinite(result.log_evidence));
    if (!result.explained) {
      ++unexplained;
      EXPECT_NE(result.recovery, Recovery::kNone);
      EXPECT_FALSE(result.message.empty());
    }
    belief = result.belief;
  }
  EXPECT_GE(unexplained, 3);
  // The consistent readings still located the box.
  EXPECT_NEAR(belief.Map().x_m, 0.0, 0.01);
  EXPECT_NEAR(belief.Map().y_m, 0.0, 0.01);
}

TEST(FilterTest, ReorientationWeighsTheGraspContactsBeforeTheTurn) {
  const Scene& scene = BoxScene();
  FilterConfig config;
  config.transition.reorient_pivot = ReorientPivot::kCellCenterOfMass;
  const Filter filter(Hand(), scene.object, scene.sdf, testing::SharedContext(), config);
  const Belief prior = Prior(0.02, DegToRad(10));
  model::Wrt turn;
  turn.name = "turn";
  turn.kind = model::WrtKind::kReorient;
  turn.reorient_rad = geometry::kPi / 2;
  const Observation grasp = ArmObservation(
      {}, {TipReading(model::Finger::kFinger1, {0.06, 0.0, 0.05}, Eigen::Vector3d::UnitX())});
  const UpdateResult result = filter.Update(prior, turn, prior.Map(), grasp);
  EXPECT_TRUE(result.grid_changed);

  // By hand: weigh the prior by the likelihood, then turn.
  const std::vector<int> cells = prior.Support();
  const ObservationLikelihood likelihood =
      filter.observation_model().Evaluate(prior.grid(), cells, grasp);
  const std::vector<double> log_likelihood = likelihood.Total();
  const double best = *std::max_element(log_likelihood.begin(), log_likelihood.end());
  std::vector<double> weights(prior.num_cells(), 0.0);
  for (size_t n = 0; n < cells.size(); ++n) {
    weights[cells[n]] = prior.probability(cells[n]) * std::exp(log_likelihood[n] - best);
  }
  const Belief expected = filter.transition_model()
                              .Apply(Belief(prior.grid(), weights), turn, prior.Map(), grasp)
                              .belief;
  ASSERT_TRUE(expected.grid() == result.belief.grid());
  for (int s = 0; s < expected.num_cells(); ++s) {
    ASSERT_NEAR(result.belief.probability(s), expected.probability(s), 1e-12);
  }
}

TEST(FilterConfigTest, ValidationNamesTheModelAndFieldThatAreOutOfRange) {
  FilterConfig config;
  std::string error;
  EXPECT_TRUE(config.IsValid(&error)) << error;
  config.transition.p_bump = 1.5;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_EQ(error, "transition.p_bump must be in [0, 1], got 1.5");
  config = {};
  config.observation.leaf_radius_m = 0.0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_EQ(error, "observation.leaf_radius_m must be finite and > 0, got 0");
  config = {};
  config.explain_sigmas = -2.0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_EQ(error, "explain_sigmas must be finite and > 0, got -2");
}

}  // namespace
}  // namespace tactex::estimation
