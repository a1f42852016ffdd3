#include "dem_core/particles.hpp"

#include "views.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace py = pybind11;
using dem::Particles;
using dem_bindings::view1;
using dem_bindings::view3;

void bind_particles(py::module_& m) {
  py::class_<Particles>(m, "Particles")
      .def_property_readonly("x", [](py::object s) { return view3(s.cast<Particles&>().x, s); })
      .def_property_readonly("v", [](py::object s) { return view3(s.cast<Particles&>().v, s); })
      .def_property_readonly("omega",
                             [](py::object s) { return view3(s.cast<Particles&>().omega, s); })
      .def_property_readonly("force",
                             [](py::object s) { return view3(s.cast<Particles&>().force, s); })
      .def_property_readonly("torque",
                             [](py::object s) { return view3(s.cast<Particles&>().torque, s); })
      .def_property_readonly("radius",
                             [](py::object s) { return view1(s.cast<Particles&>().radius, s); })
      .def_property_readonly("mass",
                             [](py::object s) { return view1(s.cast<Particles&>().mass, s); })
      .def_property_readonly("density",
                             [](py::object s) { return view1(s.cast<Particles&>().density, s); })
      .def_property_readonly("id",
                             [](py::object s) {
                               auto& p = s.cast<Particles&>();
                               return py::array_t<std::int64_t>({p.id.size()},
                                                                {sizeof(std::int64_t)},
                                                                p.id.data(), s);
                             })
      .def_property_readonly("material",
                             [](py::object s) {
                               auto& p = s.cast<Particles&>();
                               return py::array_t<std::int32_t>({p.material.size()},
                                                                {sizeof(std::int32_t)},
                                                                p.material.data(), s);
                             })
      .def_readonly("n_owned", &Particles::n_owned)
      .def("__len__", &Particles::size);
}
