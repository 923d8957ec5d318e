#include "tactex/experiment/object_synthesis.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <sstream>

#include "tactex/experiment/episode.h"
#include "tactex/geometry/table_pose.h"
#include "tactex/planning/diagnostics.h"

namespace tactex::experiment {
namespace {

// The footprint is the mesh within this height of its lowest point (as `tactex objects
// --check` measures it).
constexpr double kFootprintHeightM = 0.01;
// A scan is turned when its y side is this much longer than its x side; nearly square ones
// keep their file's heading.
constexpr double kTurnRatio = 1.1;

// The hand (docs/objects.md, "Nominal hand numbers"): fingertips 0.159 m ahead of the palm;
// the opposed pads 0.074 m apart at spread 0, fingers 1 and 2 0.124 m apart at spread 90.
constexpr double kFingertipReachM = 0.159;
constexpr double kOpenSpread0M = 0.074;
constexpr double kOpenSpread90M = 0.124;
constexpr double kPalmRadiusM = 0.0445;
// What "Writing waypoints" asks: the approach pose's fingertips 6 cm clear of the object
// (the rule is 5), the knuckles 5 mm short of the surface (the palm face 26 mm from it, the
// can's grasp), a top-down palm 9 cm above the top and no lower than 0.17 m (fingertips 1 cm
// above the table), side grasps no lower than 0.055 m (palm's rim 1 cm above the table).
constexpr double kApproachClearM = 0.06;
constexpr double kSidePalmStandoffM = 0.026;
constexpr double kTopPalmAboveTopM = 0.09;
constexpr double kTopPalmLowestM = 0.17;
constexpr double kSideLowestM = 0.055;
// Room the fingers need beside an object for a pinch or a wrap to close on it.
constexpr double kFitMarginM = 0.004;
// A side grasp's fingers wrap around the object with their medial links: the can (6.8 cm)
// fits, and the sides may reach this far past the open pads.
constexpr double kSideWrapM = 0.03;
// Points on the surface no farther apart than this, for widths and the front face.
constexpr double kSampleSpacingM = 0.004;

std::vector<Eigen::Vector3d> SurfacePoints(const geometry::TriangleMesh& mesh) {
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d& b = mesh.vertices[t[1]];
    const Eigen::Vector3d& c = mesh.vertices[t[2]];
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / kSampleSpacingM)));
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        points.push_back(a + (static_cast<double>(i) / n) * (b - a) +
                         (static_cast<double>(j) / n) * (c - a));
      }
    }
  }
  return points;
}

model::Wrt GoalWrt(const std::string& name, const std::string& description, double spread_deg,
                   const Eigen::Vector3d& start, const Eigen::Vector3d& stop,
                   const Eigen::Vector3d& approach, const Eigen::Vector3d& finger3) {
  model::Wrt wrt;
  wrt.name = name;
  wrt.kind = model::WrtKind::kGoal;
  wrt.description = description;
  wrt.spread_rad = geometry::DegToRad(spread_deg);
  wrt.waypoints = {model::HandPoseFromApproach(start, approach, finger3),
                   model::HandPoseFromApproach(stop, approach, finger3)};
  return wrt;
}

std::string Number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", std::abs(value) < 5e-10 ? 0.0 : value);
  return buffer;
}

std::string Vector(const Eigen::Vector3d& v) {
  return "[" + Number(v.x()) + ", " + Number(v.y()) + ", " + Number(v.z()) + "]";
}

// A YAML block scalar's lines, indented.
std::string Block(const std::string& text, const std::string& indent) {
  std::string out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out += indent + line + "\n";
  return out;
}

model::Wrt InfoWrt(const std::string& name, const std::string& description, double spread_deg,
                   const Eigen::Vector3d& start, const Eigen::Vector3d& stop,
                   const Eigen::Vector3d& approach, const Eigen::Vector3d& finger3) {
  model::Wrt wrt = GoalWrt(name, description, spread_deg, start, stop, approach, finger3);
  wrt.kind = model::WrtKind::kInfo;
  return wrt;
}

