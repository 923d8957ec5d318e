#include "tactex/planning/risk.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "testing/test_scenes.h"

namespace tactex::planning {
namespace {

using belief::Axis;
using belief::Belief;
using belief::PoseGrid;
using geometry::DegToRad;
using geometry::TablePose;

model::ObjectModel Object(bool symmetric) {
  model::ObjectModel object = testing::BoxObject("test_box", {0.03, 0.03, 0.06}, 0.5);
  object.symmetric = symmetric;
  object.goal_region = {0.01, 0.01, DegToRad(8)};
  return object;
}

// 2 mm × 2 mm × 1° cells around the origin.
PoseGrid Grid() { return PoseGrid({0, 0, 0}, {21, 21, 21}, {0.021, 0.021, DegToRad(10.5)}); }

Belief Mass(const PoseGrid& grid, const std::vector<std::pair<int, double>>& cells) {
  std::vector<double> weights(grid.num_cells(), 0.0);
  for (const auto& [cell, weight] : cells) weights[cell] = weight;
  return Belief(grid, weights);
}

TEST(RiskTest, AllMassAtTheMapHasNoRisk) {
  const PoseGrid grid = Grid();
  const Belief point = Mass(grid, {{grid.Index({3, 17, 5}), 1.0}});
  EXPECT_EQ(Risk(point, Object(false)), 0.0);
}

TEST(RiskTest, MassTheBeliefLeavesOutCountsAsAMiss) {
  const PoseGrid grid = Grid();
  Belief point = Mass(grid, {{grid.Index({3, 17, 5}), 3.0}, {grid.Index({20, 0, 5}), 1.0}});
  const double risk = Risk(point, Object(false));
  EXPECT_NEAR(risk, 0.25, 1e-12);
  point.set_excluded_mass(0.1);
  EXPECT_NEAR(Risk(point, Object(false)), 0.1 + 0.9 * 0.25, 1e-12);
}

TEST(RiskTest, GoalMassAimCentresANarrowRegionOnTheMassRatherThanOnTheMap) {
  model::ObjectModel object = Object(false);
  object.goal_region = {0.01, 0.003, DegToRad(8)};  // ±3 mm along y
  const PoseGrid grid = Grid();                     // 2 mm cells, y = 0 at j = 10
  const Belief belief = Mass(grid, {{grid.Index({10, 10, 10}), 0.30},
                                    {grid.Index({10, 11, 10}), 0.25},
                                    {grid.Index({10, 12, 10}), 0.25},
                                    {grid.Index({10, 13, 10}), 0.20}});
  // The MAP (y = 0) holds y = 0 and 2 mm; y = 2 mm holds 0, 2 and 4 mm.
  EXPECT_NEAR(Risk(belief, object), 0.45, 1e-12);
  const TablePose at = GoalMassAim(object, belief);
  EXPECT_NEAR(at.y_m, 0.002, 1e-12);
  EXPECT_NEAR(RiskAt(belief, object.goal_region, false, at), 0.20, 1e-12);
  EXPECT_NEAR(Aim(object, belief, AimRule::kGoalMass).y_m, 0.002, 1e-12);
  EXPECT_NEAR(Aim(object, belief, AimRule::kMap).y_m, 0.0, 1e-12);
  // One candidate: the MAP's aim.
  EXPECT_NEAR(GoalMassAim(object, belief, 1).y_m, 0.0, 1e-12);
}

TEST(RiskTest, LocalMeanAimIsTheMeanOfTheMapCellAndItsNeighboursOnly) {
  const PoseGrid grid = Grid();  // 2 mm × 2 mm × 1° cells, the origin at (10, 10, 10)
  // 0.5 at the MAP, 0.3 one cell along +y, 0.2 one cell along +θ; 0.4 three cells away along
  // x, which is no neighbour (and no MAP: it is less than the MAP's 0.5).
  const Belief belief = Mass(grid, {{grid.Index({10, 10, 10}), 0.5},
                                    {grid.Index({10, 11, 10}), 0.3},
                                    {grid.Index({10, 10, 11}), 0.2},
                                    {grid.Index({13, 10, 10}), 0.4}});
  const TablePose at = LocalMeanAim(Object(false), belief);
  EXPECT_NEAR(at.x_m, 0.0, 1e-12);
  EXPECT_NEAR(at.y_m, 0.3 * 0.002, 1e-12);
  EXPECT_NEAR(at.theta_rad, 0.2 * DegToRad(1), 1e-12);
  EXPECT_NEAR(Aim(Object(false), belief, AimRule::kLocalMean).y_m, 0.3 * 0.002, 1e-12);
  // A symmetric object is aimed at θ = 0 there.
  EXPECT_EQ(LocalMeanAim(Object(true), belief).theta_rad, 0.0);
  EXPECT_NEAR(LocalMeanAim(Object(true), belief).y_m, 0.3 * 0.002, 1e-12);
}

TEST(RiskTest, LocalMeanAimAveragesThetaAcrossTheWrap) {
  // θ over the whole circle in 20 cells of 18°, centred on 0: the MAP at the last cell
  // (171°) and its neighbour across the wrap (the first, −171°) average to 180°, not to 0.
  const PoseGrid grid({0, 0, 0}, {21, 21, 20}, {0.021, 0.021, M_PI});
  ASSERT_TRUE(grid.theta_wraps());
  const Belief belief =
      Mass(grid, {{grid.Index({10, 10, 19}), 0.5}, {grid.Index({10, 10, 0}), 0.5 - 1e-9}});
  const TablePose at = LocalMeanAim(Object(false), belief);
  EXPECT_NEAR(std::abs(at.theta_rad), M_PI, 1e-6);
}

TEST(RiskTest, RiskIsTheMassOutsideTheGoalSetAroundTheMap) {
  const PoseGrid grid = Grid();
  const int map = grid.Index({10, 10, 10});            // (0, 0, 0)
  const int inside = grid.Index({14, 10, 10});         // 8 mm along x: inside the 1 cm tolerance
  const int outside_x = grid.Index({16, 10, 10});      // 12 mm: outside
  const int outside_theta = grid.Index({10, 10, 19});  // 9°: outside the 8°
  const Belief belief =
      Mass(grid, {{map, 0.4}, {inside, 0.3}, {outside_x, 0.2}, {outside_theta, 0.1}});
  ASSERT_EQ(belief.MapIndex(), map);
  EXPECT_NEAR(Risk(belief, Object(false)), 0.3, 1e-12);
}

TEST(RiskTest, SymmetricObjectIgnoresTheta) {
  const PoseGrid grid = Grid();
  std::vector<std::pair<int, double>> cells;
  // Every orientation at the same position, the MAP at θ = 0.
  for (int k = 0; k < grid.count(Axis::kTheta); ++k) {
    cells.push_back({grid.Index({10, 10, k}), k == 10 ? 2.0 : 1.0});
  }
  const Belief spread_in_theta = Mass(grid, cells);
  EXPECT_EQ(Risk(spread_in_theta, Object(true)), 0.0);
  // Not symmetric: the four cells beyond ±8° (of weight 1 each, 22 in all) are outside.
  EXPECT_NEAR(Risk(spread_in_theta, Object(false)), 4.0 / 22.0, 1e-12);
  // Position still counts for a symmetric object.
  const Belief off = Mass(grid, {{grid.Index({10, 10, 10}), 0.6}, {grid.Index({10, 17, 3}), 0.4}});
  EXPECT_NEAR(Risk(off, Object(true)), 0.4, 1e-12);
}

TEST(RiskTest, RiskAtMeasuresFromTheGivenParameterization) {
  const PoseGrid grid = Grid();
  const Belief point = Mass(grid, {{grid.Index({10, 10, 10}), 1.0}});
  const model::ObjectModel object = Object(false);
  EXPECT_EQ(RiskAt(point, object.goal_region, false, {0.005, 0, 0}), 0.0);
  EXPECT_EQ(RiskAt(point, object.goal_region, false, {0.015, 0, 0}), 1.0);
  // The error is taken in the true pose's frame: a turn moves the grasp's offset with it.
  EXPECT_EQ(RiskAt(point, object.goal_region, false, {0, 0, DegToRad(9)}), 1.0);
}

TEST(RiskTest, PriorAtHighUncertaintyIsRisky) {
  const TablePose mean{0, 0, 0};
  const Belief prior = Belief::FromGaussian(mean, 0.05, 0.05, DegToRad(30),
                                            PoseGrid::ForPrior(mean, 0.05, 0.05, DegToRad(30)));
  const double risk = Risk(prior, Object(false));
  EXPECT_GT(risk, 0.95);
  EXPECT_LT(risk, 1.0);
}

}  // namespace
}  // namespace tactex::planning
