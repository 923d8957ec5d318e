// One full belief update on the power drill (data/objects/power_drill) from the high-
// uncertainty prior (σ 5 cm, 5 cm, 30°) on the default 31 × 31 × 25 grid, for a contact
// observation and for a no-contact one, with the default FilterConfig on 1 and 2 threads (/1, /2).
// The drill's SDF is 2.5 mm (geometry::SdfOptions' default), loaded from the disk cache.
//
// The observations are built by hand, as proprioception and the sensors would report them:
// - contact: the hand palm-down (finger 3 toward +x) descends over the drill's barrel at
//   x = 0.04 from 60 cm until finger 3's tip touches the barrel's top (z = 0.25); finger 3
//   stays, fingers 1 and 2 close fully without touching;
// - no contact: the same hand descends 13 cm behind the drill (palm x = −0.13) to 20 cm,
//   its fingertips down beside the battery pack, and closes its fingers on nothing.
// - felt (BM_FilterUpdateDrillFelt): the contact observation's descent, its stop felt by
//   the wrist with no reading (the felt factor and the swept paths).
//
// BM_ObservationDrillNoContact/T times the observation model alone on the no-contact
// observation over the whole grid on T threads (T = 1 is the figure least disturbed by a
// busy machine); BM_ObservationDrillNoContactFewCells over the 100 cells of most prior mass
// (the cost of building the swept points' trees, which every evaluation pays).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tactex/belief/belief.h"
#include "tactex/estimation/filter.h"
#include "tactex/estimation/geometric_simulator.h"
#include "tactex/estimation/observation.h"
#include "tactex/geometry/signed_distance_field.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"
#include "testing/execution_context.h"
#include "testing/paths.h"

