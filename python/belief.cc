// tactex.Grid and tactex.Belief: the belief over (x, y, θ) as numpy arrays indexed [i, j, k]
// (x, y, θ), the library's index order (x fastest) transposed.

#include "tactex/belief/belief.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "bindings.h"
#include "tactex/belief/pose_grid.h"
#include "tactex/common/error.h"
#include "tactex/experiment/episode.h"
#include "tactex/geometry/table_pose.h"

namespace tactex::python {
namespace {

using belief::Axis;
using belief::Belief;
using belief::PoseGrid;
using geometry::RadToDeg;

Axis ParseAxis(const std::string& name) {
  if (name == "x") return Axis::kX;
  if (name == "y") return Axis::kY;
  if (name == "theta") return Axis::kTheta;
  TACTEX_THROW("unknown axis '" << name << "'; valid: x, y, theta");
}

// θ is shown in degrees, as the rest of the Python API shows it.
double AxisUnit(Axis axis, double value) { return axis == Axis::kTheta ? RadToDeg(value) : value; }

py::array_t<double> AxisValues(const PoseGrid& grid, Axis axis) {
  py::array_t<double> values(grid.count(axis));
  auto out = values.mutable_unchecked<1>();
  for (int c = 0; c < grid.count(axis); ++c) out(c) = AxisUnit(axis, grid.AxisValue(axis, c));
  return values;
}

// The library's flat order is x fastest: as a C-order array that is [k][j][i], so the
// [i][j][k] array is its transpose, copied out contiguous.
py::array_t<double> GridArray(const PoseGrid& grid, std::span<const double> flat) {
  const auto [nx, ny, nt] = grid.counts();
  py::array_t<double> array({nx, ny, nt});
  auto out = array.mutable_unchecked<3>();
  for (int k = 0; k < nt; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) out(i, j, k) = flat[(k * ny + j) * nx + i];
    }
  }
  return array;
}

Belief FromArray(const PoseGrid& grid, const py::array_t<double, py::array::forcecast>& weights) {
  const auto [nx, ny, nt] = grid.counts();
  if (weights.ndim() != 3 || weights.shape(0) != nx || weights.shape(1) != ny ||
      weights.shape(2) != nt) {
    std::ostringstream shape;
    for (int d = 0; d < weights.ndim(); ++d) shape << (d > 0 ? ", " : "") << weights.shape(d);
    TACTEX_THROW("belief weights must have the grid's shape (" << nx << ", " << ny << ", " << nt
                                                               << "), got (" << shape.str() << ")");
  }
  const auto in = weights.unchecked<3>();
  std::vector<double> flat(grid.num_cells());
  for (int k = 0; k < nt; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) flat[(k * ny + j) * nx + i] = in(i, j, k);
    }
  }
  return Belief(grid, std::move(flat));
}

py::tuple Cells(const Belief& belief, double threshold) {
  const std::vector<int> support = belief.Support(threshold);
  const int n = static_cast<int>(support.size());
  py::array_t<double> poses({n, 3});
  py::array_t<double> probabilities(n);
  auto p = poses.mutable_unchecked<2>();
  auto q = probabilities.mutable_unchecked<1>();
  for (int c = 0; c < n; ++c) {
    const geometry::TablePose pose = belief.grid().CanonicalPose(support[c]);
    p(c, 0) = pose.x_m;
    p(c, 1) = pose.y_m;
    p(c, 2) = RadToDeg(pose.theta_rad);
    q(c) = belief.probability(support[c]);
  }
  return py::make_tuple(poses, probabilities);
}

}  // namespace

void BindBelief(py::module_& m) {
  py::class_<PoseGrid>(m, "Grid",
                       "A uniform grid over (x, y, theta): cells [i, j, k] along x, y, theta.")
      .def_property_readonly("shape",
                             [](const PoseGrid& g) {
                               return py::make_tuple(g.counts()[0], g.counts()[1], g.counts()[2]);
                             })
      .def_property_readonly("num_cells", &PoseGrid::num_cells)
      .def_property_readonly("centre", &PoseGrid::centre)
      .def_property_readonly(
          "x", [](const PoseGrid& g) { return AxisValues(g, Axis::kX); },
          "The cells' centres along x, metres.")
      .def_property_readonly(
          "y", [](const PoseGrid& g) { return AxisValues(g, Axis::kY); },
          "The cells' centres along y, metres.")
      .def_property_readonly(
          "theta_deg", [](const PoseGrid& g) { return AxisValues(g, Axis::kTheta); },
          "The cells' centres along theta, degrees.")
      .def_property_readonly(
          "cell_size",
          [](const PoseGrid& g) {
            return py::make_tuple(g.cell_size(Axis::kX), g.cell_size(Axis::kY),
                                  RadToDeg(g.cell_size(Axis::kTheta)));
          },
          "Cell widths: metres, metres, degrees.")
      .def_property_readonly("theta_wraps", &PoseGrid::theta_wraps)
      .def(
          "pose",
          [](const PoseGrid& g, int i, int j, int k) {
            if (i < 0 || j < 0 || k < 0 || i >= g.counts()[0] || j >= g.counts()[1] ||
                k >= g.counts()[2]) {
              throw py::index_error("cell index out of range");
            }
            return g.CanonicalPose(belief::CellIndex{i, j, k});
          },
          py::arg("i"), py::arg("j"), py::arg("k"),
          "The canonical pose (centre) of cell [i, j, k].")
      .def("__repr__", [](const PoseGrid& g) { return "Grid(" + g.ToString() + ")"; });

  py::class_<Belief> belief(m, "Belief",
                            "A multinomial belief over a Grid's cells (the paper, III-A).");
  belief
      .def_static("from_array", &FromArray, py::arg("grid"), py::arg("weights"),
                  "A belief from unnormalized weights of the grid's shape.")
      .def_property_readonly("grid", &Belief::grid)
      .def_property_readonly(
          "probabilities", [](const Belief& b) { return GridArray(b.grid(), b.probabilities()); },
          "The whole grid's probabilities, shape grid.shape, indexed [i, j, k] (a copy).")
      .def("cells", &Cells, py::kw_only(),
           py::arg("threshold") = belief::BeliefConfig{}.support_threshold,
           "The cells with probability above threshold: (poses (N, 3) as x, y, theta_deg; "
           "probabilities (N,)).")
      .def(
          "marginal",
          [](const Belief& b, const std::string& axis) {
            const std::vector<double> marginal = b.Marginal(ParseAxis(axis));
            return py::array_t<double>(static_cast<py::ssize_t>(marginal.size()), marginal.data());
          },
          py::arg("axis"), "The marginal along 'x', 'y' or 'theta' (sums to 1).")
      .def_property_readonly("map", &Belief::Map, "The MAP cell's canonical pose.")
      .def_property_readonly("mean", &Belief::Mean)
      .def_property_readonly(
          "std",
          [](const Belief& b) {
            const std::array<double, belief::kNumAxes> v = b.Variance();
            return py::make_tuple(std::sqrt(v[0]), std::sqrt(v[1]), RadToDeg(std::sqrt(v[2])));
          },
          "Standard deviations about the mean: metres, metres, degrees.")
      .def_property_readonly("entropy", &Belief::Entropy, "Nats.")
      .def_property_readonly("num_cells", &Belief::num_cells);
  DefRepr(belief, "Belief", {"map", "std", "entropy", "grid"});

  m.def("prior_belief", &experiment::PriorBelief, py::arg("config"),
        "The episode's Gaussian prior on its grid (config.prior_mean, config.uncertainty).");
}

}  // namespace tactex::python
