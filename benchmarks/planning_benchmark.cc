// The planner's costs (docs/planning.md, "Performance"):
// - BM_FirstActionPowerDrill/D: selecting the first action among the power drill's five
//   WRTs from the high-uncertainty prior (σ 5 cm, 5 cm, 30°, the default 31 × 31 × 25
//   grid) with the compiled model loaded, at depth D = 1, 2, 3, on 2 threads (wall time);
//   counters: nodes expanded, belief updates, the chosen WRT's value.
// - BM_FirstActionPowerDrillOneThread/D: the same on one thread.
// - BM_FirstActionPowerDrillFilterUpdates: the same at depth 1 with every SE an exact
//   estimation::Filter::Update (the reference the compiled tables stand in for).
// - BM_CompileModel/<object>: compiling an object's model from scratch (one iteration);
//   counters: seconds, cache file and memory size in MB, kept clusters.
// - BM_LoadCompiledModel/<object>: reading it back from the cache.
// - BM_NominalObservation: one geometric simulation of the drill's grasp.
// - BM_DiagnoseBox: the informativeness report of the long box.
// Models are compiled into (and read from) tactex::testing::CacheDir(), as the CLI does; the
// first run of the search benchmarks compiles the drill (about a minute on 2 cores).

#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <string>

#include "tactex/belief/belief.h"
#include "tactex/estimation/filter.h"
#include "tactex/estimation/geometric_simulator.h"
#include "tactex/geometry/signed_distance_field.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"
#include "tactex/planning/compiled_model.h"
#include "tactex/planning/diagnostics.h"
#include "tactex/planning/lookahead.h"
#include "testing/execution_context.h"
#include "testing/paths.h"

