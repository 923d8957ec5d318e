#include "tactex/world/mujoco_world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tactex/common/error.h"
#include "tactex/experiment/episode.h"
#include "testing/expect_throws_message.h"
#include "testing/hands.h"
#include "testing/shipped.h"
#include "testing/temp_dir.h"
#include "testing/test_objects.h"

namespace tactex::world {
namespace {

using estimation::Motion;
using geometry::TablePose;

using testing::Hand;
using testing::ShippedObject;

// A box too heavy for the arm's 60 N to move: it stands still like a fixture.
model::ObjectModel FixedBox() {
  return testing::BoxObject("fixed_box", Eigen::Vector3d(0.05, 0.05, 0.05), 80.0);
}

TEST(MujocoWorldTest, GuardedMoveStopsAtFirstContactOnTheFaceItTouched) {
  const model::ObjectModel box = FixedBox();
  // Approaching the box's -x face (x = -0.05) along +x with finger 3 up: fingers 1 and 2 hang
  // 5 cm below the palm, at the box's mid-height, and their tips lead the hand to the face;
  // finger 3 passes above the box.
  const model::Wrt wrt = testing::StraightWrt("push_x", {-0.30, 0, 0.10}, {0.0, 0, 0.10},
                                              {1, 0, 0}, {0, 0, 1});
  MujocoWorld world(box, Hand(), TablePose{0.1, 0.05, 0.0}, 7);
  const estimation::Observation observation = world.Execute(wrt, TablePose{0.1, 0.05, 0.0});
  ASSERT_TRUE(observation.feasible) << observation.infeasible_reason;
  const auto& arm = observation.motions[static_cast<int>(Motion::kArm)];
  ASSERT_FALSE(arm.contacts.empty());
  const double face_x = 0.1 - 0.05;
  for (const auto& reading : arm.contacts) {
    if (reading.kind != model::SensorKind::kFingertip) continue;
    EXPECT_NEAR(reading.location_world.x(), face_x, 0.005) << Hand().sensors()[reading.sensor].name;
    EXPECT_LT(reading.normal_world.x(), -0.7);  // the face's outward normal is -x
  }
  // The hand stopped at the contact rather than pushing on: no fingertip went past the face.
  for (int f = 0; f < model::kNumFingers; ++f) {
    const Eigen::Vector3d tip = Hand().FingertipPosition(arm.stop, static_cast<model::Finger>(f));
    EXPECT_LT(tip.x(), face_x + 0.005);
  }
  EXPECT_NEAR(world.TruePose().x_m, 0.1, 0.002);
}

TEST(MujocoWorldTest, TheArmRecordsItsPathFromTheGuardFiringToItsStop) {
  const model::ObjectModel box = FixedBox();
  const model::Wrt wrt =
      testing::StraightWrt("push_x", {-0.30, 0, 0.10}, {0.0, 0, 0.10}, {1, 0, 0}, {0, 0, 1});
  MujocoWorld world(box, Hand(), TablePose{0.1, 0.05, 0.0}, 7);
  const estimation::Observation observation = world.Execute(wrt, TablePose{0.1, 0.05, 0.0});
  ASSERT_TRUE(observation.feasible) << observation.infeasible_reason;
  const auto& arm = observation.motions[static_cast<int>(Motion::kArm)];
  ASSERT_FALSE(arm.contacts.empty());
  // Proprioception from the moment the guard fired to the stop after the hold: the stop
  // last, the firing no farther back than a few millimetres of coasting along +x.
  ASSERT_EQ(arm.path_after_contact.size(), 2u);
  const Eigen::Vector3d fired = arm.path_after_contact.front().hand_in_world.translation();
  const Eigen::Vector3d stop = arm.path_after_contact.back().hand_in_world.translation();
  EXPECT_TRUE(arm.path_after_contact.back().hand_in_world.isApprox(arm.stop.hand_in_world));
  EXPECT_GE(stop.x() - fired.x(), -1e-4);
  EXPECT_LT((stop - fired).norm(), 0.01);
  // A finger that closes without its own guard firing records none.
  for (int f = 1; f < estimation::kNumMotions; ++f) {
    const auto& finger = observation.motions[f];
    EXPECT_EQ(finger.path_after_contact.empty(), finger.contacts.empty()) << f;
  }
}

TEST(MujocoWorldTest, TheTruthRecordsWhereEachPhaseLeftTheObject) {
  const model::ObjectModel box = FixedBox();
  const model::Wrt wrt = testing::StraightWrt("push_x", {-0.30, 0, 0.10}, {0.0, 0, 0.10},
                                              {1, 0, 0}, {0, 0, 1});
  MujocoWorld world(box, Hand(), TablePose{0.1, 0.05, 0.0}, 7);
  ASSERT_TRUE(world.Execute(wrt, TablePose{0.1, 0.05, 0.0}).feasible);
  const ActionTruth& truth = world.last_truth();
  ASSERT_TRUE(truth.phases.has_value());
  // The fixture does not move, so every phase ends where the action began.
  for (const TablePose& pose : {truth.phases->approach, truth.phases->stop, truth.phases->fingers}) {
    EXPECT_NEAR(pose.x_m, truth.object_before.x_m, 0.002) << pose.ToString();
    EXPECT_NEAR(pose.y_m, truth.object_before.y_m, 0.002) << pose.ToString();
  }
  // An action that does not run has no phases.
  const model::Wrt far = testing::StraightWrt("far", {-3.0, 0, 0.10}, {-2.7, 0, 0.10}, {1, 0, 0},
                                              {0, 0, 1});
  ASSERT_FALSE(world.Execute(far, TablePose{0.1, 0.05, 0.0}).feasible);
  EXPECT_FALSE(world.last_truth().phases.has_value());
}

TEST(MujocoWorldTest, PadContactReportsThePadCentre) {
  // A narrow post, taller than the fingers are long, passes between the open fingers and
  // meets the palm pad from below.
  const model::ObjectModel post =
      testing::BoxObject("post", Eigen::Vector3d(0.008, 0.008, 0.125), 80.0);
  const model::Wrt wrt = testing::StraightWrt("down", {0, 0, 0.40}, {0, 0, 0.20}, {0, 0, -1},
                                              {0, 1, 0});
  MujocoWorld world(post, Hand(), TablePose{0.0, 0.0, 0.0}, 3);
  const estimation::Observation observation = world.Execute(wrt, TablePose{0.0, 0.0, 0.0});
  const auto& arm = observation.motions[static_cast<int>(Motion::kArm)];
  const int palm_pad = Hand().SensorIndex("palm_pad");
  bool found = false;
  for (const auto& reading : arm.contacts) {
    if (reading.sensor != palm_pad) continue;
    found = true;
    const model::SensorInfo& info = Hand().sensors()[palm_pad];
    const Eigen::Vector3d centre =
        Hand().LinkPoses(arm.stop)[info.link] * info.site_in_link.translation();
    EXPECT_LT((reading.location_world - centre).norm(), 1e-3);
    EXPECT_FALSE(reading.normal_measured);
    EXPECT_GT(reading.normal_world.z(), 0.9);  // the post's top faces up, toward the palm
  }
  std::string fired;
  for (const auto& reading : arm.contacts) fired += Hand().sensors()[reading.sensor].name + " ";
  EXPECT_TRUE(found) << "the palm pad did not fire; fired: " << fired << "; palm stopped at z "
                     << arm.stop.hand_in_world.translation().z();
  EXPECT_NEAR(arm.stop.hand_in_world.translation().z(), 0.25, 0.01);
}

TEST(MujocoWorldTest, ContactOnAnUnsensedSurfaceProducesNoReading) {
  // With the fingers curled to 90°, the backs of the medial links face the box top and meet
  // it first: those surfaces carry no sensor, so the hand presses on without a reading.
  const model::ObjectModel box = FixedBox();
  const model::Wrt wrt = testing::StraightWrt("curled_down", {0, 0, 0.30}, {0, 0, 0.10},
                                              {0, 0, -1}, {0, 1, 0}, 0.0, geometry::DegToRad(90));
  MujocoWorld world(box, Hand(), TablePose{0.0, 0.0, 0.0}, 5);
  const estimation::Observation observation = world.Execute(wrt, TablePose{0.0, 0.0, 0.0});
  EXPECT_GT(world.last_truth().unsensed_contacts, 0);
  for (const auto& reading : observation.motions[0].contacts) {
    const model::SensorInfo& info = Hand().sensors()[reading.sensor];
    ADD_FAILURE() << "unexpected reading on " << info.name;
  }
}

TEST(MujocoWorldTest, CanGoalGraspAtTheTruePoseLiftsTheCan) {
  const model::ObjectModel& can = ShippedObject("can");
  const TablePose pose{0.03, -0.02, 0.4};
  MujocoWorld world(can, Hand(), pose, 11);
  const GraspOutcome outcome = world.GraspAndLift(can.goal(), pose);
  ASSERT_TRUE(outcome.observation.feasible) << outcome.observation.infeasible_reason;
  EXPECT_GT(outcome.observation.num_contacts(), 0);
  EXPECT_TRUE(experiment::InGoal(can, world.last_truth(), pose, outcome.observation.feasible));
  EXPECT_TRUE(outcome.lifted);
}

// The object's goal grasp at its true pose, then lift: whether it lifted, and where the
// whole action left it.
struct LiftResult {
  bool lifted = false;
  TablePose after;
  bool operator==(const LiftResult& o) const {
    return lifted == o.lifted && after.x_m == o.after.x_m && after.y_m == o.after.y_m &&
           after.theta_rad == o.after.theta_rad;
  }
};
LiftResult GoalLift(const model::ObjectModel& object, const MujocoWorldOptions& options = {}) {
  const TablePose pose{0.0, 0.0, 0.0};
  MujocoWorld world(object, Hand(), pose, 11, options);
  const GraspOutcome outcome = world.GraspAndLift(object.goal(), pose);
  EXPECT_TRUE(outcome.observation.feasible) << outcome.observation.infeasible_reason;
  return {outcome.lifted, world.TruePose()};
}

TEST(MujocoWorldTest, TheObjectsFrictionIsWhatTheHandGripsWith) {
  // The box's goal pinches it across its narrow sides from above. MuJoCo gives two geoms of
  // one priority the larger of their frictions, so the hand's 1.0 used to rule every object
  // below it: the box at 0.1 and at 0.6 lifted bit for bit alike.
  model::ObjectModel slippery = ShippedObject("box");
  slippery.friction = 0.07;
  model::ObjectModel grippy = ShippedObject("box");
  grippy.friction = 0.6;
  EXPECT_TRUE(GoalLift(grippy).lifted);
  // The pinch squeezes 47 N in all (finger 3 rests on its joint limit), so 0.4 kg (3.9 N)
  // holds from a friction of 0.083 up: at 0.07 it slips out (0.08 slipped; 0.1 held, as
  // Coulomb's law has it, once the servo's damping no longer shook the hand).
  EXPECT_FALSE(GoalLift(slippery).lifted);
}

TEST(MujocoWorldTest, WorldOptionsScaleTheWorldsPhysicsAsAnEditedObjectWould) {
  const model::ObjectModel& can = ShippedObject("can");
  MujocoWorldOptions scaled;
  scaled.object_friction_scale = 0.2;
  scaled.object_mass_scale = 2.0;
  scaled.table_friction_scale = 0.5;
  model::ObjectModel edited = can;
  edited.friction = can.friction * 0.2;
  edited.mass_kg = can.mass_kg * 2.0;
  edited.table_friction = can.table_friction * 0.5;
  const LiftResult scaled_result = GoalLift(can, scaled);
  EXPECT_TRUE(scaled_result == GoalLift(edited));
  EXPECT_FALSE(scaled_result == GoalLift(can));
  // The model the estimator is given stays nominal.
  EXPECT_EQ(can.friction, 0.5);
  EXPECT_EQ(can.mass_kg, 0.35);
}

TEST(MujocoWorldTest, CanGoalGraspAimedFifteenCentimetresAwayTouchesNothing) {
  const model::ObjectModel& can = ShippedObject("can");
  const TablePose pose{0.0, 0.0, 0.0};
  MujocoWorld world(can, Hand(), pose, 13);
  const estimation::Observation observation = world.Execute(can.goal(), TablePose{0.15, 0.0, 0.0});
  ASSERT_TRUE(observation.feasible) << observation.infeasible_reason;
  // With no can between them the closing fingers may reach the table, an honest reading;
  // nothing may touch the can.
  for (const auto& motion : observation.motions) {
    for (const auto& reading : motion.contacts) {
      EXPECT_LT(reading.location_world.z(), 0.01) << Hand().sensors()[reading.sensor].name
                                                   << " fired above the table";
    }
  }
  EXPECT_EQ(world.last_truth().unsensed_contacts, 0);
  const TablePose after = world.TruePose();
  EXPECT_NEAR(after.x_m, 0.0, 1e-3);
  EXPECT_NEAR(after.y_m, 0.0, 1e-3);
}

TEST(MujocoWorldTest, SameSeedGivesTheSameObservation) {
  const model::ObjectModel& can = ShippedObject("can");
  const TablePose pose{0.01, 0.0, 0.0};
  auto run = [&] {
    MujocoWorld world(can, Hand(), pose, 99);
    return world.Execute(can.goal(), TablePose{0.0, 0.0, 0.0});
  };
  const estimation::Observation a = run();
  const estimation::Observation b = run();
  ASSERT_EQ(a.num_contacts(), b.num_contacts());
  for (int m = 0; m < estimation::kNumMotions; ++m) {
    for (size_t c = 0; c < a.motions[m].contacts.size(); ++c) {
      EXPECT_EQ(a.motions[m].contacts[c].location_world, b.motions[m].contacts[c].location_world);
    }
  }
}

TEST(MujocoWorldTest, WrtOutsideTheWorkspaceIsInfeasibleAndMovesNothing) {
  const model::ObjectModel& can = ShippedObject("can");
  MujocoWorld world(can, Hand(), TablePose{0.0, 0.0, 0.0}, 1);
  // Aimed 1.5 m away: beyond the arm's reach.
  const estimation::Observation observation = world.Execute(can.goal(), TablePose{1.5, 0.0, 0.0});
  EXPECT_FALSE(observation.feasible);
  EXPECT_NE(observation.infeasible_reason.find("reach"), std::string::npos)
      << observation.infeasible_reason;
  EXPECT_EQ(observation.num_contacts(), 0);
}

TEST(MujocoWorldTest, OptionsOutOfRangeAreRefusedByTheirPath) {
  const model::ObjectModel& can = ShippedObject("can");
  MujocoWorldOptions options;
  options.arm_speed_mps = std::nan("");
  EXPECT_THROWS_MESSAGE(
      MujocoWorld(can, Hand(), TablePose{0.0, 0.0, 0.0}, 1, options), Error,
      testing::Exactly("MujocoWorldOptions: arm_speed_mps must be finite and > 0, got nan"));
  options = {};
  options.object_mass_scale = 0.0;
  EXPECT_THROWS_MESSAGE(
      MujocoWorld(can, Hand(), TablePose{0.0, 0.0, 0.0}, 1, options), Error,
      testing::Exactly("MujocoWorldOptions: object_mass_scale must be finite and > 0, got 0"));
  options = {};
  options.motion.start_position_m.x() = INFINITY;
  EXPECT_THROWS_MESSAGE(
      MujocoWorld(can, Hand(), TablePose{0.0, 0.0, 0.0}, 1, options), Error,
      testing::Exactly("MujocoWorldOptions: motion.start_position_m must be finite, got (inf, "
                       "-0.3, 0.45)"));
}

// How far the can slides during `poke_top` aimed at the origin with it 2.7 cm off: the poke
// lands finger 3's tip on the can's top, 2 cm off its axis, and the hand holds there for the
// 2 s the other fingers take to close.
double CanPokeTopSlideM(const MujocoWorldOptions& options) {
  const model::ObjectModel& can = ShippedObject("can");
  MujocoWorld world(can, Hand(), TablePose{-0.0225, -0.0144, geometry::DegToRad(-41.0)}, 3,
                    options);
  const estimation::Observation observation =
      world.Execute(can.FindWrt("poke_top"), TablePose{0.0, 0.0, 0.0});
  EXPECT_GT(observation.num_contacts(), 0);
  const ActionTruth& truth = world.last_truth();
  return std::hypot(truth.object_after.x_m - truth.object_before.x_m,
                    truth.object_after.y_m - truth.object_before.y_m);
}

TEST(MujocoWorldTest, ServoDampingAboveTheHandsInertiaPerStepDoesNotRingTheHeldHand) {
  // 1.5 N m s/rad at 2 ms is 1.54 times the hand's smallest rotational inertia per step:
  // applied once per step, such damping rang the held hand by ±0.7° at 170 Hz and walked the
  // can 11 mm under a resting fingertip. Integrated implicitly (the free joint's damping) it
  // holds the hand still.
  MujocoWorldOptions options;
  options.arm_rot_damping_nmsprad = 1.5;
  EXPECT_LT(CanPokeTopSlideM(options), 0.002);
}

TEST(MujocoWorldTest, ASweepWithItsFingersInARowTouchesTheTeaBoxWithoutFlingingIt) {
  // A draw of the high prior (issue 13): the sweep's distal pad meets the tea box 5 cm past
  // the aim. With the servo's damping applied once per step the hand, its fingers spread
  // 180° in a row, rang ±1.5° at 38 Hz; the pad met the box at 0.44 m/s, not the palm's
  // 0.1, and flung it 10 mm and 7°.
  const model::ObjectModel& tea_box = ShippedObject("tea_box");
  MujocoWorld world(tea_box, Hand(), TablePose{-0.00744, 0.05344, geometry::DegToRad(-2.665)}, 1);
  const estimation::Observation observation =
      world.Execute(tea_box.FindWrt("sweep"), TablePose{0.0, 0.0, 0.0});
  ASSERT_GT(observation.num_contacts(), 0);
  const ActionTruth& truth = world.last_truth();
  EXPECT_LT(std::hypot(truth.object_after.x_m - truth.object_before.x_m,
                       truth.object_after.y_m - truth.object_before.y_m),
            0.005);
  EXPECT_LT(std::abs(truth.object_after.theta_rad - truth.object_before.theta_rad),
            geometry::DegToRad(3.0));
}

TEST(MujocoWorldTest, AFingertipRestingOnTheCanTopDoesNotWalkIt) {
  // With a servo that rang (the rotational damping above its one-step bound) the can walked
  // 11 mm under the tip.
  EXPECT_LT(CanPokeTopSlideM(MujocoWorldOptions{}), 0.002);
}

TEST(MujocoWorldTest, TheWristSensorStopsAGuardedMoveThatAKnuckleWouldPush) {
  // The can 6.4 cm off toward -y (a draw of the high prior, `tactex pushes --object can
  // --seed 5`): the grasp's descent meets it with finger 3's unsensed knuckle.
  const model::ObjectModel& can = ShippedObject("can");
  const TablePose truth{-0.0002, -0.0638, geometry::DegToRad(22.56)};
  const model::Wrt& grasp = can.FindWrt("grasp");
  MujocoWorldOptions paper;
  paper.wrist.enabled = false;
  MujocoWorld without(can, Hand(), truth, 1, paper);
  const estimation::Observation unfelt = without.Execute(grasp, TablePose{0.0, 0.0, 0.0});
  EXPECT_FALSE(unfelt.felt());
  const auto moved = [](const ActionTruth& t) {
    return std::hypot(t.object_after.x_m - t.object_before.x_m,
                      t.object_after.y_m - t.object_before.y_m);
  };
  // (4.7 cm, until a pad fired.)
  EXPECT_GT(moved(without.last_truth()), 0.03) << "the paper's hand pushes it on";

  MujocoWorld with(can, Hand(), truth, 1);
  const estimation::Observation felt = with.Execute(grasp, TablePose{0.0, 0.0, 0.0});
  EXPECT_TRUE(felt.felt());
  EXPECT_TRUE(felt.motions[0].contacts.empty());
  EXPECT_LT(moved(with.last_truth()), 0.002);
  // It stopped where the knuckle met the can, 4.5 cm before the paper's hand did.
  EXPECT_LT(felt.motions[0].stop.hand_in_world.translation().y(),
            unfelt.motions[0].stop.hand_in_world.translation().y() - 0.03);
}

TEST(MujocoWorldTest, ASweepThatKeepsItsFingersTouchesWithoutPushing) {
  // Issue 13's tea box 3.6 cm off: swept with the fingers closing after the pad fired, it
  // moved 9.0 mm and 3.4 deg; the shipped sweep keeps its fingers (Wrt::close_fingers).
  const model::ObjectModel& tea_box = ShippedObject("tea_box");
  const model::Wrt& sweep = tea_box.FindWrt("sweep");
  ASSERT_FALSE(sweep.close_fingers);
  MujocoWorld world(tea_box, Hand(), TablePose{0.03, 0.02, geometry::DegToRad(20.0)}, 1);
  const estimation::Observation observation = world.Execute(sweep, TablePose{0.0, 0.0, 0.0});
  ASSERT_GT(observation.num_contacts(), 0);
  for (int f = 0; f < model::kNumFingers; ++f) {
    EXPECT_TRUE(observation.motions[f + 1].contacts.empty());
    EXPECT_NEAR(observation.motions[f + 1].stop.flex_rad[f],
                observation.motions[0].stop.flex_rad[f], 0.02);
  }
  const ActionTruth& truth = world.last_truth();
  EXPECT_LT(std::hypot(truth.object_after.x_m - truth.object_before.x_m,
                       truth.object_after.y_m - truth.object_before.y_m),
            0.005);
}

TEST(MujocoWorldTest, WristSensorOptionsOutOfRangeAreRefusedByTheirPath) {
  const model::ObjectModel& can = ShippedObject("can");
  MujocoWorldOptions options;
  options.wrist.force_threshold_n = 0.0;
  EXPECT_THROWS_MESSAGE(MujocoWorld(can, Hand(), TablePose{0.0, 0.0, 0.0}, 1, options), Error,
                        "wrist.force_threshold_n must be finite and > 0, got 0");
  options = {};
  options.wrist.delay_s = std::nan("");
  EXPECT_THROWS_MESSAGE(MujocoWorld(can, Hand(), TablePose{0.0, 0.0, 0.0}, 1, options), Error,
                        "wrist.delay_s must be finite and >= 0");
}

TEST(MujocoWorldTest, NonFinitePoseIsRejected) {
  const model::ObjectModel& can = ShippedObject("can");
  EXPECT_THROWS_MESSAGE(MujocoWorld(can, Hand(), TablePose{std::nan(""), 0.0, 0.0}, 1), Error,
                        "true pose must be finite, got x=nan m");
  MujocoWorld world(can, Hand(), TablePose{0.0, 0.0, 0.0}, 1);
  EXPECT_THROWS_MESSAGE(world.Execute(can.goal(), TablePose{0.0, INFINITY, 0.0}), Error,
                        "WRT parameterization must be finite, got x=0.0000 m, y=inf m");
}

// The message of the SimulationDiverged that `call` throws, or a test failure.
template <typename Call>
std::string DivergenceMessage(Call call) {
  try {
    call();
  } catch (const SimulationDiverged& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a SimulationDiverged";
  return "";
}

TEST(MujocoWorldTest, FingerGainsThatMakeMujocoDivergeEndTheActionWithAnErrorNotAResult) {
  const testing::QuietMujocoWarnings quiet;
  // Position gains of 10^12 on the flexion actuators: once the fingers move, MuJoCo finds
  // huge accelerations, resets the state and would carry on as if nothing had happened.
  testing::TempDir dir;
  const model::HandModel stiff = testing::DivergingHand(dir.path());
  const model::ObjectModel& can = ShippedObject("can");
  MujocoWorld world(can, stiff, TablePose{0.0, 0.0, 0.0}, 3);
  const std::string message =
      DivergenceMessage([&] { world.Execute(can.goal(), TablePose{0.0, 0.0, 0.0}); });
  EXPECT_EQ(message.rfind("the simulation of WRT 'grasp' at x=0.0000 m", 0), 0u) << message;
  EXPECT_NE(message.find(" s into it: MuJoCo reported a NaN or huge "), std::string::npos)
      << message;
  EXPECT_NE(message.find("its outcome cannot be trusted"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
  // The world is broken for good: the next action gets the same error, not a fresh start.
  EXPECT_EQ(DivergenceMessage([&] { world.GraspAndLift(can.goal(), TablePose{0.0, 0.0, 0.0}); }),
            message);
}

TEST(MujocoWorldTest, AnObjectLeavingTheSceneEndsTheActionWithAnError) {
  const testing::QuietMujocoWarnings quiet;
  // Gravity pointing up: the object rises off the table and out of the scene.
  testing::TempDir dir;
  const model::HandModel hand = testing::EditedHand(dir.path(), "<compiler angle=\"radian\"/>",
                                           "<compiler angle=\"radian\"/><option gravity=\"0 0 30\"/>");
  const model::ObjectModel box = FixedBox();
  MujocoWorld world(box, hand, TablePose{0.0, 0.0, 0.0}, 3);
  const model::Wrt wrt = testing::StraightWrt("down", {0, 0, 0.40}, {0, 0, 0.20}, {0, 0, -1},
                                              {0, 1, 0});
  const std::string message =
      DivergenceMessage([&] { world.Execute(wrt, TablePose{0.0, 0.0, 0.0}); });
  EXPECT_NE(message.find("the simulation of WRT 'down' at "), std::string::npos) << message;
  EXPECT_NE(message.find("the object left the scene: its centre reached ("), std::string::npos)
      << message;
}

TEST(MujocoWorldTest, AnObjectOfTenMilligramsFlungByTheGraspEndsTheActionWithAnError) {
  const testing::QuietMujocoWarnings quiet;
  // Built in code, past LoadObject's density check: the can's shape at 10 mg.
  model::ObjectModel can = ShippedObject("can");
  can.mass_kg = 1e-5;
  const TablePose pose{0.0, 0.0, 0.0};
  MujocoWorld world(can, Hand(), pose, 5);
  const std::string message = DivergenceMessage([&] { world.GraspAndLift(can.goal(), pose); });
  EXPECT_NE(message.find("the simulation of WRT 'grasp' at "), std::string::npos) << message;
}

class EveryObjectTest : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryObjectTest, GoalWrtAtTheTruePoseEndsInTheGoalRegionAndLifts) {
  const model::ObjectModel& object = ShippedObject(GetParam());
  const TablePose pose{0.0, 0.0, 0.0};
  MujocoWorld world(object, Hand(), pose, 21);
  const GraspOutcome outcome = world.GraspAndLift(object.goal(), pose);
  ASSERT_TRUE(outcome.observation.feasible) << outcome.observation.infeasible_reason;
  EXPECT_TRUE(experiment::InGoal(object, world.last_truth(), pose, outcome.observation.feasible));
  // Judged once the hand has closed, before the lift: the drop afterwards is not a topple.
  EXPECT_FALSE(world.last_truth().object_toppled);
  EXPECT_TRUE(outcome.lifted);
}

INSTANTIATE_TEST_SUITE_P(ShippedObjects, EveryObjectTest,
                         ::testing::Values("can", "box", "power_drill"));

}  // namespace
}  // namespace tactex::world
