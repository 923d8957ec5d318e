// Signed distance fields of the YCB power drill scan (16,384 triangles) at 2.5 mm with the
// default 3 cm padding: cold build, load from the disk cache, and queries.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "tactex/geometry/mesh.h"
#include "tactex/geometry/signed_distance_field.h"

namespace tactex::geometry {
namespace {

namespace fs = std::filesystem;

const fs::path kDrillScan = fs::path(TACTEX_YCB_DIR) / "035_power_drill.stl";

// The drill scan, loaded once; nullptr when the YCB folder is absent.
const TriangleMesh* DrillScan() {
  static const std::optional<TriangleMesh> mesh =
      fs::exists(kDrillScan) ? std::optional<TriangleMesh>(LoadMesh(kDrillScan)) : std::nullopt;
  return mesh ? &*mesh : nullptr;
}

// A cache folder of the benchmark's own, removed when it goes out of scope.
class ScratchCacheDir {
 public:
  explicit ScratchCacheDir(const std::string& name)
      : path_(fs::temp_directory_path() /
              ("tactex_benchmark_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
  }
  ~ScratchCacheDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void BM_SdfBuildPowerDrillScan(benchmark::State& state) {
  const TriangleMesh* mesh = DrillScan();
  if (mesh == nullptr) {
    state.SkipWithError(("YCB meshes not found: " + kDrillScan.string()).c_str());
    return;
  }
  const SdfOptions options;  // 2.5 mm, 3 cm padding.
  for (auto _ : state) {
    SignedDistanceField sdf = SignedDistanceField::Build(*mesh, options);
    benchmark::DoNotOptimize(sdf);
  }
  const SignedDistanceField sdf = SignedDistanceField::Build(*mesh, options);
  state.counters["nodes"] = static_cast<double>(sdf.dims().x()) * sdf.dims().y() * sdf.dims().z();
  state.counters["triangles"] = static_cast<double>(mesh->triangles.size());
}
BENCHMARK(BM_SdfBuildPowerDrillScan)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SdfLoadCachedPowerDrillScan(benchmark::State& state) {
  const TriangleMesh* mesh = DrillScan();
  if (mesh == nullptr) {
    state.SkipWithError(("YCB meshes not found: " + kDrillScan.string()).c_str());
    return;
  }
  const SdfOptions options;
  const ScratchCacheDir cache("sdf_load");
  SignedDistanceField::LoadOrBuild(*mesh, options, cache.path());  // Fill the cache.
  for (auto _ : state) {
    bool loaded = false;
    SignedDistanceField sdf =
        SignedDistanceField::LoadOrBuild(*mesh, options, cache.path(), &loaded);
    benchmark::DoNotOptimize(sdf);
    if (!loaded) {
      state.SkipWithError("the cache file was not used");
      break;
    }
  }
}
BENCHMARK(BM_SdfLoadCachedPowerDrillScan)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SdfQuery(benchmark::State& state) {
  const TriangleMesh* mesh = DrillScan();
  if (mesh == nullptr) {
    state.SkipWithError(("YCB meshes not found: " + kDrillScan.string()).c_str());
    return;
  }
  const ScratchCacheDir cache("sdf_query");
  const SignedDistanceField sdf = SignedDistanceField::LoadOrBuild(*mesh, {}, cache.path());
  // Points spread over the grid (as a hand's surface samples are, around the object).
  std::mt19937_64 generator(1);
  std::vector<Eigen::Vector3d> points(4096);
  for (Eigen::Vector3d& p : points) {
    for (int a = 0; a < 3; ++a) {
      p[a] =
          std::uniform_real_distribution<double>(sdf.origin()[a], sdf.max_corner()[a])(generator);
    }
  }
  size_t next = 0;
  Eigen::Vector3d gradient;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sdf.DistanceAndGradient(points[next], &gradient));
    benchmark::DoNotOptimize(gradient);
    next = (next + 1) % points.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SdfQuery);

}  // namespace
}  // namespace tactex::geometry