namespace tactex::estimation {
namespace {

namespace fs = std::filesystem;
using geometry::TablePose;
using model::HandConfiguration;

struct DrillScene {
  model::HandModel hand;
  model::ObjectModel drill;
  geometry::SignedDistanceField sdf;
  std::unique_ptr<Filter> filter;
  std::unique_ptr<Filter> adaptive_filter;  // FilterConfig::adaptive_grid on
};

const DrillScene& Scene() {
  static const DrillScene* scene = [] {
    auto* s =
        new DrillScene{model::HandModel::LoadDefault(),
                       model::LoadObject(fs::path(TACTEX_DATA_DIR) / "objects" / "power_drill"),
                       {},
                       nullptr,
                       nullptr};
    s->sdf = geometry::SignedDistanceField::LoadOrBuild(s->drill.mesh, geometry::SdfOptions{},
                                                        tactex::testing::CacheDir());
    s->filter =
        std::make_unique<Filter>(s->hand, s->drill, s->sdf, tactex::testing::SharedContext());
    estimation::FilterConfig adaptive;
    adaptive.adaptive_grid.enabled = true;
    s->adaptive_filter = std::make_unique<Filter>(s->hand, s->drill, s->sdf,
                                                  tactex::testing::SharedContext(), adaptive);
    return s;
  }();
  return *scene;
}

// Palm down (approach −z), finger 3 toward +x, palm centre at `palm`.
HandConfiguration PalmDown(const Eigen::Vector3d& palm, double flex_rad = 0.0) {
  HandConfiguration config;
  config.hand_in_world.linear().col(0) = Eigen::Vector3d::UnitY();
  config.hand_in_world.linear().col(1) = Eigen::Vector3d::UnitX();
  config.hand_in_world.linear().col(2) = -Eigen::Vector3d::UnitZ();
  config.hand_in_world.translation() = palm;
  config.flex_rad = {flex_rad, flex_rad, flex_rad};
  return config;
}

// The lowest point of the hand's samples.
double LowestZ(const model::HandModel& hand, const HandConfiguration& config) {
  const std::vector<Eigen::Isometry3d> links = hand.LinkPoses(config);
  double lowest = 1e9;
  for (const model::SurfaceSample& sample : hand.surface_samples()) {
    lowest = std::min(lowest, (links[sample.link] * sample.point_in_link).z());
  }
  return lowest;
}

// An observation: the palm descends at (x, y) from z = 0.60 until its lowest point is at
// `lowest_z`, sampled every 5 mm; then the fingers in `closing` close fully (sampled every
// 0.05 rad) and the others stay.
Observation Descend(const model::HandModel& hand, double x, double y, double lowest_z,
                    const std::vector<ContactReading>& arm_contacts, std::vector<int> closing) {
  HandConfiguration stop = PalmDown({x, y, 0.60});
  stop.hand_in_world.translation().z() += lowest_z - LowestZ(hand, stop);
  Observation o;
  for (int m = 0; m < kNumMotions; ++m) o.motions[m].motion = static_cast<Motion>(m);
  MotionObservation& arm = o.motions[0];
  for (double z = 0.60; z > stop.hand_in_world.translation().z(); z -= 0.005) {
    arm.swept_path.push_back(PalmDown({x, y, z}));
  }
  arm.swept_path.push_back(stop);
  arm.stop = stop;
  arm.contacts = arm_contacts;
  for (int f = 0; f < model::kNumFingers; ++f) {
    MotionObservation& finger = o.motions[f + 1];
    finger.swept_path.push_back(stop);
    if (std::find(closing.begin(), closing.end(), f) != closing.end()) {
      for (double flex = 0.05; flex < hand.max_flex_rad(); flex += 0.05) {
        HandConfiguration c = stop;
        c.flex_rad[f] = flex;
        finger.swept_path.push_back(c);
      }
      HandConfiguration closed = stop;
      closed.flex_rad[f] = hand.max_flex_rad();
      finger.swept_path.push_back(closed);
    } else {
      finger.swept_path.push_back(stop);  // Touching already: it does not move.
    }
    finger.stop = finger.swept_path.back();
  }
  return o;
}

Observation ContactObservation(const model::HandModel& hand) {
  Observation probe = Descend(hand, 0.04, 0.0, 0.25, {}, {});
  const Eigen::Vector3d tip =
      hand.FingertipPosition(probe.motions[0].stop, model::Finger::kFinger3);
  ContactReading reading;
  reading.sensor = hand.SensorIndex("f3_tip_site");
  reading.kind = model::SensorKind::kFingertip;
  reading.location_world = {tip.x(), tip.y(), 0.25};
  reading.normal_world = Eigen::Vector3d::UnitZ();
  reading.normal_measured = true;
  return Descend(hand, 0.04, 0.0, 0.25, {reading}, {0, 1});
}

Observation NoContactObservation(const model::HandModel& hand) {
  return Descend(hand, -0.13, 0.0, 0.04, {}, {0, 1, 2});
}

belief::Belief HighUncertaintyPrior() {
  const TablePose mean{0, 0, 0};
  const double sx = 0.05, sy = 0.05, st = geometry::DegToRad(30);
  return belief::Belief::FromGaussian(mean, sx, sy, st,
                                      belief::PoseGrid::ForPrior(mean, sx, sy, st));
}

// Arg T: the observation model on T threads (the default FilterConfig's is 2).
void RunUpdate(benchmark::State& state, const Observation& observation,
               estimation::ContactMotion contact_motion = estimation::ContactMotion::kBump) {
  const DrillScene& scene = Scene();
  FilterConfig config;
  config.transition.contact_motion = contact_motion;
  config.observation.num_threads = static_cast<int>(state.range(0));
  const Filter filter(scene.hand, scene.drill, scene.sdf, tactex::testing::SharedContext(), config);
  const belief::Belief prior = HighUncertaintyPrior();
  const model::Wrt& wrt = scene.drill.FindWrt("sweep");
  double transition_ms = 0.0, observation_ms = 0.0;
  int runs = 0;
  UpdateResult last{.belief = prior};
  for (auto _ : state) {
    last = filter.Update(prior, wrt, prior.Map(), observation);
    transition_ms += last.transition_ms;
    observation_ms += last.observation_ms;
    ++runs;
    benchmark::DoNotOptimize(last);
  }
  state.counters["transition_ms"] = transition_ms / runs;
  state.counters["pushed_mass"] = last.transition_pushed_mass;
  state.counters["widened"] = last.widened;
  state.counters["observation_ms"] = observation_ms / runs;
  state.counters["cells"] = last.num_cells_evaluated;
  state.counters["terms"] = last.num_terms;
  state.counters["explained"] = last.explained;
  state.counters["belief_bytes"] = static_cast<double>(prior.memory_bytes());
  const std::vector<int> cells = prior.Support();
  const ObservationLikelihood likelihood =
      filter.observation_model().Evaluate(prior.grid(), cells, observation);
  state.counters["path_queries"] = static_cast<double>(likelihood.path_queries);
  state.counters["node_queries"] = static_cast<double>(likelihood.node_queries);
  state.counters["sample_queries"] = static_cast<double>(likelihood.sample_queries);
  state.counters["posterior_entropy"] = last.belief.Entropy();
}

void BM_FilterUpdateDrillContact(benchmark::State& state) {
  RunUpdate(state, ContactObservation(Scene().hand));
}
BENCHMARK(BM_FilterUpdateDrillContact)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The contact observation with the arm's guard firing 5 mm above its stop (the arm coasted
// on, as MujocoWorld records it), updated with ContactMotion::kPush: the push model's cost on
// the high prior (transition_ms), against BM_FilterUpdateDrillContact's bump mixture.
void BM_FilterUpdateDrillPush(benchmark::State& state) {
  Observation observation = ContactObservation(Scene().hand);
  MotionObservation& arm = observation.motions[0];
  HandConfiguration fired = arm.stop;
  fired.hand_in_world.translation().z() += 0.005;
  arm.path_after_contact = {fired, arm.stop};
  RunUpdate(state, observation, estimation::ContactMotion::kPush);
}
BENCHMARK(BM_FilterUpdateDrillPush)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FilterUpdateDrillNoContact(benchmark::State& state) {
  RunUpdate(state, NoContactObservation(Scene().hand));
}
BENCHMARK(BM_FilterUpdateDrillNoContact)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The contact observation's descent, stopped by the wrist instead (a felt stop, no reading):
// the felt factor's nearest-gap search at every cell, besides the swept paths.
Observation FeltObservation(const model::HandModel& hand) {
  Observation felt = Descend(hand, 0.04, 0.0, 0.25, {}, {0, 1});
  felt.motions[0].felt = true;
  return felt;
}

void BM_FilterUpdateDrillFelt(benchmark::State& state) {
  RunUpdate(state, FeltObservation(Scene().hand));
}
BENCHMARK(BM_FilterUpdateDrillFelt)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// A belief the touches have narrowed (σ 5 mm, 5 mm, 3° about the prior's mean, on the high
// prior's grid): where the adaptive belief has a fine lattice. Arg 0: the fixed grid's update;
// arg 1: the adaptive belief's (both lattices, and the refit).
void BM_NarrowUpdateDrillContact(benchmark::State& state) {
  const DrillScene& scene = Scene();
  const TablePose mean{0, 0, 0};
  const belief::Belief narrow = belief::Belief::FromGaussian(
      mean, 0.005, 0.005, geometry::DegToRad(3),
      belief::PoseGrid::ForPrior(mean, 0.05, 0.05, geometry::DegToRad(30)));
  const model::Wrt& wrt = scene.drill.FindWrt("sweep");
  const Observation observation = ContactObservation(scene.hand);
  const bool adaptive = state.range(0) == 1;
  const belief::AdaptiveBelief start = scene.adaptive_filter->Start(narrow);
  double fine_ms = 0.0;
  int runs = 0;
  for (auto _ : state) {
    if (adaptive) {
      const estimation::AdaptiveUpdateResult result =
          scene.adaptive_filter->Update(start, wrt, mean, observation);
      fine_ms += result.fine_ms;
      benchmark::DoNotOptimize(result);
    } else {
      benchmark::DoNotOptimize(scene.filter->Update(narrow, wrt, mean, observation));
    }
    ++runs;
  }
  state.counters["fine_ms"] = fine_ms / runs;
  state.counters["fine_cells"] = start.fine() ? start.fine()->num_cells() : 0;
  state.counters["fine_cell_mm"] =
      start.fine() ? 1e3 * start.fine()->grid().cell_size(belief::Axis::kX) : 0;
  state.counters["coarse_support"] = static_cast<double>(narrow.Support().size());
}
BENCHMARK(BM_NarrowUpdateDrillContact)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The contact factors alone of the drill's goal grasp, simulated in the geometric world with
// the drill 1 cm, 5 mm and 3° off the aim (its closing fingers' medial pads read the handle),
// over the whole high-prior grid on one thread. Arg 1: pads read on their face (the
// default); arg 0: at their centres (the paper's).
void BM_ObservationDrillPads(benchmark::State& state) {
  const DrillScene& scene = Scene();
  const GeometricSimulator simulator(scene.hand, scene.drill, scene.sdf, {});
  const model::Wrt& grasp = scene.drill.FindWrt(scene.drill.goal_wrt);
  Observation observation =
      simulator.Simulate(simulator.Prepare(grasp), {0, 0, 0}, {0.01, 0.005, geometry::DegToRad(3)});
  int pads = 0;
  for (MotionObservation& motion : observation.motions) {
    motion.swept_path.clear();  // No swept-path factor: the contacts' cost alone.
    for (const ContactReading& reading : motion.contacts) {
      pads += reading.kind == model::SensorKind::kPad;
    }
  }
  ObservationModelConfig config;
  config.num_threads = 1;
  config.pad_contact_on_face = state.range(0) == 1;
  const ObservationModel model(scene.hand, scene.drill, scene.sdf, tactex::testing::SharedContext(),
                               config);
  const belief::Belief prior = HighUncertaintyPrior();
  const std::vector<int> cells = prior.Support();
  for (auto _ : state) {
    benchmark::DoNotOptimize(model.Evaluate(prior.grid(), cells, observation));
  }
  state.counters["cells"] = static_cast<double>(cells.size());
  state.counters["pads"] = pads;
  state.counters["readings"] = observation.num_contacts();
}
BENCHMARK(BM_ObservationDrillPads)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void RunObservation(benchmark::State& state, int num_threads, int max_cells) {
  const DrillScene& scene = Scene();
  ObservationModelConfig config;
  config.num_threads = num_threads;
  const ObservationModel model(scene.hand, scene.drill, scene.sdf, tactex::testing::SharedContext(),
                               config);
  const belief::Belief prior = HighUncertaintyPrior();
  std::vector<int> cells = prior.Support();
  if (static_cast<int>(cells.size()) > max_cells) {
    std::stable_sort(cells.begin(), cells.end(), [&](int a, int b) {
      return prior.probabilities()[a] > prior.probabilities()[b];
    });
    cells.resize(max_cells);
    std::sort(cells.begin(), cells.end());
  }
  const Observation observation = NoContactObservation(scene.hand);
  ObservationLikelihood likelihood;
  for (auto _ : state) {
    likelihood = model.Evaluate(prior.grid(), cells, observation);
    benchmark::DoNotOptimize(likelihood);
  }
  state.counters["cells"] = static_cast<double>(cells.size());
  state.counters["path_queries"] = static_cast<double>(likelihood.path_queries);
  state.counters["node_queries"] = static_cast<double>(likelihood.node_queries);
  state.counters["sample_queries"] = static_cast<double>(likelihood.sample_queries);
}

void BM_ObservationDrillNoContact(benchmark::State& state) {
  RunObservation(state, static_cast<int>(state.range(0)), 1 << 30);
}
BENCHMARK(BM_ObservationDrillNoContact)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ObservationDrillNoContactFewCells(benchmark::State& state) {
  RunObservation(state, 2, 100);
}
BENCHMARK(BM_ObservationDrillNoContactFewCells)->Unit(benchmark::kMillisecond)->UseRealTime();

// The transition alone, for a contact observation (the stay and bump mixture).
void BM_TransitionDrillContact(benchmark::State& state) {
  const DrillScene& scene = Scene();
  const belief::Belief prior = HighUncertaintyPrior();
  const Observation observation = ContactObservation(scene.hand);
  const model::Wrt& wrt = scene.drill.FindWrt("sweep");
  for (auto _ : state) {
    TransitionResult result =
        scene.filter->transition_model().Apply(prior, wrt, prior.Map(), observation);
    benchmark::DoNotOptimize(result);
  }
}
BENCHMARK(BM_TransitionDrillContact)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace tactex::estimation
