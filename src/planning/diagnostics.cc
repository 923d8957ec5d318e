#include "tactex/planning/diagnostics.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "tactex/common/config_check.h"
#include "tactex/common/error.h"
#include "tactex/common/parallel_for.h"
#include "tactex/estimation/observation_model.h"

namespace tactex::planning {
namespace {

using geometry::TablePose;

constexpr const char* kAxisNames[3] = {"x", "y", "theta"};

double Angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
}

// An offset along one axis in the units people read: cm or degrees.
std::string Offset(int axis, double value) {
  char buffer[32];
  if (axis == 2) {
    std::snprintf(buffer, sizeof(buffer), "%.1f deg", geometry::RadToDeg(value));
  } else {
    std::snprintf(buffer, sizeof(buffer), "%.1f cm", 100.0 * value);
  }
  return buffer;
}

AxisVerdict Verdict(int axis, const std::vector<int>& pure, const std::vector<bool>& outside,
                    const std::vector<bool>& fails, const std::vector<TablePose>& offsets) {
  AxisVerdict verdict;
  verdict.axis = axis;
  for (int d : pure) {
    if (!outside[d] || !fails[d]) continue;
    const double value = std::abs(axis == 0   ? offsets[d].x_m
                                  : axis == 1 ? offsets[d].y_m
                                              : offsets[d].theta_rad);
    if (verdict.failures == 0 || value < verdict.min_failing_offset)
      verdict.min_failing_offset = value;
    verdict.max_failing_offset = std::max(verdict.max_failing_offset, value);
    ++verdict.failures;
  }
  verdict.informative = verdict.failures == 0;
  return verdict;
}

}  // namespace

double Informativeness(const NominalObservation& a, const NominalObservation& b,
                       const model::HandModel& hand) {
  if (!a.SameStructure(b)) return 0.0;
  const estimation::ObservationModelConfig model;
  double exponent = 0.0;
  if (a.felt_stop.has_value()) {
    // A felt stop tells where the palm stopped, to within the felt factor's σf.
    const double df =
        (a.felt_stop->hand_in_world.translation() - b.felt_stop->hand_in_world.translation())
            .norm() /
        model.sigma_felt_m;
    exponent += df * df;
  }
  for (size_t c = 0; c < a.contacts.size(); ++c) {
    const model::SensorKind kind = hand.sensors().at(a.contacts[c].sensor).kind;
    const double dl =
        (a.contacts[c].location - b.contacts[c].location).norm() / model.SigmaLocation(kind);
    const double dn = Angle(a.contacts[c].normal, b.contacts[c].normal) / model.SigmaNormal(kind);
    exponent += dl * dl + dn * dn;
  }
  return std::exp(-exponent / 8.0);
}

bool DiagnosticsConfig::IsValid(std::string* error) const {
  for (int a = 0; a < 3; ++a) {
    if (!Require(counts[a] >= 1 && counts[a] % 2 == 1, "counts[" + std::to_string(a) + "]",
                 "odd and >= 1", counts[a], error)) {
      return false;
    }
  }
  return Require(informative_below > 0.0 && informative_below <= 1.0, "informative_below",
                 "in (0, 1]", informative_below, error) &&
         CheckPositive(span_tolerances, "span_tolerances", error) &&
         CheckAtLeast(num_threads, 1, "num_threads", error);
}

