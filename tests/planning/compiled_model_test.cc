#include "tactex/planning/compiled_model.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "tactex/common/error.h"
#include "testing/temp_dir.h"
#include "testing/shipped.h"

namespace tactex::planning {
namespace {

using geometry::DegToRad;

using Scene = testing::ShippedScene;

const Scene& LongBox() { return testing::Shipped("box"); }

// A very coarse grid (7 × 7 × 5 cells) keeps every compile here well under a second.
CompiledModelConfig Coarse() {
  CompiledModelConfig config;
  config.belief.counts = {7, 7, 5};
  return config;
}

void ExpectSameModel(const CompiledModel& a, const CompiledModel& b) {
  EXPECT_EQ(a.key, b.key);
  EXPECT_EQ(a.object, b.object);
  EXPECT_TRUE(a.relative_grid == b.relative_grid);
  ASSERT_EQ(a.wrts.size(), b.wrts.size());
  for (size_t j = 0; j < a.wrts.size(); ++j) {
    const CompiledWrt& x = a.wrts[j];
    const CompiledWrt& y = b.wrts[j];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.kind, y.kind);
    EXPECT_EQ(x.assignment, y.assignment) << x.name;
    EXPECT_EQ(x.num_kept, y.num_kept);
    ASSERT_EQ(x.clusters.size(), y.clusters.size()) << x.name;
    for (size_t c = 0; c < x.clusters.size(); ++c) {
      const CompiledCluster& p = x.clusters[c];
      const CompiledCluster& q = y.clusters[c];
      EXPECT_EQ(p.stats.representative, q.stats.representative);
      EXPECT_EQ(p.stats.kept, q.stats.kept);
      EXPECT_EQ(p.stats.probabilities, q.stats.probabilities);
      EXPECT_EQ(p.log_likelihood_steps, q.log_likelihood_steps) << x.name << " " << c;
      ASSERT_TRUE(p.representative.SameStructure(q.representative));
      for (size_t k = 0; k < p.representative.contacts.size(); ++k) {
        EXPECT_EQ(p.representative.contacts[k].location, q.representative.contacts[k].location);
      }
    }
  }
}

TEST(CompiledModelTest, TheCacheIsWrittenOnceAndReadsBackTheSameModel) {
  const Scene& s = LongBox();
  const testing::TempDir cache;
  const CompiledModel first = LoadOrCompileModel(s.hand, s.object, s.sdf, Coarse(), cache.path());
  EXPECT_FALSE(first.loaded_from_cache);
  EXPECT_GT(first.compile_ms, 0.0);
  const std::filesystem::path file = CompiledModelPath(cache.path(), "box", first.key);
  ASSERT_TRUE(std::filesystem::exists(file));
  EXPECT_EQ(first.file_bytes, std::filesystem::file_size(file));
  const CompiledModel second = LoadOrCompileModel(s.hand, s.object, s.sdf, Coarse(), cache.path());
  EXPECT_TRUE(second.loaded_from_cache);
  EXPECT_EQ(second.compile_ms, 0.0);
  ExpectSameModel(first, second);
  // One file per model: nothing else (no leftover temporary) in the folder.
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(cache.path()))
    files += entry.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(CompiledModelTest, ACorruptCacheFileIsRecompiledNotTrusted) {
  const Scene& s = LongBox();
  const testing::TempDir cache;
  const CompiledModel compiled =
      LoadOrCompileModel(s.hand, s.object, s.sdf, Coarse(), cache.path());
  const std::filesystem::path file = CompiledModelPath(cache.path(), "box", compiled.key);
  const auto size = std::filesystem::file_size(file);
  std::filesystem::resize_file(file, size / 2);
  const CompiledModel truncated =
      LoadOrCompileModel(s.hand, s.object, s.sdf, Coarse(), cache.path());
  EXPECT_FALSE(truncated.loaded_from_cache);
  ExpectSameModel(compiled, truncated);
  // Rewritten whole: the next load reads it.
  EXPECT_EQ(std::filesystem::file_size(file), size);
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(8);
    f.put('\x7f');  // the format version
  }
  EXPECT_FALSE(
      LoadOrCompileModel(s.hand, s.object, s.sdf, Coarse(), cache.path()).loaded_from_cache);
  EXPECT_TRUE(
      LoadOrCompileModel(s.hand, s.object, s.sdf, Coarse(), cache.path()).loaded_from_cache);
}

