#include "paths.h"

#include <cstdlib>
#include <string>

#include "tactex/geometry/signed_distance_field.h"
#include "tactex/model/object_model.h"

namespace tactex::cli {
namespace {

std::string Environment(const char* name) {
  const char* value = std::getenv(name);
  return value != nullptr ? value : "";
}

}  // namespace

std::filesystem::path DataDir() {
  const std::string dir = Environment("TACTEX_DATA_DIR");
  return dir.empty() ? model::SourceDataDir() : std::filesystem::path(dir);
}

std::filesystem::path CacheDir() {
  return geometry::DefaultCacheDir(Environment("TACTEX_CACHE_DIR"), Environment("XDG_CACHE_HOME"),
                                   Environment("HOME"));
}

std::string SearchPath() { return Environment("PATH"); }

model::HandModel LoadHand() { return model::HandModel::Load(DataDir() / "hands" / "bh280.xml"); }

model::ObjectLibrary OpenLibrary(const std::vector<std::filesystem::path>& extra_roots) {
  std::vector<std::filesystem::path> roots = {DataDir() / "objects"};
  roots.insert(roots.end(), extra_roots.begin(), extra_roots.end());
  return model::ObjectLibrary(roots);
}

}  // namespace tactex::cli
