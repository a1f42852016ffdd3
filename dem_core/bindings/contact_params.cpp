#include "dem_core/contact_params.hpp"

#include <pybind11/pybind11.h>

namespace py = pybind11;
using dem::ContactParams;

void bind_contact_params(py::module_& m) {
  py::class_<ContactParams>(m, "ContactParams")
      .def(py::init<>())
      .def_readwrite("kn", &ContactParams::kn)
      .def_readwrite("kt", &ContactParams::kt)
      .def_readwrite("restitution", &ContactParams::restitution)
      .def_readwrite("friction", &ContactParams::friction)
      .def_readwrite("tangential_damping_ratio", &ContactParams::tangential_damping_ratio)
      .def("validate", &ContactParams::validate)
      .def("damping_ratio", &ContactParams::damping_ratio);
  m.def("restitution_for_damping_ratio", &dem::restitution_for_damping_ratio);
  m.def("damping_ratio_for_restitution", &dem::damping_ratio_for_restitution);
  m.def("contact_duration", &dem::contact_duration, py::arg("m_eff"), py::arg("kn"),
        py::arg("zeta"));
}