InformativenessReport DiagnoseInformativeness(const model::HandModel& hand,
                                              const model::ObjectModel& object,
                                              const geometry::SignedDistanceField& sdf,
                                              const DiagnosticsConfig& config,
                                              ExecutionContext* context) {
  if (context == nullptr) {
    ExecutionContext own;
    return DiagnoseInformativeness(hand, object, sdf, config, &own);
  }
  const auto start = std::chrono::steady_clock::now();
  ThrowIfInvalid(config, "DiagnosticsConfig");
  const model::Wrt& goal = object.goal();
  const model::GoalRegion& region = object.goal_region;

  // Offsets of j from k, x fastest, and which are pure offsets along one axis.
  std::array<int, 3> counts = config.counts;
  if (object.symmetric) counts[2] = 1;
  const std::array<double, 3> tolerance = {region.x_m, region.y_m, region.theta_rad};
  std::array<std::vector<double>, 3> values;
  for (int a = 0; a < 3; ++a) {
    const int half = (counts[a] - 1) / 2;
    for (int c = 0; c < counts[a]; ++c) {
      values[a].push_back(half == 0 ? 0.0
                                    : config.span_tolerances * tolerance[a] * (c - half) / half);
    }
  }
  std::vector<TablePose> offsets;
  std::array<std::vector<int>, 3> pure;
  for (int k = 0; k < counts[2]; ++k) {
    for (int j = 0; j < counts[1]; ++j) {
      for (int i = 0; i < counts[0]; ++i) {
        const std::array<int, 3> index = {i, j, k};
        const int d = static_cast<int>(offsets.size());
        offsets.push_back({values[0][i], values[1][j], values[2][k]});
        for (int a = 0; a < 3; ++a) {
          bool along = true;
          for (int b = 0; b < 3; ++b) {
            if (b != a && index[b] != (counts[b] - 1) / 2) along = false;
          }
          if (along) pure[a].push_back(d);
        }
      }
    }
  }
  const int n = static_cast<int>(offsets.size());
  const TablePose identity{0.0, 0.0, 0.0};
  std::vector<bool> outside(n);
  int pairs = 0;
  for (int d = 0; d < n; ++d) {
    outside[d] = !region.Contains(identity, offsets[d], object.symmetric);
    pairs += outside[d];
  }

  estimation::GeometricSimulatorOptions options = config.world;
  options.record_swept_paths = false;
  options.fingertip_location_noise_m = 0.0;
  options.fingertip_normal_noise_rad = 0.0;
  const estimation::GeometricSimulator simulator(hand, object, sdf, options);
  const double threshold = config.informative_below;

  // I^k (the action at the true pose k = identity, the object at j = offset) and I^j (the
  // action at j, the object at k: seen from j, at offset⁻¹) for every WRT.
  const size_t num_wrts = object.wrts.size();
  std::vector<std::vector<double>> at_true(num_wrts, std::vector<double>(n));
  std::vector<std::vector<double>> at_other(num_wrts, std::vector<double>(n));
  for (size_t w = 0; w < num_wrts; ++w) {
    const estimation::PreparedWrt prepared = simulator.Prepare(object.wrts[w]);
    const NominalObservation centred =
        ToNominal(simulator.Simulate(prepared, identity, identity), identity);
    ParallelFor(
        *context, n, std::max(1, config.num_threads), 16, [&](int begin, int end, int /*worker*/) {
          for (int d = begin; d < end; ++d) {
            const NominalObservation j_seen_from_k =
                ToNominal(simulator.Simulate(prepared, identity, offsets[d]), identity);
            const NominalObservation k_seen_from_j =
                ToNominal(simulator.Simulate(prepared, identity, offsets[d].Inverse()), identity);
            at_true[w][d] = Informativeness(centred, j_seen_from_k, hand);
            at_other[w][d] = Informativeness(centred, k_seen_from_j, hand);
          }
        });
  }

  InformativenessReport report;
  report.object = object.name;
  report.goal_wrt = goal.name;
  report.threshold = threshold;
  report.pairs = pairs;
  size_t goal_index = 0;
  for (size_t w = 0; w < num_wrts; ++w) {
    if (&object.wrts[w] == &goal) goal_index = w;
  }
  const auto tells = [&](size_t w, int d) {
    return at_true[w][d] <= threshold && at_other[w][d] <= threshold;
  };
  std::vector<bool> goal_fails(n, false);
  std::vector<bool> set_fails(n, false);
  for (int d = 0; d < n; ++d) {
    if (!outside[d]) continue;
    goal_fails[d] = !tells(goal_index, d);
    bool any_true = false;
    bool any_other = false;
    for (size_t w = 0; w < num_wrts; ++w) {
      any_true = any_true || at_true[w][d] <= threshold;
      any_other = any_other || at_other[w][d] <= threshold;
    }
    set_fails[d] = !(any_true && any_other);
    report.goal_failures += goal_fails[d];
    report.set_failures += set_fails[d];
  }
  report.goal_sufficient = report.goal_failures == 0;
  report.set_sufficient = report.set_failures == 0;
  for (int a = 0; a < 3; ++a) {
    report.goal_axes[a] = Verdict(a, pure[a], outside, goal_fails, offsets);
    report.set_axes[a] = Verdict(a, pure[a], outside, set_fails, offsets);
  }
  for (size_t w = 0; w < num_wrts; ++w) {
    WrtInformativeness entry;
    entry.wrt = object.wrts[w].name;
    entry.kind = object.wrts[w].kind;
    for (int d = 0; d < n; ++d) {
      if (!outside[d]) continue;
      entry.failures += !tells(w, d);
      if (w != goal_index && goal_fails[d]) {
        const bool repaired = (at_true[goal_index][d] <= threshold || at_true[w][d] <= threshold) &&
                              (at_other[goal_index][d] <= threshold || at_other[w][d] <= threshold);
        entry.repairs += repaired;
      }
    }
    for (int a = 0; a < 3; ++a) {
      AxisProfile& profile = entry.axes[a];
      profile.axis = a;
      for (int d : pure[a]) {
        profile.offsets.push_back(a == 0   ? offsets[d].x_m
                                  : a == 1 ? offsets[d].y_m
                                           : offsets[d].theta_rad);
        profile.outside_goal.push_back(outside[d]);
        profile.at_true.push_back(at_true[w][d]);
        profile.at_other.push_back(at_other[w][d]);
      }
    }
    report.wrts.push_back(std::move(entry));
  }
  report.elapsed_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return report;
}