// The extreme of the surface along `direction` among the points within `half_width` of
// `centre` across it (the face a poke meets), or infinity where there is none.
double FaceAlong(const std::vector<Eigen::Vector3d>& surface, const Eigen::Vector3d& direction,
                 const Eigen::Vector3d& centre, double half_width) {
  double nearest = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : surface) {
    const Eigen::Vector3d off = p - centre;
    if ((off - off.dot(direction) * direction).lpNorm<Eigen::Infinity>() > half_width) continue;
    nearest = std::min(nearest, off.dot(direction));
  }
  return nearest;
}

}  // namespace

MeshPlacement PlaceOnTable(const geometry::TriangleMesh& mesh) {
  MeshPlacement placement;
  const Eigen::Vector3d extent = mesh.max_corner() - mesh.min_corner();
  if (extent.y() > kTurnRatio * extent.x()) placement.rotation_z_deg = 90.0;
  const geometry::TriangleMesh turned = ApplyPlacement(mesh, placement);
  const double bottom = turned.min_corner().z();
  Eigen::AlignedBox2d footprint;
  for (const Eigen::Vector3d& v : turned.vertices) {
    if (v.z() <= bottom + kFootprintHeightM) footprint.extend(v.head<2>());
  }
  const Eigen::Vector2d centre = footprint.center();
  placement.offset_m = {-centre.x(), -centre.y(), -bottom};
  return placement;
}

geometry::TriangleMesh ApplyPlacement(const geometry::TriangleMesh& mesh,
                                      const MeshPlacement& placement) {
  // As LoadObject reads mesh_rotation_deg [0, 0, rz] and then mesh_offset_m.
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(geometry::DegToRad(placement.rotation_z_deg), Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  geometry::TriangleMesh placed = mesh;
  for (Eigen::Vector3d& v : placed.vertices) v = rotation * v + placement.offset_m;
  return placed;
}

std::vector<model::Wrt> SampleGoalGrasps(const geometry::TriangleMesh& placed_mesh) {
  const Eigen::Vector3d low = placed_mesh.min_corner();
  const Eigen::Vector3d high = placed_mesh.max_corner();
  const double top = high.z();
  const Eigen::Vector3d down(0, 0, -1);
  std::vector<model::Wrt> grasps;

  // Top-down: the palm 9 cm above the top, the fingertips no lower than 1 cm above the table.
  const double stop_z = std::max(kTopPalmLowestM, top + kTopPalmAboveTopM);
  const double start_z = top + kFingertipReachM + kApproachClearM;
  const Eigen::Vector3d top_start(0, 0, start_z), top_stop(0, 0, stop_z);
  const double width_x = high.x() - low.x();
  const double width_y = high.y() - low.y();
  for (double spread : {0.0, 12.0}) {
    const std::string s = "s" + Number(spread);
    if (width_y + 2 * kFitMarginM <= kOpenSpread0M) {
      grasps.push_back(
          GoalWrt("top_y_" + s,
                  "Top-down pinch across y at the footprint's centre (spread " + Number(spread) +
                      " deg): fingers 1 and 2 on the -y side, finger 3 on +y. Written by tactex "
                      "synthesize.",
                  spread, top_start, top_stop, down, Eigen::Vector3d::UnitY()));
    }
    if (width_x + 2 * kFitMarginM <= kOpenSpread0M) {
      grasps.push_back(
          GoalWrt("top_x_" + s,
                  "Top-down pinch across x at the footprint's centre (spread " + Number(spread) +
                      " deg): fingers 1 and 2 on the -x side, finger 3 on +x. Written by tactex "
                      "synthesize.",
                  spread, top_start, top_stop, down, Eigen::Vector3d::UnitX()));
    }
  }
  if (width_x + 2 * kFitMarginM <= kOpenSpread90M) {
    grasps.push_back(GoalWrt(
        "top_s90",
        "Top-down grasp at spread 90 deg: fingers 1 and 2 face each other across x, finger 3 "
        "on the +y side. Written by tactex synthesize.",
        90.0, top_start, top_stop, down, Eigen::Vector3d::UnitY()));
  }

  // From the robot's side (−y), hand x up: fingers 1 and 2 on −x, finger 3 on +x.
  const std::vector<Eigen::Vector3d> surface = SurfacePoints(placed_mesh);
  std::vector<double> heights;
  for (double share : {0.5, 0.7}) {
    const double z = std::clamp(share * top, kSideLowestM, std::max(kSideLowestM, top - 0.03));
    if (heights.empty() || std::abs(z - heights.back()) >= 0.01) heights.push_back(z);
  }
  for (double z : heights) {
    // The surface the palm's disc faces, and the object's width between the fingers there.
    double front_y = std::numeric_limits<double>::infinity();
    double band_low_x = std::numeric_limits<double>::infinity();
    double band_high_x = -std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& p : surface) {
      if (std::abs(p.z() - z) > kPalmRadiusM) continue;
      band_low_x = std::min(band_low_x, p.x());
      band_high_x = std::max(band_high_x, p.x());
      if (std::abs(p.x()) <= kPalmRadiusM) front_y = std::min(front_y, p.y());
    }
    if (!std::isfinite(front_y)) continue;
    if (band_high_x - band_low_x > kOpenSpread0M + kSideWrapM) continue;
    const std::string label = "side_z" + std::to_string(static_cast<int>(std::lround(1000 * z)));
    const Eigen::Vector3d stop(0, front_y - kSidePalmStandoffM, z);
    const Eigen::Vector3d start(0, front_y - kFingertipReachM - kApproachClearM, z);
    grasps.push_back(GoalWrt(
        label,
        "Side grasp from -y at z = " + Number(z) +
            " m, hand x up: fingers 1 and 2 on the -x side, finger 3 on +x, the knuckles 5 mm "
            "short of the surface. Written by tactex synthesize.",
        0.0, start, stop, Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX()));
  }
  return grasps;
}

