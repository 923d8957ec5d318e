// The faster update against today's (tests/estimation/reference/, main at f3fc53e) on 200
// observations the geometric simulator records on the power drill: the posteriors must agree
// to a total variation distance of at most 0.01 each (issue 15, item 1).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "estimation/reference/filter.h"
#include "tactex/belief/belief.h"
#include "tactex/estimation/filter.h"
#include "tactex/estimation/geometric_simulator.h"
#include "tactex/io/config_json.h"
#include "testing/execution_context.h"
#include "testing/shipped.h"

namespace tactex::estimation {
namespace {

using belief::Belief;
using belief::PoseGrid;
using geometry::DegToRad;
using geometry::TablePose;

double TotalVariation(const Belief& a, const Belief& b) {
  EXPECT_TRUE(a.grid() == b.grid());
  double sum = 0.0;
  for (int c = 0; c < a.num_cells(); ++c) sum += std::abs(a.probability(c) - b.probability(c));
  return 0.5 * sum;
}

// One recorded action: a WRT of the drill at the prior's mean, the object at `truth`.
struct Recorded {
  const model::Wrt* wrt = nullptr;
  Observation observation;
};

// 40 observations of each of the drill's WRTs, the object's pose drawn from the prior, with
// fingertip noise; every other one with a wrist sensor, so that some arm stops are felt.
// The paths are the simulator's: cut short by the guarded stop, not the nominal ones.
std::vector<Recorded> RecordObservations(const testing::ShippedScene& scene, const TablePose& mean,
                                         double sigma_xy_m, double sigma_theta_rad) {
  GeometricSimulatorOptions plain;
  plain.fingertip_location_noise_m = 0.005;
  plain.fingertip_normal_noise_rad = 0.1;
  GeometricSimulatorOptions wrist = plain;
  wrist.wrist_sensing = true;
  const GeometricSimulator simulators[2] = {
      GeometricSimulator(scene.hand, scene.object, scene.sdf, plain),
      GeometricSimulator(scene.hand, scene.object, scene.sdf, wrist)};
  std::mt19937_64 rng(15);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Recorded> recorded;
  for (int i = 0; i < 200; ++i) {
    const model::Wrt& wrt = scene.object.wrts[i % scene.object.wrts.size()];
    const GeometricSimulator& simulator = simulators[i % 2];
    const TablePose truth{mean.x_m + sigma_xy_m * normal(rng), mean.y_m + sigma_xy_m * normal(rng),
                          mean.theta_rad + sigma_theta_rad * normal(rng)};
    recorded.push_back(
        {&wrt, simulator.Simulate(simulator.Prepare(wrt), mean, truth, nullptr, &rng)});
  }
  return recorded;
}

TEST(FilterExactnessTest, PosteriorsMatchTodaysUpdateOn200RecordedDrillObservations) {
  const testing::ShippedScene& scene = testing::Shipped("power_drill");
  // The high-uncertainty prior (σ 5 cm, 5 cm, 30°) over ±3σ, on a grid of 11 × 11 × 9 cells
  // so that 400 updates take seconds.
  const TablePose mean{0, 0, 0};
  const double sigma_xy = 0.05, sigma_theta = DegToRad(30);
  const PoseGrid grid(mean, {11, 11, 9}, {3 * sigma_xy, 3 * sigma_xy, 3 * sigma_theta});
  const Belief prior = Belief::FromGaussian(mean, sigma_xy, sigma_xy, sigma_theta, grid);
  // The reference predates the pads' face model, so both read a pad at its centre.
  FilterConfig config;
  config.observation.pad_contact_on_face = false;
  const Filter filter(scene.hand, scene.object, scene.sdf, testing::SharedContext(), config);
  // Today's update with the library's parameters (the reference's own defaults are those of
  // the day it was copied): the two configs share every field's name but the push model's,
  // which the default (contact_motion bump) does not use, and the pads' face model's.
  nlohmann::json library = io::ConfigToJson(config);
  library["observation"].erase("pad_contact_on_face");
  ASSERT_EQ(library["transition"]["contact_motion"], "bump");
  for (const char* key : {"contact_motion", "push_samples", "push_friction_log_sigma",
                          "push_pressure_log_sigma", "push_min_depth_m", "push_slack_m",
                          "push_step_m", "push_max_cells", "sigma_push_m", "sigma_unexplained_m"}) {
    library["transition"].erase(key);
  }
  const reference::Filter today(scene.hand, scene.object, scene.sdf, testing::SharedContext(),
                                io::ConfigFromJson<reference::FilterConfig>(library));

  const std::vector<Recorded> recorded = RecordObservations(scene, mean, sigma_xy, sigma_theta);
  double worst = 0.0, sum = 0.0;
  int contacts = 0, felt = 0;
  for (size_t i = 0; i < recorded.size(); ++i) {
    const Recorded& r = recorded[i];
    const UpdateResult fast = filter.Update(prior, *r.wrt, mean, r.observation);
    const reference::UpdateResult slow = today.Update(prior, *r.wrt, mean, r.observation);
    ASSERT_EQ(fast.applied, slow.applied) << i;
    EXPECT_EQ(fast.explained, slow.explained) << i;
    EXPECT_EQ(fast.num_terms, slow.num_terms) << i;
    const double tv = TotalVariation(fast.belief, slow.belief);
    EXPECT_LE(tv, 0.01) << "observation " << i << " (" << r.wrt->name << ")";
    worst = std::max(worst, tv);
    sum += tv;
    contacts += r.observation.num_contacts() > 0;
    felt += r.observation.felt();
  }
  // Both kinds of factor, and felt stops, were exercised.
  EXPECT_GT(contacts, 50);
  EXPECT_LT(contacts, 200);
  EXPECT_GT(felt, 0);
  std::printf(
      "total variation over %zu observations (%d with contacts, %d felt) on %d cells: "
      "max %.3g, mean %.3g\n",
      recorded.size(), contacts, felt, prior.num_cells(), worst, sum / recorded.size());
}

}  // namespace
}  // namespace tactex::estimation