std::string ToText(const InformativenessReport& report) {
  std::ostringstream out;
  char number[64];
  std::snprintf(number, sizeof(number), "%.2f", report.threshold);
  out << "Informativeness of " << report.object << "'s WRTs (the paper's condition (1); a WRT "
      << "tells two poses apart when I <= " << number << "; " << report.pairs
      << " pose pairs with one outside the other's goal set):\n";
  const auto axes = [&](const std::array<AxisVerdict, 3>& verdicts, bool symmetric_theta) {
    for (const AxisVerdict& v : verdicts) {
      if (v.axis == 2 && symmetric_theta) continue;
      out << "  " << kAxisNames[v.axis] << ": ";
      if (v.informative) {
        out << "informative\n";
      } else {
        out << "uninformative for offsets of " << Offset(v.axis, v.min_failing_offset) << " to "
            << Offset(v.axis, v.max_failing_offset) << " (" << v.failures << " offsets along "
            << kAxisNames[v.axis] << " alone)\n";
      }
    }
  };
  const bool no_theta = std::all_of(report.wrts.begin(), report.wrts.end(),
                                    [](const auto& w) { return w.axes[2].offsets.size() <= 1; });
  out << "Goal WRT '" << report.goal_wrt
      << "' alone: " << (report.goal_sufficient ? "sufficient" : "NOT sufficient");
  if (!report.goal_sufficient) {
    out << ": " << report.goal_failures << " of " << report.pairs << " pairs indistinguishable";
  }
  out << "\n";
  axes(report.goal_axes, no_theta);
  if (!report.goal_sufficient) {
    out << "WRTs that repair it:";
    bool any = false;
    for (const WrtInformativeness& w : report.wrts) {
      if (w.wrt == report.goal_wrt) continue;
      out << (any ? "; " : " ") << w.wrt << " repairs " << w.repairs << " of "
          << report.goal_failures;
      any = true;
    }
    out << (any ? "\n" : " none (the object has no other WRT)\n");
  }
  out << "The whole set {";
  for (size_t w = 0; w < report.wrts.size(); ++w) out << (w ? ", " : "") << report.wrts[w].wrt;
  out << "}: " << (report.set_sufficient ? "sufficient" : "NOT sufficient");
  if (!report.set_sufficient) {
    out << ": " << report.set_failures << " of " << report.pairs << " pairs indistinguishable";
  }
  out << "\n";
  if (!report.set_sufficient) axes(report.set_axes, no_theta);
  out << "I along each axis alone, action at the true pose / at the other pose ('.' inside the "
         "goal set):\n";
  for (const WrtInformativeness& w : report.wrts) {
    for (const AxisProfile& profile : w.axes) {
      if (profile.offsets.size() <= 1) continue;
      out << "  " << w.wrt << " " << kAxisNames[profile.axis] << " ["
          << Offset(profile.axis, profile.offsets.front()) << " .. "
          << Offset(profile.axis, profile.offsets.back()) << "]:";
      for (size_t i = 0; i < profile.offsets.size(); ++i) {
        if (!profile.outside_goal[i]) {
          out << " .";
          continue;
        }
        std::snprintf(number, sizeof(number), " %.2f/%.2f", profile.at_true[i],
                      profile.at_other[i]);
        out << number;
      }
      out << "\n";
    }
  }
  return out.str();
}

}  // namespace tactex::planning