std::vector<model::Wrt> SampleInfoWrts(const geometry::TriangleMesh& placed_mesh) {
  const Eigen::Vector3d low = placed_mesh.min_corner();
  const Eigen::Vector3d high = placed_mesh.max_corner();
  const double top = high.z();
  const double width_y = high.y() - low.y();
  const Eigen::Vector3d down(0, 0, -1);
  const std::vector<Eigen::Vector3d> surface = SurfacePoints(placed_mesh);
  std::vector<model::Wrt> wrts;

  // Finger 3's tip (0.05 m along hand y from the palm at spread 0) 1.5 cm into the top near
  // the middle, fingers 1 and 2 passing the −y side (the can's poke_top).
  constexpr double kFinger3OffsetM = 0.05;
  const double y = 0.015 - kFinger3OffsetM;
  if (low.y() > y - kFinger3OffsetM + 0.01) {
    wrts.push_back(InfoWrt(
        "poke_top",
        "Finger 3's tip onto the top from above, near the middle, fingers 1 and 2 beside the -y "
        "side: the top's height and, closing, the -y side. Written by tactex synthesize.",
        0.0, {0, y, top + kFingertipReachM + kApproachClearM},
        {0, y, top + kFingertipReachM - 0.015}, down, Eigen::Vector3d::UnitY()));
  }
  // A row of fingertips (0.05 m below the palm, 0.025 m apart along x) against a face,
  // ending 1 cm past it (the pitcher's body_poke).
  constexpr double kRowBelowPalmM = 0.05;
  const double row_z = std::max(0.03, 0.6 * top);
  const double front_y = FaceAlong(surface, Eigen::Vector3d::UnitY(), {0, 0, row_z}, 0.035);
  if (std::isfinite(front_y)) {
    wrts.push_back(InfoWrt(
        "face_poke",
        "A row of three fingertips (spread 180 deg, finger 3 pointing down) against the -y face "
        "at z = " +
            Number(row_z) +
            " m: y, and theta from which tip touches. Written by tactex "
            "synthesize.",
        180.0, {0, front_y - kFingertipReachM - kApproachClearM, row_z + kRowBelowPalmM},
        {0, front_y - kFingertipReachM + 0.01, row_z + kRowBelowPalmM}, Eigen::Vector3d::UnitY(),
        down));
  }
  const double back_x = FaceAlong(surface, Eigen::Vector3d::UnitX(), {0, 0, row_z}, 0.035);
  if (std::isfinite(back_x)) {
    wrts.push_back(InfoWrt("end_poke_nx",
                           "A row of three fingertips against the -x end at z = " + Number(row_z) +
                               " m: x. Written by tactex synthesize.",
                           180.0,
                           {back_x - kFingertipReachM - kApproachClearM, 0, row_z + kRowBelowPalmM},
                           {back_x - kFingertipReachM + 0.01, 0, row_z + kRowBelowPalmM},
                           Eigen::Vector3d::UnitX(), down));
  }
  // Top-down over an end at spread 90: fingers 1 and 2 straddle the object across y, finger 3
  // beyond the end swings back into its face when closing (the box's end_touch).
  if (width_y + 2 * kFitMarginM <= kOpenSpread90M) {
    const double stop_z = std::max(kTopPalmLowestM, top + 0.07);
    for (int sign : {1, -1}) {
      const double x = sign > 0 ? high.x() - 0.005 : low.x() + 0.005;
      wrts.push_back(InfoWrt(
          sign > 0 ? "end_touch_px" : "end_touch_nx",
          std::string("Top-down over the ") + (sign > 0 ? "+x" : "-x") +
              " end at spread 90 deg, fingers 1 and 2 either side across y; closing, finger 3 "
              "swings into the end face: x. Written by tactex synthesize.",
          90.0, {x, 0, top + kFingertipReachM + kApproachClearM}, {x, 0, stop_z}, down,
          Eigen::Vector3d(sign, 0, 0)));
    }
  }
  return wrts;
}

