#include "tactex/estimation/transition_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "estimation/reference/transition_model.h"
#include "tactex/common/error.h"
#include "tactex/io/config_json.h"
#include "testing/expect_throws_message.h"
#include "testing/test_scenes.h"

namespace tactex::estimation {
namespace {

using belief::Axis;
using belief::Belief;
using belief::PoseGrid;
using geometry::DegToRad;
using geometry::kPi;
using geometry::TablePose;
using testing::TipReading;

const model::ObjectModel& Box() {
  static const model::ObjectModel* box =
      new model::ObjectModel(testing::BoxObject("test_box", {0.06, 0.04, 0.05}, 0.5));
  return *box;
}

model::Wrt InfoWrt() {
  model::Wrt wrt;
  wrt.name = "poke";
  wrt.kind = model::WrtKind::kInfo;
  return wrt;
}

model::Wrt ReorientWrt(double turn_rad) {
  model::Wrt wrt;
  wrt.name = "turn";
  wrt.kind = model::WrtKind::kReorient;
  wrt.reorient_rad = turn_rad;
  return wrt;
}

// A belief with all its mass in the grid's middle cell.
Belief PointMass(const PoseGrid& grid) {
  std::vector<double> weights(grid.num_cells(), 0.0);
  weights[grid.Index(
      {grid.count(Axis::kX) / 2, grid.count(Axis::kY) / 2, grid.count(Axis::kTheta) / 2})] = 1.0;
  return Belief(grid, weights);
}

// A push on the box's +x face (normal +x) at height 5 cm and lateral offset y.
Observation PushOnPlusXFace(double y = 0.0) {
  return testing::ArmObservation(
      {}, {TipReading(model::Finger::kFinger1, {0.06, y, 0.05}, Eigen::Vector3d::UnitX())});
}

// The paper's bump, directed along the contacts' net push: 1 cm per unit force, 1 rad per unit
// torque, spread by σb = 1 cm (the defaults are fitted zero-mean components instead).
TransitionModelConfig DirectedBump() {
  TransitionModelConfig config;
  config.bump_m_per_unit_force = 0.01;
  config.bump_rad_per_unit_torque = 1.0;
  config.sigma_bump_m = 0.01;
  return config;
}

double Sum(std::span<const double> values) {
  return std::accumulate(values.begin(), values.end(), 0.0);
}

TEST(TransitionModelTest, WithoutContactTheTransitionIsTheIdentity) {
  const TransitionModel model(Box());
  const Belief prior = Belief::FromGaussian({0.01, 0, 0.1}, 0.02, 0.02, 0.2,
                                            PoseGrid::ForPrior({0, 0, 0}, 0.02, 0.02, 0.2));
  const TransitionResult result =
      model.Apply(prior, InfoWrt(), prior.Map(), testing::EmptyObservation());
  EXPECT_FALSE(result.moved);
  EXPECT_EQ(result.dropped_mass, 0.0);
  ASSERT_TRUE(result.belief.grid() == prior.grid());
  EXPECT_TRUE(std::equal(prior.probabilities().begin(), prior.probabilities().end(),
                         result.belief.probabilities().begin()));
  // A re-orientation that grasped nothing moved nothing either.
  const TransitionResult missed =
      model.Apply(prior, ReorientWrt(kPi / 2), prior.Map(), testing::EmptyObservation());
  EXPECT_FALSE(missed.moved);
}

TEST(TransitionModelTest, BumpMovesAlongTheNetForceAndTurnsWithTheTorque) {
  const TransitionModel model(Box(), DirectedBump());
  // The push along −x through the centre of mass: translation only, by 1 cm per unit force.
  const TablePose straight = model.Bump({0, 0, 0}, PushOnPlusXFace(0.0));
  EXPECT_NEAR(straight.x_m, -0.01, 1e-12);
  EXPECT_NEAR(straight.y_m, 0.0, 1e-12);
  EXPECT_NEAR(straight.theta_rad, 0.0, 1e-12);
  // Off-centre at y = +3 cm: torque z = (r × F)_z = −0.03 · (−1) = +0.03, turning by 0.03 rad
  // about the centre of mass (which is over the origin, so the origin does not move with it).
  const TablePose offset = model.Bump({0, 0, 0}, PushOnPlusXFace(0.03));
  EXPECT_NEAR(offset.theta_rad, 0.03, 1e-12);
  EXPECT_NEAR(offset.x_m, -0.01, 1e-12);
  // Opposed pushes cancel.
  Observation squeeze = PushOnPlusXFace();
  squeeze.motions[1].contacts.push_back(
      TipReading(model::Finger::kFinger2, {-0.06, 0.0, 0.05}, -Eigen::Vector3d::UnitX()));
  const TablePose squeezed = model.Bump({0.02, 0.01, 0.4}, squeeze);
  EXPECT_NEAR(squeezed.x_m, 0.02, 1e-12);
  EXPECT_NEAR(squeezed.y_m, 0.01, 1e-12);
  EXPECT_NEAR(squeezed.theta_rad, 0.4, 1e-12);
}

TEST(TransitionModelTest, BumpComponentMovesMassInTheDirectionOfTheNetForce) {
  TransitionModelConfig config = DirectedBump();
  config.p_bump = 1.0;
  const TransitionModel model(Box(), config);
  const PoseGrid grid({0, 0, 0}, {31, 31, 25}, {0.03, 0.03, 0.3});  // 2 mm cells
  const Belief before = PointMass(grid);
  const TransitionResult result = model.Apply(before, InfoWrt(), before.Map(), PushOnPlusXFace());
  EXPECT_TRUE(result.moved);
  const TablePose mean = result.belief.Mean();
  EXPECT_NEAR(mean.x_m, -0.01, 1e-3);
  EXPECT_NEAR(mean.y_m, 0.0, 1e-9);
  EXPECT_NEAR(mean.theta_rad, 0.0, 1e-9);
  // σb = 1 cm spreads it along every axis (1 cm ~ 0.1 rad).
  const std::array<double, 3> variance = result.belief.Variance();
  EXPECT_NEAR(std::sqrt(variance[1]), 0.01, 0.0015);
  EXPECT_NEAR(std::sqrt(variance[2]), 0.1, 0.015);
}

TEST(TransitionModelTest, MixtureKeepsOneMinusPbNearTheOldPose) {
  TransitionModelConfig config = DirectedBump();
  config.p_bump = 0.3;
  config.sigma_stay_m = 0.0;  // The stayed component is exactly the old cell.
  const TransitionModel model(Box(), config);
  const PoseGrid grid({0, 0, 0}, {31, 31, 25}, {0.05, 0.05, 0.5});
  const Belief before = PointMass(grid);
  const Belief after = model.Apply(before, InfoWrt(), before.Map(), PushOnPlusXFace()).belief;
  const int old_cell = before.MapIndex();
  // The bumped component adds a little of its 1 cm-wide Gaussian, 1 cm away, to the old cell.
  EXPECT_GT(after.probability(old_cell), 0.7);
  EXPECT_LT(after.probability(old_cell), 0.72);
  EXPECT_NEAR(after.Mean().x_m, -0.3 * 0.01, 5e-4);
}

// The defaults, fitted to the objects' measured motion (docs/estimation.md), centre both
// components on the old pose: a push leaves the mean where it was and 1 − p_b of the mass in
// the old cell of a 2 mm grid, the rest spread by σb = 1.8 mm.
TEST(TransitionModelTest, TheFittedDefaultsKeepThePoseAndSpreadByMillimetres) {
  const TransitionModel model(Box());
  const PoseGrid grid({0, 0, 0}, {31, 31, 25}, {0.03, 0.03, 0.3});  // 2 mm cells
  const Belief before = PointMass(grid);
  const Belief after = model.Apply(before, InfoWrt(), before.Map(), PushOnPlusXFace()).belief;
  const TablePose mean = after.Mean();
  EXPECT_NEAR(mean.x_m, 0.0, 1e-9);
  EXPECT_NEAR(mean.y_m, 0.0, 1e-9);
  const double stayed = after.probability(before.MapIndex());
  EXPECT_GT(stayed, 0.83);
  EXPECT_LT(stayed, 0.83 + 0.17 * 0.5);
  const double spread = std::sqrt(after.Variance()[0]);
  EXPECT_GT(spread, 0.5e-3);
  EXPECT_LT(spread, 1.2e-3);  // √0.17 · 1.8 mm ≈ 0.74 mm, plus the cells' own width
}

TEST(TransitionModelTest, MassPushedOffTheGridIsDroppedAndTheRestRenormalized) {
  TransitionModelConfig config = DirectedBump();
  config.p_bump = 1.0;
  const TransitionModel model(Box(), config);
  const PoseGrid grid({0, 0, 0}, {11, 11, 11}, {0.011, 0.011, 0.11});  // 2 mm cells
  const Belief before = PointMass(grid);
  const TransitionResult result = model.Apply(before, InfoWrt(), before.Map(), PushOnPlusXFace());
  EXPECT_GT(result.dropped_mass, 0.3);
  EXPECT_NEAR(Sum(result.belief.probabilities()), 1.0, 1e-12);
  for (double p : result.belief.probabilities()) EXPECT_TRUE(std::isfinite(p));
}

// `tactex episode --uncertainty 1,1,1e-8` asked for a kernel of 10^9 cells (and 1e-300 cm
// overflowed its int reach and crashed): a spread of more cells than the grid holds is cut
// at the grid's extent.
TEST(TransitionModelTest, ASpreadOfBillionsOfCellsStaysOnTheGrid) {
  const TransitionModel model(Box());
  const PoseGrid grid({0, 0, 0}, {5, 5, 5}, {1e-12, 1e-12, 1e-12});
  const Belief before = PointMass(grid);
  const TransitionResult result = model.Apply(before, InfoWrt(), before.Map(), PushOnPlusXFace());
  EXPECT_NEAR(Sum(result.belief.probabilities()), 1.0, 1e-12);
  for (double p : result.belief.probabilities()) EXPECT_TRUE(std::isfinite(p));
}

TEST(TransitionModelTest, ReorientationSendsMostMassToTheTurnedPose) {
  TransitionModelConfig config;
  config.reorient_pivot = ReorientPivot::kCellCenterOfMass;
  const TransitionModel model(Box(), config);
  const double sigma = DegToRad(5);
  const PoseGrid grid = PoseGrid::ForPrior({0, 0, 0}, 0.01, 0.01, sigma);
  const Belief before = Belief::FromGaussian({0, 0, 0}, 0.01, 0.01, sigma, grid);
  const TransitionResult result =
      model.Apply(before, ReorientWrt(kPi / 2), before.Map(), PushOnPlusXFace());
  // ±15° cannot hold a 90° turn: the grid widened to cover both ends.
  ASSERT_TRUE(result.grid_changed);
  const PoseGrid& wide = result.belief.grid();
  EXPECT_GE(wide.half_span(Axis::kTheta), DegToRad(45 + 15));
  const std::vector<double> theta = result.belief.Marginal(Axis::kTheta);
  double near_turned = 0.0, near_start = 0.0;
  for (int k = 0; k < wide.count(Axis::kTheta); ++k) {
    const double value = wide.AxisValue(Axis::kTheta, k);
    if (std::abs(value - kPi / 2) < DegToRad(20)) near_turned += theta[k];
    if (std::abs(value) < DegToRad(12)) near_start += theta[k];
  }
  EXPECT_GT(near_turned, 0.4);  // The exact mode, 0.5, spread by 2 cm ~ 11°.
  EXPECT_GT(near_start, 0.15);  // The failed mode, 0.2.
  EXPECT_LT(near_start, 0.3);
  EXPECT_NEAR(Sum(result.belief.probabilities()), 1.0, 1e-12);
}

TEST(TransitionModelTest, ReorientationTurnsAboutTheCentreOfMassAtTheParameterization) {
  const TransitionModel model(Box());
  const model::Wrt turn = ReorientWrt(kPi / 2);
  // The box's centre of mass is over its origin, so at ŵ = (0.1, 0, 0) the pivot is there.
  const TablePose moved = model.Reorient({0.12, 0, 0}, turn, {0.1, 0, 0}, 1.0);
  EXPECT_NEAR(moved.x_m, 0.1, 1e-12);
  EXPECT_NEAR(moved.y_m, 0.02, 1e-12);
  EXPECT_NEAR(moved.theta_rad, kPi / 2, 1e-12);
  TransitionModelConfig config;
  config.reorient_pivot = ReorientPivot::kCellCenterOfMass;
  const TablePose in_place =
      TransitionModel(Box(), config).Reorient({0.12, 0, 0}, turn, {0.1, 0, 0}, 0.5);
  EXPECT_NEAR(in_place.x_m, 0.12, 1e-12);
  EXPECT_NEAR(in_place.theta_rad, kPi / 4, 1e-12);
}

// The mixture's arithmetic (the re-orientation's splat and covering grid, the bump's splat,
// the separable convolution) has been made faster several times; each time it must give the
// reference's numbers (tests/estimation/reference/, main at f3fc53e) bit for bit.
TEST(TransitionModelTest, TheMixturesAreTheReferencesBitForBit) {
  const PoseGrid wide = PoseGrid::ForPrior({0.01, -0.02, 0.3}, 0.03, 0.02, DegToRad(40));
  const PoseGrid fine = PoseGrid::ForPrior({0, 0, 0}, 0.01, 0.01, DegToRad(5));
  std::vector<Belief> beliefs = {
      Belief::FromGaussian({0.01, -0.02, 0.3}, 0.03, 0.02, DegToRad(40), wide),
      Belief::FromGaussian({0, 0, 0}, 0.01, 0.01, DegToRad(5), fine), PointMass(fine)};
  // A sparse belief: the wide one with most cells emptied.
  std::vector<double> sparse(beliefs[0].probabilities().begin(), beliefs[0].probabilities().end());
  for (size_t s = 0; s < sparse.size(); ++s) {
    if (s % 7 != 0) sparse[s] = 0.0;
  }
  beliefs.emplace_back(wide, std::move(sparse));
  int compared = 0;
  for (const TransitionModelConfig& library : {TransitionModelConfig{}, DirectedBump()}) {
    for (const ReorientPivot pivot :
         {ReorientPivot::kParameterization, ReorientPivot::kCellCenterOfMass}) {
      TransitionModelConfig config = library;
      config.reorient_pivot = pivot;
      // The same parameters (the two configs share every field's name but the push
      // model's, which the bump mixture does not use).
      nlohmann::json fields = io::ConfigToJson(config);
      for (const char* key :
           {"contact_motion", "push_samples", "push_friction_log_sigma", "push_pressure_log_sigma",
            "push_min_depth_m", "push_slack_m", "push_step_m", "push_max_cells", "sigma_push_m",
            "sigma_unexplained_m"}) {
        fields.erase(key);
      }
      const auto old = io::ConfigFromJson<reference::TransitionModelConfig>(fields);
      const TransitionModel model(Box(), config);
      const reference::TransitionModel reference(Box(), old);
      for (const Belief& belief : beliefs) {
        for (const model::Wrt& wrt : {InfoWrt(), ReorientWrt(kPi / 2), ReorientWrt(-0.7)}) {
          // With the default's zero gains the bumped component is the stayed one spread
          // wider, which the library no longer splats (the reference did, rounding each
          // cell's mass through trilinear weights of 1 and 0).
          if (wrt.kind == model::WrtKind::kInfo && config.bump_m_per_unit_force == 0.0) continue;
          const TablePose at{0.005, 0.01, 0.2};
          const TransitionResult a = model.Apply(belief, wrt, at, PushOnPlusXFace(0.01));
          const reference::TransitionResult b =
              reference.Apply(belief, wrt, at, PushOnPlusXFace(0.01));
          ASSERT_TRUE(a.belief.grid() == b.belief.grid()) << wrt.name << " " << compared;
          EXPECT_TRUE(std::equal(a.belief.probabilities().begin(), a.belief.probabilities().end(),
                                 b.belief.probabilities().begin(), b.belief.probabilities().end()))
              << wrt.name << " " << compared;
          EXPECT_EQ(a.dropped_mass, b.dropped_mass);
          ++compared;
        }
      }
    }
  }
  EXPECT_EQ(compared, 40);
}

TEST(TransitionModelTest, RejectsParametersOutOfRange) {
  TransitionModelConfig config;
  config.p_bump = 1.5;
  EXPECT_THROWS_MESSAGE(TransitionModel(Box(), config), Error,
                        "TransitionModelConfig: p_bump must be in [0, 1], got 1.5");
  config = {};
  config.sigma_bump_m = -0.01;
  EXPECT_THROWS_MESSAGE(TransitionModel(Box(), config), Error,
                        "TransitionModelConfig: sigma_bump_m must be finite and >= 0, got -0.01");
  config = {};
  config.reorient_failed_weight = config.reorient_exact_weight = config.reorient_partial_weight = 0;
  EXPECT_THROWS_MESSAGE(TransitionModel(Box(), config), Error,
                        "TransitionModelConfig: reorient_failed_weight + reorient_exact_weight + "
                        "reorient_partial_weight must be > 0, got 0");
}

// --- ContactMotion::kPush -------------------------------------------------------------------

// A box 12 × 12 × 20 cm (faces at x, y = ±0.06, top at z = 0.2), tall enough that the
// straight fingers meet its +x face side by side.
const testing::ObjectScene& PushBox() { return testing::BoxScene({0.06, 0.06, 0.10}, "push_box"); }

TransitionModelConfig PushConfig() {
  TransitionModelConfig config;
  config.contact_motion = ContactMotion::kPush;
  return config;
}

// The hand approaching along −x at height 0.1, `lateral_y_m` off the box's middle, its
// foremost point at x = `front_m`.
model::HandConfiguration HandFrontAt(double front_m, double lateral_y_m) {
  model::HandConfiguration config = testing::HandAt(
      {0.3, lateral_y_m, 0.10}, -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());
  const std::vector<Eigen::Isometry3d> links = testing::Hand().LinkPoses(config);
  double front = 1e9;
  for (const model::SurfaceSample& sample : testing::Hand().surface_samples()) {
    front = std::min(front, (links[sample.link] * sample.point_in_link).x());
  }
  config.hand_in_world.translation().x() += front_m - front;
  return config;
}

// The guarded move fires as the hand's front reaches the box's +x face (x = 0.06 at the
// origin) and the arm coasts `after_m` further along −x before it stops.
Observation PushAlongMinusX(double after_m, double lateral_y_m = 0.0) {
  const model::HandConfiguration start = HandFrontAt(0.20, lateral_y_m);
  const model::HandConfiguration fired = HandFrontAt(0.06, lateral_y_m);
  const model::HandConfiguration stop = HandFrontAt(0.06 - after_m, lateral_y_m);
  std::vector<model::HandConfiguration> path =
      testing::StraightPath(start, fired.hand_in_world.translation());
  path.back() = stop;  // Proprioception samples every 5 mm, then the stop.
  Observation observation = testing::ArmObservation(
      path,
      {TipReading(model::Finger::kFinger3, {0.06, lateral_y_m, 0.1}, Eigen::Vector3d::UnitX())});
  observation.motions[0].path_after_contact = {fired, stop};
  return observation;
}

TransitionModel PushModel(TransitionModelConfig config = PushConfig()) {
  return TransitionModel(PushBox().object, config, &testing::Hand(), &PushBox().sdf);
}

TEST(TransitionModelTest, PushAlongAStraightPathMovesThePoseByThePathAfterContact) {
  const TransitionModel model = PushModel();
  const PushOutcome outcome = model.Push({0, 0, 0}, PushAlongMinusX(0.02));
  ASSERT_TRUE(outcome.pushed);
  ASSERT_EQ(outcome.poses.size(), static_cast<size_t>(model.config().push_samples));
  for (const TablePose& pose : outcome.poses) {
    // The face ends where the hand's front stopped: 2 cm along the push, within the 2.5 mm
    // voxels and the resolution margins; the centred push barely turns it.
    EXPECT_NEAR(pose.x_m, -0.02, 0.004) << pose.ToString();
    EXPECT_NEAR(pose.y_m, 0.0, 0.004) << pose.ToString();
    EXPECT_LT(std::abs(pose.theta_rad), DegToRad(4.0)) << pose.ToString();
  }
}

TEST(TransitionModelTest, PushMovesTheBeliefAlongThePushAndLeavesItsSpread) {
  const TransitionModel model = PushModel();
  const PoseGrid grid = PoseGrid::ForPrior({0, 0, 0}, 0.01, 0.01, DegToRad(3.0));
  const Belief prior = PointMass(grid);
  const TransitionResult result = model.Apply(prior, InfoWrt(), prior.Map(), PushAlongMinusX(0.02));
  EXPECT_TRUE(result.moved);
  EXPECT_EQ(result.pushed_cells, 1);
  EXPECT_NEAR(result.pushed_mass, 1.0, 1e-12);
  const TablePose mean = result.belief.Mean();
  EXPECT_NEAR(mean.x_m, -0.02, 0.004);
  EXPECT_NEAR(mean.y_m, 0.0, 0.004);
}

TEST(TransitionModelTest, PathThatStopsAtFirstContactKeepsTheFittedMixture) {
  const PoseGrid grid = PoseGrid::ForPrior({0, 0, 0}, 0.01, 0.01, DegToRad(3.0));
  const Belief prior = Belief::FromGaussian({0, 0, 0}, 0.003, 0.003, DegToRad(1.0), grid);
  // The arm stops where its guard fired, the hand's front on the face at the origin: cells
  // farther than push_min_depth_m into the hand are the likelihood's to rule out, not pushed.
  Observation observation = PushAlongMinusX(0.0);
  const TransitionResult push = PushModel().Apply(prior, InfoWrt(), prior.Map(), observation);
  const TransitionResult bump =
      PushModel(TransitionModelConfig{}).Apply(prior, InfoWrt(), prior.Map(), observation);
  ASSERT_TRUE(push.moved);
  ASSERT_EQ(push.belief.num_cells(), bump.belief.num_cells());
  double pushed_mass = push.pushed_mass;
  // Only cells whose face lies behind the stop by more than push_min_depth_m are pushed, and
  // only by that much: the rest is the mixture, cell for cell.
  EXPECT_LT(pushed_mass, 0.5);
  double difference = 0.0;
  for (int s = 0; s < push.belief.num_cells(); ++s) {
    difference += std::abs(push.belief.probability(s) - bump.belief.probability(s));
  }
  EXPECT_LE(difference, 2.0 * pushed_mass + 1e-12);
  // At most push_max_cells cells are integrated, those with the most mass.
  TransitionModelConfig capped = PushConfig();
  capped.push_max_cells = 3;
  const TransitionResult few = PushModel(capped).Apply(prior, InfoWrt(), prior.Map(), observation);
  ASSERT_GT(push.pushed_cells, 3);
  EXPECT_EQ(few.pushed_cells, 3);
  EXPECT_LT(few.pushed_mass, pushed_mass);
  // Without a recorded path after contact (the geometric world's and the planner's nominal
  // observations) nothing is pushed: exactly the mixture.
  observation.motions[0].path_after_contact.clear();
  const TransitionResult unrecorded = PushModel().Apply(prior, InfoWrt(), prior.Map(), observation);
  EXPECT_EQ(unrecorded.pushed_cells, 0);
  for (int s = 0; s < bump.belief.num_cells(); ++s) {
    ASSERT_EQ(unrecorded.belief.probability(s), bump.belief.probability(s)) << s;
  }
}

TEST(TransitionModelTest, OffCentrePushTurnsThePoseTowardTheFreeSide) {
  const TransitionModel model = PushModel();
  // The hand 6 cm toward +y: only its −y edge meets the face, at y ≈ +0.035, pushing along
  // −x: the torque about the centre of mass is +z, and the box turns counter-clockwise.
  const PushOutcome outcome = model.Push({0, 0, 0}, PushAlongMinusX(0.02, 0.06));
  ASSERT_TRUE(outcome.pushed);
  for (const TablePose& pose : outcome.poses) {
    EXPECT_GT(pose.theta_rad, DegToRad(2.0)) << pose.ToString();
    EXPECT_LT(pose.x_m, -0.002) << pose.ToString();
  }
  // Mirrored, the box turns the other way.
  const PushOutcome mirrored = model.Push({0, 0, 0}, PushAlongMinusX(0.02, -0.06));
  ASSERT_TRUE(mirrored.pushed);
  for (const TablePose& pose : mirrored.poses) EXPECT_LT(pose.theta_rad, -DegToRad(2.0));
}

TEST(TransitionModelTest, LimitSurfaceOfAUniformSquareFootprintIsItsMeanRadius) {
  // The mean distance from the centre of a square of side a is 0.3826 a.
  const TransitionModel model = PushModel();
  EXPECT_NEAR(model.limit_surface_c_m(), 0.3826 * 0.12, 0.001);
  // The samples spread both parameters about their nominal values.
  const std::vector<std::pair<double, double>>& samples = model.push_parameters();
  double low = 1e9, high = 0;
  for (const auto& [friction, c] : samples) {
    low = std::min(low, friction);
    high = std::max(high, friction);
  }
  EXPECT_LT(low, PushBox().object.friction);
  EXPECT_GT(high, PushBox().object.friction);
}

TEST(TransitionModelTest, RejectsPushParametersOutOfRangeAndAPushWithoutGeometry) {
  TransitionModelConfig config = PushConfig();
  config.push_samples = 0;
  EXPECT_THROWS_MESSAGE(PushModel(config), Error, "push_samples must be in 1..64, got 0");
  config = PushConfig();
  config.push_step_m = 0.0;
  EXPECT_THROWS_MESSAGE(PushModel(config), Error, "push_step_m must be finite and > 0, got 0");
  config = PushConfig();
  config.push_max_cells = 0;
  EXPECT_THROWS_MESSAGE(PushModel(config), Error, "push_max_cells must be >= 1, got 0");
  config = PushConfig();
  config.sigma_unexplained_m = -0.01;
  EXPECT_THROWS_MESSAGE(PushModel(config), Error, "sigma_unexplained_m must be finite and >= 0");
  EXPECT_THROWS_MESSAGE(TransitionModel(PushBox().object, PushConfig()), Error,
                        "contact_motion push needs the hand and the object's SDF");
}

}  // namespace
}  // namespace tactex::estimation
