// One `tactex simulate` action, end to end and its parts.
#include <benchmark/benchmark.h>

#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"
#include "tactex/world/mujoco_world.h"

namespace {

using tactex::geometry::TablePose;

tactex::model::ObjectModel Drill() {
  return tactex::model::LoadObject(std::filesystem::path(TACTEX_DATA_DIR) / "objects" /
                                   "power_drill");
}

// What `tactex simulate --object power_drill --wrt grasp` does: load the object and the hand,
// build the scene, execute the goal WRT 2 cm off.
void BM_SimulateActionEndToEnd(benchmark::State& state) {
  for (auto _ : state) {
    const tactex::model::ObjectModel drill = Drill();
    const tactex::model::HandModel hand = tactex::model::HandModel::LoadDefault();
    tactex::world::MujocoWorld world(drill, hand, TablePose{0.02, 0.01, 0.17}, 1);
    benchmark::DoNotOptimize(world.Execute(drill.goal(), TablePose{0.0, 0.0, 0.0}));
  }
}
BENCHMARK(BM_SimulateActionEndToEnd)->Unit(benchmark::kMillisecond);

// Executing the action alone, with the world already built.
void BM_SimulateExecuteOnly(benchmark::State& state) {
  const tactex::model::ObjectModel drill = Drill();
  const tactex::model::HandModel hand = tactex::model::HandModel::LoadDefault();
  tactex::world::MujocoWorld world(drill, hand, TablePose{0.02, 0.01, 0.17}, 1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(world.Execute(drill.goal(), TablePose{0.0, 0.0, 0.0}));
  }
}
BENCHMARK(BM_SimulateExecuteOnly)->Unit(benchmark::kMillisecond);

void BM_GraspAndLift(benchmark::State& state) {
  const tactex::model::ObjectModel drill = Drill();
  const tactex::model::HandModel hand = tactex::model::HandModel::LoadDefault();
  for (auto _ : state) {
    tactex::world::MujocoWorld world(drill, hand, TablePose{0.0, 0.0, 0.0}, 1);
    benchmark::DoNotOptimize(world.GraspAndLift(drill.goal(), TablePose{0.0, 0.0, 0.0}));
  }
}
BENCHMARK(BM_GraspAndLift)->Unit(benchmark::kMillisecond);

}  // namespace
