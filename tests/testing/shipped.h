#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "tactex/geometry/signed_distance_field.h"
#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"
#include "testing/paths.h"

namespace tactex::testing {

/// A shipped object (data/objects/NAME) with the default hand and the object's SDF at the
/// default resolution, from the build tree's cache (TestCacheDir(), never the user's).
struct ShippedScene {
  model::HandModel hand;
  model::ObjectModel object;
  geometry::SignedDistanceField sdf;
};

/// The scene of a shipped object, loaded once per test process and kept to its end.
inline const ShippedScene& Shipped(const std::string& name) {
  static std::mutex mutex;
  static auto* scenes = new std::map<std::string, std::unique_ptr<ShippedScene>>;
  const std::lock_guard<std::mutex> lock(mutex);
  std::unique_ptr<ShippedScene>& scene = (*scenes)[name];
  if (!scene) {
    model::ObjectModel object =
        model::LoadObject(std::filesystem::path(TACTEX_DATA_DIR) / "objects" / name);
    geometry::SignedDistanceField sdf = CachedSdf(object.mesh);
    scene = std::make_unique<ShippedScene>(
        ShippedScene{model::HandModel::LoadDefault(), std::move(object), std::move(sdf)});
  }
  return *scene;
}

}  // namespace tactex::testing
