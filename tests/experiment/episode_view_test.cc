#include "tactex/experiment/episode_view.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "tactex/experiment/episode.h"
#include "tactex/world/geometric_world.h"
#include "testing/execution_context.h"
#include "testing/paths.h"
#include "testing/shipped.h"

namespace tactex::experiment {
namespace {

double Sum(const std::vector<double>& values) {
  return std::accumulate(values.begin(), values.end(), 0.0);
}

TEST(EpisodeViewTest, MarginalsOfABeliefSumItsCellsOverTheOtherAxes) {
  const model::ObjectModel& box = testing::ShippedObject("box");
  const belief::PoseGrid grid({0.01, -0.02, 0.1}, {5, 4, 3}, {0.05, 0.04, 0.3});
  std::vector<double> weights(grid.num_cells(), 0.0);
  // Mass at (i, j, k) = (1, 2, 0) and (3, 2, 2), one part in four and three.
  weights[grid.Index({1, 2, 0})] = 1.0;
  weights[grid.Index({3, 2, 2})] = 3.0;
  const belief::Belief belief(grid, weights);
  const BeliefView view = ViewOf(box, belief, planning::AimRule::kMap);
  ASSERT_EQ(view.xy.size(), 20u);
  ASSERT_EQ(view.theta.size(), 3u);
  EXPECT_NEAR(Sum(view.xy), 1.0, 1e-12);
  EXPECT_NEAR(Sum(view.theta), 1.0, 1e-12);
  EXPECT_NEAR(view.xy[2 * 5 + 1], 0.25, 1e-12);
  EXPECT_NEAR(view.xy[2 * 5 + 3], 0.75, 1e-12);
  EXPECT_NEAR(view.theta[0], 0.25, 1e-12);
  EXPECT_NEAR(view.theta[1], 0.0, 1e-12);
  EXPECT_NEAR(view.theta[2], 0.75, 1e-12);
  EXPECT_EQ(view.counts, (std::array<int, 3>{5, 4, 3}));
  EXPECT_NEAR(view.cells[0], 0.02, 1e-12);
  EXPECT_NEAR(view.cells[2], 0.2, 1e-12);
  EXPECT_NEAR(view.entropy, belief.Entropy(), 1e-12);
  // Aimed at the MAP under the map rule; the risk the episode would measure there.
  EXPECT_NEAR(view.aim.x_m, belief.Map().x_m, 1e-12);
  EXPECT_NEAR(view.risk, planning::RiskAt(belief, box.goal_region, box.symmetric, view.aim), 1e-12);
}

TEST(EpisodeViewTest, AMeshTooLargeIsReplacedByItsPartsOrDecimatedBelowTheLimit) {
  const model::ObjectModel& cup = testing::ShippedObject("cup");
  std::string source;
  const geometry::TriangleMesh whole = ViewMesh(cup, kMaxViewTriangles, &source);
  EXPECT_EQ(source, "mesh");
  EXPECT_EQ(whole.triangles.size(), cup.mesh.triangles.size());
  // A limit below the mesh's and the parts' sizes: the mesh decimated, still cup-sized.
  const int parts = static_cast<int>(geometry::MergeParts(cup.convex_parts).triangles.size());
  const int limit = std::min(parts, static_cast<int>(cup.mesh.triangles.size())) / 3;
  const geometry::TriangleMesh decimated = ViewMesh(cup, limit, &source);
  EXPECT_EQ(source, "decimated mesh");
  EXPECT_GT(decimated.triangles.size(), 0u);
  EXPECT_LE(static_cast<int>(decimated.triangles.size()), limit);
  const double extent = (cup.mesh.max_corner() - cup.mesh.min_corner()).maxCoeff();
  EXPECT_NEAR((decimated.max_corner() - decimated.min_corner()).maxCoeff(), extent, 0.25 * extent);
  for (const Eigen::Vector3i& t : decimated.triangles) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_GE(t[k], 0);
      ASSERT_LT(t[k], static_cast<int>(decimated.vertices.size()));
    }
  }
  // A limit the parts fit under but the mesh does not: the parts.
  if (parts < static_cast<int>(cup.mesh.triangles.size())) {
    ViewMesh(cup, parts, &source);
    EXPECT_EQ(source, "convex parts");
  }
}