namespace tactex::planning {
namespace {

namespace fs = std::filesystem;

constexpr const char* kObjects[] = {"box", "can", "power_drill"};

struct Models {
  model::HandModel hand;
  model::ObjectModel object;
  geometry::SignedDistanceField sdf;
};

const model::HandModel& Hand() {
  static const model::HandModel* hand = new model::HandModel(model::HandModel::LoadDefault());
  return *hand;
}

const Models& Load(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Models>>* cache =
      new std::map<std::string, std::unique_ptr<Models>>;
  auto& entry = (*cache)[name];
  if (!entry) {
    model::ObjectModel object = model::LoadObject(fs::path(TACTEX_DATA_DIR) / "objects" / name);
    geometry::SignedDistanceField sdf = geometry::SignedDistanceField::LoadOrBuild(
        object.mesh, geometry::SdfOptions{}, tactex::testing::CacheDir());
    entry = std::make_unique<Models>(Models{Hand(), std::move(object), std::move(sdf)});
  }
  return *entry;
}

struct Drill {
  const Models* models = nullptr;
  CompiledModel compiled;
  std::unique_ptr<estimation::Filter> filter;
  std::unique_ptr<belief::Belief> prior;
};

const Drill& LoadedDrill() {
  static const Drill* drill = [] {
    auto* d = new Drill;
    d->models = &Load("power_drill");
    d->compiled = LoadOrCompileModel(d->models->hand, d->models->object, d->models->sdf,
                                     CompiledModelConfig{}, tactex::testing::CacheDir());
    estimation::FilterConfig filter;
    filter.observation.num_threads = 1;  // the search's threads are over branches
    d->filter =
        std::make_unique<estimation::Filter>(d->models->hand, d->models->object, d->models->sdf,
                                             tactex::testing::SharedContext(), filter);
    const auto& sigma = d->compiled.config.prior_sigma;
    const belief::PoseGrid grid =
        belief::PoseGrid::ForPrior({0, 0, 0}, sigma[0], sigma[1], sigma[2]);
    d->prior = std::make_unique<belief::Belief>(
        belief::Belief::FromGaussian({0, 0, 0}, sigma[0], sigma[1], sigma[2], grid));
    return d;
  }();
  return *drill;
}

void RunSearch(benchmark::State& state, LookaheadObjective objective, LookaheadConfig config) {
  const Drill& drill = LoadedDrill();
  const LookaheadSearch search(drill.models->object, *drill.filter, drill.compiled, objective,
                               model::Workspace{}, tactex::testing::SharedContext(), config);
  SearchResult result;
  for (auto _ : state) {
    result = search.Search(*drill.prior);
    benchmark::DoNotOptimize(result.best);
  }
  state.counters["nodes"] = result.nodes_expanded;
  state.counters["updates"] = result.belief_updates;
  state.counters["value"] = result.best_value;
  state.SetLabel(result.best != nullptr ? "best " + result.best->name : "no feasible WRT");
}

void BM_FirstActionPowerDrill(benchmark::State& state) {
  LookaheadConfig config;
  config.num_threads = 2;
  RunSearch(state, {.depth = static_cast<int>(state.range(0))}, config);
}
BENCHMARK(BM_FirstActionPowerDrill)
    ->Arg(1)
    ->Arg(2)
    ->Arg(3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The same on one thread: its wall time is the search's CPU, which the load of a shared
// machine disturbs less than the two-thread wall time.
void BM_FirstActionPowerDrillOneThread(benchmark::State& state) {
  LookaheadConfig config;
  config.num_threads = 1;
  RunSearch(state, {.depth = static_cast<int>(state.range(0))}, config);
}
BENCHMARK(BM_FirstActionPowerDrillOneThread)
    ->Arg(1)
    ->Arg(2)
    ->Arg(3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_FirstActionPowerDrillFilterUpdates(benchmark::State& state) {
  LookaheadConfig config;
  config.update = BeliefUpdate::kFilter;
  config.num_threads = 2;
  RunSearch(state, {}, config);
}
BENCHMARK(BM_FirstActionPowerDrillFilterUpdates)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CompileModel(benchmark::State& state) {
  const Models& models = Load(kObjects[state.range(0)]);
  std::random_device seed;
  const fs::path directory = fs::temp_directory_path() / ("tactex-bench-" + std::to_string(seed()));
  CompiledModel model;
  for (auto _ : state) {
    std::error_code ec;
    fs::remove_all(directory, ec);
    model = LoadOrCompileModel(models.hand, models.object, models.sdf, CompiledModelConfig{},
                               directory);
  }
  std::error_code ec;
  fs::remove_all(directory, ec);
  int kept = 0;
  for (const CompiledWrt& wrt : model.wrts) kept += wrt.num_kept;
  state.counters["compile_s"] = model.compile_ms / 1000.0;
  state.counters["file_MB"] = static_cast<double>(model.file_bytes) / 1e6;
  state.counters["memory_MB"] = static_cast<double>(model.memory_bytes()) / 1e6;
  state.counters["kept_clusters"] = kept;
  state.SetLabel(kObjects[state.range(0)]);
}
BENCHMARK(BM_CompileModel)
    ->DenseRange(0, 2)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

void BM_LoadCompiledModel(benchmark::State& state) {
  const Models& models = Load(kObjects[state.range(0)]);
  // Compiled once into the default cache, then read back each iteration.
  LoadOrCompileModel(models.hand, models.object, models.sdf, CompiledModelConfig{},
                     tactex::testing::CacheDir());
  CompiledModel model;
  for (auto _ : state) {
    model = LoadOrCompileModel(models.hand, models.object, models.sdf, CompiledModelConfig{},
                               tactex::testing::CacheDir());
    benchmark::DoNotOptimize(model.wrts.data());
  }
  state.counters["file_MB"] = static_cast<double>(model.file_bytes) / 1e6;
  state.SetLabel(kObjects[state.range(0)]);
}
BENCHMARK(BM_LoadCompiledModel)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_NominalObservation(benchmark::State& state) {
  const Models& drill = Load("power_drill");
  estimation::GeometricSimulatorOptions options;
  options.record_swept_paths = false;
  const estimation::GeometricSimulator simulator(drill.hand, drill.object, drill.sdf, options);
  const estimation::PreparedWrt grasp = simulator.Prepare(drill.object.goal());
  std::mt19937_64 rng(1);
  std::normal_distribution<double> offset(0.0, 0.05);
  for (auto _ : state) {
    const geometry::TablePose pose{offset(rng), offset(rng), 0.5 * offset(rng) * 10};
    benchmark::DoNotOptimize(simulator.Simulate(grasp, {0, 0, 0}, pose));
  }
}
BENCHMARK(BM_NominalObservation)->Unit(benchmark::kMicrosecond);

void BM_DiagnoseBox(benchmark::State& state) {
  const Models& box = Load("box");
  InformativenessReport report;
  for (auto _ : state) report = DiagnoseInformativeness(box.hand, box.object, box.sdf);
  state.counters["goal_failures"] = report.goal_failures;
  state.counters["set_failures"] = report.set_failures;
}
BENCHMARK(BM_DiagnoseBox)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace tactex::planning
