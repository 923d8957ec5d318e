#include "paths.h"

#include <cstdlib>
#include <fstream>
#include <string>

#include "tactex/common/error.h"
#include "tactex/geometry/signed_distance_field.h"
#include "tactex/model/object_model.h"

namespace tactex::cli {
namespace {

std::string Environment(const char* name) {
  const char* value = std::getenv(name);
  return value != nullptr ? value : "";
}

}  // namespace

std::filesystem::path DataDir() { return model::DefaultDataDir(Environment("TACTEX_DATA_DIR")); }

std::filesystem::path CacheDir() {
  return geometry::DefaultCacheDir(Environment("TACTEX_CACHE_DIR"), Environment("XDG_CACHE_HOME"),
                                   Environment("HOME"));
}

std::string SearchPath() { return Environment("PATH"); }

model::HandModel LoadHand() { return model::HandModel::LoadFromDataDir(DataDir()); }

model::ObjectLibrary OpenLibrary(const std::vector<std::filesystem::path>& extra_roots) {
  return model::ObjectLibrary::InDataDir(DataDir(), extra_roots);
}

void WriteAtomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path temporary = path.string() + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) TACTEX_THROW(temporary.string() << ": cannot be written");
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) TACTEX_THROW(path.string() << ": cannot be written (" << error.message() << ")");
}

}  // namespace tactex::cli
