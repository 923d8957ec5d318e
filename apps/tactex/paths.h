#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"

namespace tactex::cli {

/// The data folder (hands, objects): $TACTEX_DATA_DIR when set, else the source tree's
/// `data/`. The CLI resolves it; the library reads no environment.
std::filesystem::path DataDir();

/// The cache folder of distance fields and planner tables: geometry::DefaultCacheDir of
/// $TACTEX_CACHE_DIR, $XDG_CACHE_HOME and $HOME.
std::filesystem::path CacheDir();

/// $PATH (empty when unset), where `tactex report` looks for gnuplot.
std::string SearchPath();

/// The objects of the data folder, `DataDir()/objects`, then those of `extra_roots` (--path).
model::ObjectLibrary OpenLibrary(const std::vector<std::filesystem::path>& extra_roots);

/// The Barrett hand of the data folder, `DataDir()/hands/bh280.xml`.
model::HandModel LoadHand();

/// Writes `text` to `path` through a temporary file renamed into place, so a reader never
/// sees half a file. @throws tactex::Error "PATH: cannot be written".
void WriteAtomically(const std::filesystem::path& path, const std::string& text);

}  // namespace tactex::cli
