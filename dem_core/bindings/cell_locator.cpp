#include "dem_core/cell_locator.hpp"

#include "views.hpp"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <stdexcept>

namespace py = pybind11;
using dem::CellLocator;
using dem::Vec3;

void bind_cell_locator(py::module_& m) {
  py::class_<CellLocator>(m, "CellLocator")
      .def(py::init([](const dem_bindings::PointArray& verts,
                       py::array_t<std::int64_t, py::array::c_style | py::array::forcecast> cells) {
             if (cells.ndim() != 2) throw std::invalid_argument("CellLocator: cells (m, 4 or 8)");
             auto v = dem_bindings::to_points(verts, "CellLocator: vertices");
             std::vector<std::int64_t> c(cells.data(), cells.data() + cells.size());
             return CellLocator(std::move(v), std::move(c), static_cast<int>(cells.shape(1)));
           }),
           py::arg("vertices"), py::arg("cells"))
      .def("reference", &CellLocator::reference, py::arg("cell"), py::arg("x"))
      .def("contains", &CellLocator::contains, py::arg("cell"), py::arg("x"), py::arg("tol") = 1e-10)
      .def("locate", [](const CellLocator& l, const Vec3& x, dem::Index guess) {
             return l.locate(x, guess);
           }, py::arg("x"), py::arg("guess") = 0)
      .def("track", &CellLocator::track, py::arg("x"), py::arg("cells"),
           py::call_guard<py::gil_scoped_release>())
      .def("deposit", &CellLocator::deposit, py::arg("x"), py::arg("cells"), py::arg("value"),
           py::arg("nodal"))
      .def("interpolate", &CellLocator::interpolate, py::arg("x"), py::arg("cells"),
           py::arg("nodal"), py::arg("out"))
      .def("gradient", &CellLocator::gradient, py::arg("x"), py::arg("cells"), py::arg("nodal"),
           py::arg("out"))
      .def_property_readonly("n_cells", &CellLocator::n_cells)
      .def_property_readonly("n_vertices", &CellLocator::n_vertices);
}
