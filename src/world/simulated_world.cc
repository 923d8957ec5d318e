#include "tactex/world/simulated_world.h"

#include "tactex/common/error.h"

namespace tactex::world {
namespace {

constexpr std::string_view kWorldKindNames[] = {"mujoco", "geometric"};

}  // namespace

std::string_view WorldKindName(WorldKind kind) { return kWorldKindNames[static_cast<int>(kind)]; }

WorldKind ParseWorldKind(std::string_view name) {
  for (int i = 0; i < 2; ++i) {
    if (kWorldKindNames[i] == name) return static_cast<WorldKind>(i);
  }
  TACTEX_THROW("unknown world '" << name << "'; valid: mujoco, geometric");
}

}  // namespace tactex::world