TEST(CompiledModelTest, TheKeyFollowsTheObjectTheGridAndTheConfigButNotTheThreads) {
  const Scene& s = LongBox();
  const uint64_t key = CompiledModelKey(s.hand, s.object, s.sdf, Coarse());
  CompiledModelConfig threads = Coarse();
  threads.num_threads = 1;
  EXPECT_EQ(CompiledModelKey(s.hand, s.object, s.sdf, threads), key);
  CompiledModelConfig grid = Coarse();
  grid.belief.counts = {7, 7, 7};
  EXPECT_NE(CompiledModelKey(s.hand, s.object, s.sdf, grid), key);
  CompiledModelConfig sigma = Coarse();
  sigma.prior_sigma[2] = DegToRad(3);
  EXPECT_NE(CompiledModelKey(s.hand, s.object, s.sdf, sigma), key);
  CompiledModelConfig merge = Coarse();
  merge.reduction.merge_distance = 3.0;
  EXPECT_NE(CompiledModelKey(s.hand, s.object, s.sdf, merge), key);
  model::ObjectModel moved = s.object;
  moved.wrts[1].waypoints[1].translation().x() += 0.001;
  EXPECT_NE(CompiledModelKey(s.hand, moved, s.sdf, Coarse()), key);
}

TEST(CompiledModelTest, CompilingIsDeterministicForAnyThreadCount) {
  const Scene& s = LongBox();
  CompiledModelConfig one = Coarse();
  one.num_threads = 1;
  ExpectSameModel(CompileModel(s.hand, s.object, s.sdf, one),
                  CompileModel(s.hand, s.object, s.sdf, Coarse()));
}

TEST(CompiledModelTest, EachKeptClusterIsBestExplainedNearItsOwnRelativePose) {
  const Scene& s = LongBox();
  const CompiledModel model = CompileModel(s.hand, s.object, s.sdf, Coarse());
  ASSERT_EQ(model.wrts.size(), s.object.wrts.size());
  for (const CompiledWrt& wrt : model.wrts) {
    EXPECT_EQ(static_cast<int>(wrt.assignment.size()), model.relative_grid.num_cells());
    int kept = 0;
    for (const CompiledCluster& cluster : wrt.clusters) {
      if (!cluster.stats.kept) {
        EXPECT_TRUE(cluster.log_likelihood_steps.empty());
        continue;
      }
      ++kept;
      ASSERT_EQ(static_cast<int>(cluster.log_likelihood_steps.size()),
                model.relative_grid.num_cells());
      // Within 3 nats of the best pose: a fingertip's residuals are zero there, but a pad's
      // reading is its centre, a few millimetres off the surface, which poses a cell away
      // may explain better.
      EXPECT_LE(cluster.log_likelihood_steps[cluster.stats.representative], 12) << wrt.name;
      EXPECT_EQ(wrt.assignment[cluster.stats.representative], &cluster - wrt.clusters.data());
    }
    EXPECT_EQ(kept, wrt.num_kept);
    EXPECT_GT(wrt.kept_mass[2], 0.9) << wrt.name;
  }
  EXPECT_GT(model.memory_bytes(), 0u);
  EXPECT_NO_THROW(model.Find("end_touch"));
  EXPECT_THROW(model.Find("nothing"), Error);
}

TEST(CompiledModelTest, BadInputIsRejected) {
  const Scene& s = LongBox();
  EXPECT_THROW(LoadOrCompileModel(s.hand, s.object, s.sdf, Coarse(), ""), Error);
  CompiledModelConfig config = Coarse();
  config.prior_sigma[0] = 0.0;
  EXPECT_THROW(CompileModel(s.hand, s.object, s.sdf, config), Error);
  config = Coarse();
  config.likelihood_step_nats = -1.0;
  EXPECT_THROW(CompileModel(s.hand, s.object, s.sdf, config), Error);
}

}  // namespace
}  // namespace tactex::planning