InfoChoice ChooseInfoWrts(const model::ObjectModel& object, const model::HandModel& hand,
                          const geometry::SignedDistanceField& sdf,
                          const std::vector<model::Wrt>& candidates,
                          const InfoChoiceOptions& options) {
  InfoChoice choice;
  model::ObjectModel with_all = object;
  with_all.wrts.insert(with_all.wrts.end(), candidates.begin(), candidates.end());
  const planning::InformativenessReport report =
      planning::DiagnoseInformativeness(hand, with_all, sdf);
  choice.goal_failures = report.goal_failures;
  choice.goal_sufficient = report.goal_sufficient;
  choice.set_sufficient = report.goal_sufficient;
  choice.set_failures = report.goal_failures;
  for (const model::Wrt& wrt : candidates) {
    InfoCandidate record{.wrt = wrt.name};
    for (const planning::WrtInformativeness& w : report.wrts) {
      if (w.wrt == wrt.name) record.repairs = w.repairs;
    }
    record.why = choice.goal_sufficient ? "not needed: the goal alone suffices"
                                        : "repairs none of the goal's failures";
    choice.candidates.push_back(record);
  }
  if (choice.goal_sufficient) return choice;

  // Most repairs first; the first of equals in the candidates' order.
  std::vector<size_t> order(candidates.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return choice.candidates[a].repairs > choice.candidates[b].repairs;
  });
  model::ObjectModel chosen = object;
  for (size_t i : order) {
    InfoCandidate& record = choice.candidates[i];
    if (record.repairs == 0) continue;
    if (choice.set_sufficient || static_cast<int>(choice.chosen.size()) >= options.max_wrts) {
      record.why = "not needed: the set already suffices or is full";
      continue;
    }
    PushSurveyConfig survey;
    survey.aims = options.push_aims;
    survey.seed = options.seed;
    record.pushes = Summarize(SurveyPushes(object, hand, &sdf, candidates[i], survey));
    record.surveyed = true;
    char buffer[160];
    if (record.pushes.feasible < options.min_feasible_share * record.pushes.aims) {
      std::snprintf(buffer, sizeof(buffer), "in reach in %d of %d aims", record.pushes.feasible,
                    record.pushes.aims);
      record.why = buffer;
      continue;
    }
    if (record.pushes.max_push_m > options.max_push_m) {
      std::snprintf(buffer, sizeof(buffer),
                    "pushes up to %.1f mm (%d of %d aims beyond 5 mm or 3 deg)",
                    1000 * record.pushes.max_push_m, record.pushes.pushed, record.pushes.feasible);
      record.why = buffer;
      continue;
    }
    if (record.pushes.touched == 0) {
      record.why = "touched nothing in its aims";
      continue;
    }
    record.chosen = true;
    std::snprintf(buffer, sizeof(buffer),
                  "chosen: touched in %d of %d feasible aims, pushed at most %.1f mm",
                  record.pushes.touched, record.pushes.feasible, 1000 * record.pushes.max_push_m);
    record.why = buffer;
    choice.chosen.push_back(candidates[i]);
    chosen.wrts.push_back(candidates[i]);
    const planning::InformativenessReport now =
        planning::DiagnoseInformativeness(hand, chosen, sdf);
    choice.set_sufficient = now.set_sufficient;
    choice.set_failures = now.set_failures;
  }
  return choice;
}

