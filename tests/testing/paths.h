#pragma once

// The cache folder tests and benchmarks use: the CLI's rule (geometry::DefaultCacheDir) on
// this process's environment, so that they share the CLI's caches. Tests may read the
// environment; the library does not.

#include <cstdlib>
#include <filesystem>
#include <string>

#include "tactex/geometry/signed_distance_field.h"

namespace tactex::testing {

inline std::filesystem::path CacheDir() {
  const auto env = [](const char* name) -> std::string {
    const char* value = std::getenv(name);
    return value != nullptr ? value : "";
  };
  return geometry::DefaultCacheDir(env("TACTEX_CACHE_DIR"), env("XDG_CACHE_HOME"), env("HOME"));
}

/// This process's PATH (empty when unset), for what the CLI looks up there.
inline std::string SearchPath() {
  const char* value = std::getenv("PATH");
  return value != nullptr ? value : "";
}

/// The build tree's own cache folder (never the user's): the distance fields of the shipped
/// meshes are built once per build tree instead of once per test process, which under the
/// sanitizers costs 20-30 s each.
inline std::filesystem::path TestCacheDir() { return TACTEX_TEST_CACHE_DIR; }

/// The signed distance field of `mesh`, loaded from TestCacheDir() or built and written there
/// (atomically, so parallel test processes may race for it).
inline geometry::SignedDistanceField CachedSdf(const geometry::TriangleMesh& mesh,
                                               const geometry::SdfOptions& options = {}) {
  return geometry::SignedDistanceField::LoadOrBuild(mesh, options, TestCacheDir());
}

}  // namespace tactex::testing
