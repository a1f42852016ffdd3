#include "dem_core/walls.hpp"

#include "views.hpp"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdexcept>

namespace py = pybind11;
using dem::TriangleMesh;
using dem::Vec3;

void bind_walls(py::module_& m) {
  py::class_<TriangleMesh>(m, "TriangleMesh")
      .def(py::init([](const dem_bindings::PointArray& verts,
                       py::array_t<long long, py::array::c_style | py::array::forcecast> tris) {
             if (tris.ndim() != 2 || tris.shape(1) != 3)
               throw std::invalid_argument("TriangleMesh: triangles must have shape (m, 3)");
             auto v = dem_bindings::to_points(verts, "TriangleMesh: vertices");
             std::vector<std::array<int, 3>> t(tris.shape(0));
             auto ta = tris.unchecked<2>();
             for (py::ssize_t i = 0; i < tris.shape(0); ++i)
               t[i] = {int(ta(i, 0)), int(ta(i, 1)), int(ta(i, 2))};
             return TriangleMesh(std::move(v), std::move(t));
           }),
           py::arg("vertices"), py::arg("triangles"))
      .def_property_readonly("n_triangles", &TriangleMesh::n_triangles);
}
