#pragma once

// A shipped object with the planner's tables compiled for it: what the lookahead search and
// the RRG-Info policy tests run on.

#include <array>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "tactex/belief/pose_grid.h"
#include "tactex/estimation/filter.h"
#include "tactex/planning/compiled_model.h"
#include "testing/execution_context.h"
#include "testing/paths.h"
#include "testing/shipped.h"

namespace tactex::testing {

/// A shipped scene compiled by planning::CompileModel for the paper's high-uncertainty prior
/// (CompiledModelConfig's default σ: 5 cm, 5 cm, 30°) on a belief grid of the given counts,
/// with that grid and a filter of the object in its default configuration.
struct CompiledShippedScene {
  const model::HandModel& hand;
  const model::ObjectModel& object;
  const geometry::SignedDistanceField& sdf;
  planning::CompiledModelConfig config;
  planning::CompiledModel compiled;
  /// The belief grid the tables were compiled for: ForPrior at the origin with config's σ.
  belief::PoseGrid grid;
  estimation::Filter filter;
};

/// The config CompiledShipped compiles with: the default, on a belief grid of `counts` cells.
inline planning::CompiledModelConfig CompiledShippedConfig(const std::array<int, 3>& counts) {
  planning::CompiledModelConfig config;
  config.belief.counts = counts;
  return config;
}

/// Shipped(name) compiled on a grid of `counts` cells (x, y, θ), made once per test process
/// and per (name, counts): a grid coarser than the default (31 × 31 × 25) compiles in seconds
/// instead of minutes. The tables come from the build tree's cache (TestCacheDir(), through
/// LoadOrCompileModel, keyed by the compile format's version, the models and the config):
/// ctest runs every case in a process of its own, and compiling the long box's tables there
/// cost each lookahead and RRG-Info policy case 7-8 s in Release. The first process of a
/// build tree compiles them; compiling itself, and that loaded tables equal compiled ones,
/// is tested in CompiledModelTest, which never reads this cache. A change to the compile
/// that keeps kFormatVersion reaches these cases only in a new build tree (CI's clone).
inline const CompiledShippedScene& CompiledShipped(const std::string& name,
                                                   const std::array<int, 3>& counts) {
  static std::mutex mutex;
  static auto* scenes =
      new std::map<std::pair<std::string, std::array<int, 3>>, const CompiledShippedScene*>;
  const std::lock_guard<std::mutex> lock(mutex);
  const CompiledShippedScene*& scene = (*scenes)[{name, counts}];
  if (scene == nullptr) {
    const ShippedScene& shipped = Shipped(name);
    const planning::CompiledModelConfig config = CompiledShippedConfig(counts);
    const std::array<double, 3>& sigma = config.prior_sigma;
    scene = new CompiledShippedScene{
        shipped.hand,
        shipped.object,
        shipped.sdf,
        config,
        planning::LoadOrCompileModel(shipped.hand, shipped.object, shipped.sdf, config,
                                     TestCacheDir()),
        belief::PoseGrid::ForPrior({0, 0, 0}, sigma[0], sigma[1], sigma[2], config.belief),
        estimation::Filter(shipped.hand, shipped.object, shipped.sdf, SharedContext())};
  }
  return *scene;
}

}  // namespace tactex::testing