TEST(EpisodeViewTest, AMotionIsItsStopsLinksItsSweptPathSubsampledAndItsContacts) {
  const testing::ShippedScene& box = testing::Shipped("box");
  world::GeometricWorld world(box.object, box.hand, box.sdf, {0.0, 0.0, 0.0}, 1,
                              EpisodeConfig::DefaultGeometricWorld());
  const model::Wrt& grasp = box.object.wrts.at(0);
  const estimation::Observation observation = world.Execute(grasp, {0.0, 0.0, 0.0});
  ASSERT_TRUE(observation.feasible);
  const std::vector<MotionView> motions = ViewOf(box.hand, observation);
  ASSERT_EQ(motions.size(), 4u);
  for (int m = 0; m < estimation::kNumMotions; ++m) {
    const estimation::MotionObservation& motion = observation.motions[m];
    const MotionView& view = motions[m];
    EXPECT_EQ(view.motion, motion.motion);
    const std::vector<Eigen::Isometry3d> links = box.hand.LinkPoses(motion.stop);
    ASSERT_EQ(view.stop_links.size(), links.size());
    for (size_t l = 0; l < links.size(); ++l) {
      EXPECT_TRUE(view.stop_links[l].isApprox(links[l], 1e-12));
    }
    ASSERT_FALSE(motion.swept_path.empty());
    EXPECT_LE(static_cast<int>(view.path.size()), kMaxViewPathPoints);
    EXPECT_EQ(view.path.size(), std::min<size_t>(motion.swept_path.size(), kMaxViewPathPoints));
    // Both ends kept: the palm (arm) or the fingertip (fingers) where the motion began and
    // where it stopped.
    const auto point = [&](const model::HandConfiguration& config) -> Eigen::Vector3d {
      if (m == 0) return config.hand_in_world.translation();
      return box.hand.FingertipPosition(config, static_cast<model::Finger>(m - 1));
    };
    EXPECT_TRUE(view.path.front().isApprox(point(motion.swept_path.front()), 1e-12));
    EXPECT_TRUE(view.path.back().isApprox(point(motion.swept_path.back()), 1e-12));
    EXPECT_EQ(view.contacts.size(), motion.contacts.size());
  }
  // An infeasible action moved nothing: no motions to draw.
  EXPECT_TRUE(ViewOf(box.hand, estimation::InfeasibleObservation("out of reach")).empty());
}

TEST(EpisodeViewTest, RecordingTheViewChangesNothingInTheEpisodeAndFollowsEveryStep) {
  const testing::ShippedScene& box = testing::Shipped("box");
  const EpisodeRunner runner(box.object, box.hand, box.sdf, testing::CacheDir(),
                             testing::SharedContext());
  EpisodeConfig config;
  config.world_kind = world::WorldKind::kGeometric;
  config.seed = 2;
  const EpisodeResult summary = runner.Run(config);
  const EpisodeResult viewed = runner.Run(config, EpisodeRecord::kView);
  EXPECT_FALSE(summary.view.has_value());
  ASSERT_TRUE(viewed.view.has_value());
  ASSERT_EQ(viewed.steps.size(), summary.steps.size());
  for (size_t i = 0; i < summary.steps.size(); ++i) {
    EXPECT_EQ(viewed.steps[i].wrt, summary.steps[i].wrt);
    EXPECT_EQ(viewed.steps[i].risk, summary.steps[i].risk);
    EXPECT_EQ(viewed.steps[i].map.x_m, summary.steps[i].map.x_m);
  }
  EXPECT_EQ(viewed.success, summary.success);
  const EpisodeView& view = *viewed.view;
  ASSERT_EQ(view.steps.size(), viewed.steps.size());
  // Each step's belief is the one its summary describes.
  for (size_t i = 0; i < view.steps.size(); ++i) {
    EXPECT_NEAR(view.steps[i].belief.risk, viewed.steps[i].risk, 1e-12) << i;
    EXPECT_NEAR(view.steps[i].belief.entropy, viewed.steps[i].entropy, 1e-12) << i;
    EXPECT_EQ(view.steps[i].belief.counts, viewed.steps[i].grid_counts);
    EXPECT_EQ(view.steps[i].motions.size(), viewed.steps[i].feasible ? 4u : 0u);
    size_t contacts = 0;
    for (const MotionView& motion : view.steps[i].motions) contacts += motion.contacts.size();
    EXPECT_EQ(static_cast<int>(contacts), viewed.steps[i].num_contacts) << i;
  }
  EXPECT_NEAR(Sum(view.prior.xy), 1.0, 1e-9);
  EXPECT_EQ(view.link_names.size(), box.hand.links().size());
  EXPECT_EQ(view.hand_geoms.size(), box.hand.geoms().size());
  // The JSON: "view" only when recorded, with a step for every step.
  EXPECT_FALSE(ToJson(summary).contains("view"));
  const nlohmann::json json = ToJson(viewed);
  ASSERT_TRUE(json.contains("view"));
  EXPECT_EQ(json["view"]["steps"].size(), json["steps"].size());
  EXPECT_EQ(json["view"]["object_mesh"]["source"], "mesh");
  EXPECT_EQ(json["view"]["object_mesh"]["triangles"].size(), 3 * view.object_mesh.triangles.size());
  EXPECT_EQ(json["view"]["hand"]["geoms"][0]["pose"].size(), 7u);
  const nlohmann::json& first = json["view"]["steps"][0];
  EXPECT_EQ(first["motions"][0]["motion"], "arm");
  EXPECT_EQ(first["belief"]["xy"].size(),
            static_cast<size_t>(view.steps[0].belief.counts[0] * view.steps[0].belief.counts[1]));
}

}  // namespace
}  // namespace tactex::experiment
