// Prints everything MujocoWorld's actions return, every double in hexadecimal (printf's %a),
// for a fixed set of actions: every WRT of every shipped object at three true poses, each in
// a fresh world; each object's goal grasp and lift; and, in one world per object, all its
// WRTs one after the other and then the lift, with the wrist sensor on and off. Two builds
// simulate identically when their outputs are equal byte for byte
// (tests/world/simulate_identity.sh; docs/performance.md, "A simulated action").
//
// Usage: tactex_simulate_fingerprint [OBJECT...]   (all shipped objects when none is named)
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "tactex/model/hand_model.h"
#include "tactex/model/object_model.h"
#include "tactex/world/mujoco_world.h"

namespace tactex::world {
namespace {

using geometry::TablePose;

void Print(const char* what, double v) { std::printf(" %s=%a", what, v); }

void Print(const char* what, const TablePose& p) {
  std::printf(" %s=(%a %a %a)", what, p.x_m, p.y_m, p.theta_rad);
}

void Print(const Eigen::Vector3d& v) { std::printf(" %a %a %a", v.x(), v.y(), v.z()); }

void Print(const model::HandConfiguration& c) {
  std::printf("   config");
  for (int r = 0; r < 3; ++r) {
    for (int col = 0; col < 4; ++col) std::printf(" %a", c.hand_in_world.matrix()(r, col));
  }
  std::printf(" spread %a flex", c.spread_rad);
  for (double f : c.flex_rad) std::printf(" %a", f);
  std::printf("\n");
}

void Print(const estimation::Observation& o) {
  std::printf("  feasible %d %s\n", o.feasible ? 1 : 0, o.infeasible_reason.c_str());
  for (const estimation::MotionObservation& m : o.motions) {
    std::printf("  motion %d felt %d swept %zu after %zu contacts %zu\n",
                static_cast<int>(m.motion), m.felt ? 1 : 0, m.swept_path.size(),
                m.path_after_contact.size(), m.contacts.size());
    std::printf("   stop\n");
    Print(m.stop);
    for (const model::HandConfiguration& c : m.swept_path) Print(c);
    std::printf("   after\n");
    for (const model::HandConfiguration& c : m.path_after_contact) Print(c);
    for (const estimation::ContactReading& r : m.contacts) {
      std::printf("   reading %d kind %d measured %d", r.sensor, static_cast<int>(r.kind),
                  r.normal_measured ? 1 : 0);
      Print(r.location_world);
      Print(r.normal_world);
      std::printf("\n");
    }
  }
}

void Print(const ActionTruth& t) {
  std::printf("  truth");
  Print("before", t.object_before);
  Print("after", t.object_after);
  std::printf(" toppled=%d unsensed=%d", t.object_toppled ? 1 : 0, t.unsensed_contacts);
  Print("sim_s", t.sim_seconds);
  if (t.phases) {
    Print("approach", t.phases->approach);
    Print("stop", t.phases->stop);
    Print("fingers", t.phases->fingers);
  }
  std::printf("\n");
}

// One action, its observation, truth and the world's pose afterwards; a divergence is an
// outcome too.
void Act(MujocoWorld& world, const model::Wrt& wrt, const TablePose& at, bool lift) {
  std::printf(" %s %s at (%a %a %a)\n", lift ? "lift" : "execute", wrt.name.c_str(), at.x_m, at.y_m,
              at.theta_rad);
  try {
    if (lift) {
      const GraspOutcome outcome = world.GraspAndLift(wrt, at);
      std::printf("  lifted %d\n", outcome.lifted ? 1 : 0);
      Print(outcome.observation);
    } else {
      Print(world.Execute(wrt, at));
    }
    Print(world.last_truth());
    std::printf(" ");
    Print("true_pose", world.TruePose());
    std::printf("\n");
  } catch (const SimulationDiverged& e) {
    std::printf("  diverged: %s\n", e.what());
  }
}

int Main(int argc, char** argv) {
  const std::filesystem::path objects_dir = std::filesystem::path(TACTEX_DATA_DIR) / "objects";
  std::vector<std::string> names;
  for (int i = 1; i < argc; ++i) names.emplace_back(argv[i]);
  if (names.empty()) {
    for (const auto& entry : std::filesystem::directory_iterator(objects_dir)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
  }
  const model::HandModel hand = model::HandModel::LoadDefault();
  const std::vector<TablePose> true_poses = {
      {0.0, 0.0, 0.0}, {0.02, -0.01, 0.3}, {-0.015, 0.02, -0.5}};
  const TablePose at{0.0, 0.0, 0.0};
  for (const std::string& name : names) {
    const model::ObjectModel object = model::LoadObject(objects_dir / name);
    for (size_t p = 0; p < true_poses.size(); ++p) {
      for (const model::Wrt& wrt : object.wrts) {
        std::printf("%s pose %zu fresh world\n", name.c_str(), p);
        MujocoWorld world(object, hand, true_poses[p], 1);
        Act(world, wrt, at, false);
      }
      std::printf("%s pose %zu fresh world\n", name.c_str(), p);
      MujocoWorld world(object, hand, true_poses[p], 1);
      Act(world, object.goal(), at, true);
    }
    for (const bool wrist : {true, false}) {
      MujocoWorldOptions options;
      options.wrist.enabled = wrist;
      std::printf("%s sequence, wrist %d\n", name.c_str(), wrist ? 1 : 0);
      MujocoWorld world(object, hand, true_poses[1], 3, options);
      for (const model::Wrt& wrt : object.wrts) Act(world, wrt, at, false);
      Act(world, object.goal(), at, true);
    }
  }
  return 0;
}

}  // namespace
}  // namespace tactex::world

int main(int argc, char** argv) { return tactex::world::Main(argc, argv); }
