#pragma once

// TEMPORARY (issue 12, item 3 waiting for item 2): the field visitors of the world option
// structs that the configs hold (CompiledModelConfig::world, DiagnosticsConfig::world,
// experiment::EpisodeConfig::world). Their owner is moving world::GeometricWorldOptions and
// world::Workspace out of world/ (into estimation/ and model/) and adding
// model::MotionPlanOptions. When that lands, each function below becomes its struct's member
// `template <typename Archive> void Serialize(Archive* a)` (the same lines, with
// TACTEX_NVP_OF(o, x) written TACTEX_NVP(x)), the EnumNames specialization moves beside
// UnsensedContact, MotionPlanOptions gets a Serialize of its own, the includes of this file
// go, and so does the file. Until then this is the only place that lists these structs'
// fields: the cache key (CompiledModelKey), the config JSON and the manifests visit them here.

#include "tactex/common/serialize.h"
#include "tactex/world/geometric_world.h"
#include "tactex/world/mujoco_world.h"
#include "tactex/world/workspace.h"

namespace tactex {
template <>
struct EnumNames<world::UnsensedContact> {
  static constexpr std::array<EnumEntry<world::UnsensedContact>, 2> kEntries = {{
      {world::UnsensedContact::kStop, "stop"},
      {world::UnsensedContact::kIgnore, "ignore"},
  }};
};
}  // namespace tactex

namespace tactex::world {

template <typename Archive>
void Serialize(Archive* a, Workspace* o) {
  a->Visit(TACTEX_NVP_OF(o, base_in_world));
  a->Visit(TACTEX_NVP_OF(o, shoulder_height_m));
  a->Visit(TACTEX_NVP_OF(o, reach_radius_m));
  a->Visit(TACTEX_NVP_OF(o, min_horizontal_reach_m));
  a->Visit(TACTEX_NVP_OF(o, max_approach_angle_rad));
}

template <typename Archive>
void Serialize(Archive* a, GeometricWorldOptions* o) {
  a->Visit(TACTEX_NVP_OF(o, start_position_m));
  a->Visit(TACTEX_NVP_OF(o, transit_height_m));
  a->Visit(TACTEX_NVP_OF(o, include_transit));
  a->Visit(TACTEX_NVP_OF(o, table));
  a->Visit(TACTEX_NVP_OF(o, arm_unsensed));
  a->Visit(TACTEX_NVP_OF(o, contact_tolerance_m));
  a->Visit(TACTEX_NVP_OF(o, simultaneous_contact_m));
  a->Visit(TACTEX_NVP_OF(o, arm_resolution_m));
  a->Visit(TACTEX_NVP_OF(o, finger_resolution_rad));
  a->Visit(TACTEX_NVP_OF(o, min_step_m));
  a->Visit(TACTEX_NVP_OF(o, record_swept_paths));
  a->Visit(TACTEX_NVP_OF(o, path_sample_spacing_m));
  a->Visit(TACTEX_NVP_OF(o, path_sample_spacing_rad));
  a->Visit(TACTEX_NVP_OF(o, finger_sample_spacing_rad));
  a->Visit(TACTEX_NVP_OF(o, fingertip_location_noise_m));
  a->Visit(TACTEX_NVP_OF(o, fingertip_normal_noise_rad));
  a->Visit(TACTEX_NVP_OF(o, check_workspace));
  a->Visit(TACTEX_NVP_OF(o, workspace));
}

template <typename Archive>
void Serialize(Archive* a, MujocoWorldOptions* o) {
  a->Visit(TACTEX_NVP_OF(o, timestep_s));
  a->Visit(TACTEX_NVP_OF(o, arm_speed_mps));
  a->Visit(TACTEX_NVP_OF(o, transit_speed_mps));
  a->Visit(TACTEX_NVP_OF(o, descent_speed_mps));
  a->Visit(TACTEX_NVP_OF(o, arm_turn_speed_radps));
  a->Visit(TACTEX_NVP_OF(o, finger_speed_radps));
  a->Visit(TACTEX_NVP_OF(o, transit_height_m));
  a->Visit(TACTEX_NVP_OF(o, start_position_m));
  a->Visit(TACTEX_NVP_OF(o, pad_threshold_n));
  a->Visit(TACTEX_NVP_OF(o, fingertip_threshold_n));
  a->Visit(TACTEX_NVP_OF(o, fingertip_location_noise_m));
  a->Visit(TACTEX_NVP_OF(o, fingertip_normal_noise_rad));
  a->Visit(TACTEX_NVP_OF(o, lift_height_m));
  a->Visit(TACTEX_NVP_OF(o, lifted_threshold_m));
  a->Visit(TACTEX_NVP_OF(o, path_sample_spacing_m));
  a->Visit(TACTEX_NVP_OF(o, finger_sample_spacing_rad));
  a->Visit(TACTEX_NVP_OF(o, arm_stiffness_npm));
  a->Visit(TACTEX_NVP_OF(o, arm_damping_nspm));
  a->Visit(TACTEX_NVP_OF(o, arm_max_force_n));
  a->Visit(TACTEX_NVP_OF(o, arm_rot_stiffness_nmprad));
  a->Visit(TACTEX_NVP_OF(o, arm_rot_damping_nmsprad));
  a->Visit(TACTEX_NVP_OF(o, arm_max_torque_nm));
  a->Visit(TACTEX_NVP_OF(o, workspace));
}

}  // namespace tactex::world