std::string ObjectYaml(const SynthesizedObject& object) {
  std::ostringstream out;
  out << "# Written by tactex synthesize (docs/objects.md, \"Synthesizing an object\").\n";
  out << "name: " << object.name << "\n";
  out << "description: >\n" << Block(object.description, "  ");
  out << "mesh: " << object.mesh_file << "\n";
  out << "convex_parts: " << object.convex_parts_file << "\n";
  out << "mesh_rotation_deg: [0, 0, " << Number(object.placement.rotation_z_deg) << "]\n";
  out << "mesh_offset_m: " << Vector(object.placement.offset_m) << "\n";
  out << "mass_kg: " << Number(object.mass_kg) << "\n";
  out << "friction: " << Number(object.friction) << "\n";
  out << "symmetric: " << (object.symmetric ? "true" : "false") << "\n";
  const auto goal = std::find_if(object.wrts.begin(), object.wrts.end(), [](const model::Wrt& w) {
    return w.kind == model::WrtKind::kGoal;
  });
  out << "goal:\n";
  out << "  wrt: " << (goal != object.wrts.end() ? goal->name : std::string()) << "\n";
  out << "  tolerance: {x: " << Number(object.tolerance.x_m)
      << ", y: " << Number(object.tolerance.y_m);
  if (!object.symmetric) {
    out << ", theta_deg: " << Number(geometry::RadToDeg(object.tolerance.theta_rad));
  }
  out << "}";
  if (!object.tolerance_comment.empty()) out << "  # " << object.tolerance_comment;
  out << "\n";
  out << "wrts:\n";
  for (const model::Wrt& wrt : object.wrts) {
    out << "  - name: " << wrt.name << "\n";
    out << "    kind: " << model::WrtKindName(wrt.kind) << "\n";
    if (!wrt.description.empty()) out << "    description: >\n" << Block(wrt.description, "      ");
    out << "    spread_deg: " << Number(geometry::RadToDeg(wrt.spread_rad)) << "\n";
    if (wrt.preshape_flex_rad != 0.0) {
      out << "    preshape_flex_deg: " << Number(geometry::RadToDeg(wrt.preshape_flex_rad)) << "\n";
    }
    if (!wrt.close_fingers) out << "    close_fingers: false\n";
    out << "    waypoints:\n";
    for (const Eigen::Isometry3d& pose : wrt.waypoints) {
      out << "      - {position: " << Vector(pose.translation())
          << ", approach: " << Vector(pose.linear().col(2))
          << ", finger3: " << Vector(pose.linear().col(1)) << "}\n";
    }
  }
  return out.str();
}

std::vector<Trial> GraspScreenTrials(const std::string& object, const GraspScreenOptions& options) {
  const std::string group = "synthesize/" + object + "/screen";
  std::vector<Trial> trials;
  for (int repetition = 0; repetition < options.trials; ++repetition) {
    Trial trial{.suite = std::string(kCalibrateSuite),
                .id = group + "/" + std::to_string(repetition),
                .group = group,
                .kind = TrialKind::kCalibration,
                .object = object,
                .repetition = repetition};
    trial.seed = TrialSeed(options.seed, trial.id);
    // The error comes from the trial's own seed, so the same seed screens the same way.
    std::mt19937_64 rng(DeriveSeed(trial.seed, 3));
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    const double x = options.error.x_m * unit(rng);
    const double y = options.error.y_m * unit(rng);
    const double theta = options.error.theta_rad * unit(rng);
    trial.aim_error = geometry::TablePose{x, y, theta};
    trials.push_back(trial);
  }
  return trials;
}

}  // namespace tactex::experiment
