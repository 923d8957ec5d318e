// One `tactex simulate` action, end to end and its parts.
#include <benchmark/benchmark.h>

#include <string>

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

// One action of each kind on the drill in an already built world, the object 2 cm and 10°
// off where the action aims (docs/performance.md, "A simulated action"): the goal grasp, an
// information-gathering touch, a sweep with the fingers kept open, and a re-orientation.
// `sim_s` is the simulated time of the last action; its steps are sim_s / timestep_s.
void BM_SimulateAction(benchmark::State& state, const std::string& wrt_name, double timestep_s) {
  const tactex::model::ObjectModel drill = Drill();
  const tactex::model::HandModel hand = tactex::model::HandModel::LoadDefault();
  tactex::world::MujocoWorldOptions options;
  options.timestep_s = timestep_s;
  tactex::world::MujocoWorld world(drill, hand, TablePose{0.02, 0.01, 0.17}, 1, options);
  const tactex::model::Wrt& wrt = drill.FindWrt(wrt_name);
  for (auto _ : state) {
    benchmark::DoNotOptimize(world.Execute(wrt, TablePose{0.0, 0.0, 0.0}));
  }
  state.counters["sim_s"] = world.last_truth().sim_seconds;
}
BENCHMARK_CAPTURE(BM_SimulateAction, goal, std::string("grasp"), 0.002)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimulateAction, info, std::string("info1"), 0.002)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimulateAction, sweep, std::string("sweep"), 0.002)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimulateAction, reorient, std::string("reorient"), 0.002)
    ->Unit(benchmark::kMillisecond);
// The goal action at a 3 ms step, a fidelity-changing option measured, not the default
// (docs/performance.md, "A fidelity-changing option").
BENCHMARK_CAPTURE(BM_SimulateAction, goal_3ms, std::string("grasp"), 0.003)
    ->Unit(benchmark::kMillisecond);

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
