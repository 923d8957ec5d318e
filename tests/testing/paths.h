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

}  // namespace tactex::testing
