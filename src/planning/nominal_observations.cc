#include "tactex/planning/nominal_observations.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "tactex/common/error.h"
#include "tactex/common/parallel_for.h"

namespace tactex::planning {
namespace {

using belief::Axis;
using belief::PoseGrid;
using geometry::TablePose;

constexpr int kPosesPerChunk = 32;

// The nearest cell along one axis of `grid` to `value`, clamped (wrapped for a wrapping θ).
int NearestAlongAxis(const PoseGrid& grid, Axis axis, double value) {
  const int n = grid.count(axis);
  const int c = static_cast<int>(std::lround(grid.Coordinate(axis, value)));
  if (axis == Axis::kTheta && grid.theta_wraps()) return ((c % n) + n) % n;
  return std::clamp(c, 0, n - 1);
}

}  // namespace

bool NominalObservation::SameStructure(const NominalObservation& other) const {
  if (contacts.size() != other.contacts.size()) return false;
  if (felt_stop.has_value() != other.felt_stop.has_value()) return false;
  for (size_t c = 0; c < contacts.size(); ++c) {
    if (contacts[c].motion != other.contacts[c].motion ||
        contacts[c].sensor != other.contacts[c].sensor) {
      return false;
    }
  }
  return true;
}

NominalObservation ToNominal(const estimation::Observation& observation, const TablePose& at) {
  NominalObservation nominal;
  const Eigen::Isometry3d world_in_at = at.ToIsometry().inverse();
  for (int m = 0; m < estimation::kNumMotions; ++m) {
    for (const estimation::ContactReading& reading : observation.motions[m].contacts) {
      NominalContact contact;
      contact.motion = m;
      contact.sensor = reading.sensor;
      contact.location = world_in_at * reading.location_world;
      contact.normal = (world_in_at.linear() * reading.normal_world).normalized();
      contact.normal_measured = reading.normal_measured;
      contact.pad_axis = world_in_at.linear() * reading.pad_axis_world;
      nominal.contacts.push_back(contact);
    }
  }
  std::stable_sort(nominal.contacts.begin(), nominal.contacts.end(),
                   [](const NominalContact& a, const NominalContact& b) {
                     return a.motion != b.motion ? a.motion < b.motion : a.sensor < b.sensor;
                   });
  if (observation.felt()) {
    model::HandConfiguration stop = observation.motions[0].stop;
    stop.hand_in_world = world_in_at * stop.hand_in_world;
    nominal.felt_stop = stop;
  }
  return nominal;
}

estimation::Observation ToObservation(const NominalObservation& nominal, const TablePose& at) {
  estimation::Observation observation;
  for (int m = 0; m < estimation::kNumMotions; ++m) {
    observation.motions[m].motion = static_cast<estimation::Motion>(m);
  }
  const Eigen::Isometry3d at_in_world = at.ToIsometry();
  for (const NominalContact& contact : nominal.contacts) {
    if (contact.motion < 0 || contact.motion >= estimation::kNumMotions) {
      TACTEX_THROW("nominal contact on motion " << contact.motion << "; motions are 0..3");
    }
    estimation::ContactReading reading;
    reading.sensor = contact.sensor;
    reading.kind =
        contact.normal_measured ? model::SensorKind::kFingertip : model::SensorKind::kPad;
    reading.location_world = at_in_world * contact.location;
    reading.normal_world = at_in_world.linear() * contact.normal;
    reading.normal_measured = contact.normal_measured;
    reading.pad_axis_world = at_in_world.linear() * contact.pad_axis;
    observation.motions[contact.motion].contacts.push_back(reading);
  }
  if (nominal.felt_stop.has_value()) {
    estimation::MotionObservation& arm = observation.motions[0];
    arm.felt = true;
    arm.stop = *nominal.felt_stop;
    arm.stop.hand_in_world = at_in_world * nominal.felt_stop->hand_in_world;
  }
  return observation;
}

TablePose RelativePose(const TablePose& at, const TablePose& state) {
  return at.Inverse().Compose(state);
}

PoseGrid RelativeGridFor(const PoseGrid& belief_grid) {
  std::array<int, belief::kNumAxes> counts{};
  std::array<double, belief::kNumAxes> half_spans{};
  for (int a = 0; a < 2; ++a) {
    const Axis axis = static_cast<Axis>(a);
    counts[a] = 2 * belief_grid.count(axis) - 1;
    half_spans[a] = 0.5 * counts[a] * belief_grid.cell_size(axis);
  }
  const double dtheta = belief_grid.cell_size(Axis::kTheta);
  const int n_theta = belief_grid.count(Axis::kTheta);
  if (!belief_grid.theta_wraps() && 0.5 * (2 * n_theta - 1) * dtheta <= geometry::kPi) {
    counts[2] = 2 * n_theta - 1;
    half_spans[2] = 0.5 * counts[2] * dtheta;
  } else {
    counts[2] = std::max(1, static_cast<int>(std::lround(2.0 * geometry::kPi / dtheta)));
    half_spans[2] = geometry::kPi;
  }
  return PoseGrid({0.0, 0.0, 0.0}, counts, half_spans);
}

RelativeIndexer::RelativeIndexer(const PoseGrid& relative_grid, const PoseGrid& belief_grid,
                                 const TablePose& at)
    : nx_(belief_grid.count(Axis::kX)),
      ny_(belief_grid.count(Axis::kY)),
      rel_nx_(relative_grid.count(Axis::kX)),
      rel_ny_(relative_grid.count(Axis::kY)) {
  // r = at⁻¹ s: (rx, ry) = R(−θ_at) (s − at) in metres, then grid coordinates
  // (r / cell + (n − 1) / 2, the relative grid being centred on the identity).
  const double c = std::cos(at.theta_rad);
  const double s = std::sin(at.theta_rad);
  const double inv_x = 1.0 / relative_grid.cell_size(Axis::kX);
  const double inv_y = 1.0 / relative_grid.cell_size(Axis::kY);
  const double centre_u = 0.5 * (rel_nx_ - 1);
  const double centre_v = 0.5 * (rel_ny_ - 1);
  for (int i = 0; i < nx_; ++i) {
    const double dx = belief_grid.AxisValue(Axis::kX, i) - at.x_m;
    ux_x_.push_back(c * dx * inv_x + centre_u);
    vy_x_.push_back(-s * dx * inv_y + centre_v);
  }
  for (int j = 0; j < ny_; ++j) {
    const double dy = belief_grid.AxisValue(Axis::kY, j) - at.y_m;
    ux_y_.push_back(s * dy * inv_x);
    vy_y_.push_back(c * dy * inv_y);
  }
  for (int k = 0; k < belief_grid.count(Axis::kTheta); ++k) {
    const double rt = geometry::WrapAngle(belief_grid.AxisValue(Axis::kTheta, k) - at.theta_rad);
    theta_offset_.push_back(NearestAlongAxis(relative_grid, Axis::kTheta, rt) * rel_nx_ * rel_ny_);
  }
}

int RelativeIndexer::operator()(int cell) const {
  const int i = cell % nx_;
  const int j = (cell / nx_) % ny_;
  const int k = cell / (nx_ * ny_);
  const int u = std::clamp(static_cast<int>(std::lround(ux_x_[i] + ux_y_[j])), 0, rel_nx_ - 1);
  const int v = std::clamp(static_cast<int>(std::lround(vy_x_[i] + vy_y_[j])), 0, rel_ny_ - 1);
  return theta_offset_[k] + v * rel_nx_ + u;
}

NominalTable ComputeNominalTable(const estimation::GeometricSimulator& simulator,
                                 const model::Wrt& wrt, const PoseGrid& relative_grid,
                                 ExecutionContext& context, int num_threads) {
  const auto start = std::chrono::steady_clock::now();
  NominalTable table{relative_grid, {}, 0.0};
  table.observations.resize(relative_grid.num_cells());
  const estimation::PreparedWrt prepared = simulator.Prepare(wrt);
  const TablePose identity{0.0, 0.0, 0.0};
  ParallelFor(context, relative_grid.num_cells(), std::max(1, num_threads), kPosesPerChunk,
              [&](int begin, int end, int /*worker*/) {
                for (int r = begin; r < end; ++r) {
                  const estimation::Observation observation =
                      simulator.Simulate(prepared, identity, relative_grid.CanonicalPose(r));
                  table.observations[r] = ToNominal(observation, identity);
                }
              });
  table.compute_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return table;
}

std::vector<NominalObservation> NominalObservationsAt(
    const estimation::GeometricSimulator& simulator, const model::Wrt& wrt, const TablePose& at,
    const PoseGrid& grid, std::span<const int> cells, ExecutionContext& context, int num_threads) {
  std::vector<NominalObservation> out(cells.size());
  const estimation::PreparedWrt prepared = simulator.Prepare(wrt);
  ParallelFor(context, static_cast<int>(cells.size()), std::max(1, num_threads), kPosesPerChunk,
              [&](int begin, int end, int /*worker*/) {
                for (int n = begin; n < end; ++n) {
                  const estimation::Observation observation =
                      simulator.Simulate(prepared, at, grid.CanonicalPose(cells[n]));
                  out[n] = ToNominal(observation, at);
                }
              });
  return out;
}

}  // namespace tactex::planning
