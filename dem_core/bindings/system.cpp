#include "dem_core/system.hpp"

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

namespace py = pybind11;
using dem::DemSystem;
using dem::Vec3;

void bind_system(py::module_& m) {
  py::class_<DemSystem>(m, "DemSystem")
      .def(py::init<const dem::ContactParams&, const Vec3&, double, double>(),
           py::arg("contact"), py::arg("gravity"), py::arg("dt"), py::arg("skin"))
      .def_property_readonly("particles", py::overload_cast<>(&DemSystem::particles),
                             py::return_value_policy::reference_internal)
      .def("add_particles", &DemSystem::add_particles, py::arg("x"), py::arg("v"),
           py::arg("radius"), py::arg("density"))
      .def("add_plane", &DemSystem::add_plane, py::arg("point"), py::arg("normal"))
      .def("add_mesh", &DemSystem::add_mesh, py::arg("mesh"))
      .def("invalidate", &DemSystem::invalidate)
      .def("step", &DemSystem::step, py::arg("n"), py::call_guard<py::gil_scoped_release>())
      .def_property("dt", &DemSystem::dt, &DemSystem::set_dt)
      .def_property("skin", &DemSystem::skin, &DemSystem::set_skin)
      .def_property_readonly("gravity", &DemSystem::gravity)
      .def_property_readonly("time", &DemSystem::time)
      .def_property_readonly("steps", &DemSystem::steps)
      .def_property_readonly("list_builds", &DemSystem::list_builds)
      .def_property_readonly("n_pairs", &DemSystem::n_pairs)
      .def_property_readonly("n_contacts", &DemSystem::n_contacts)
      .def_property_readonly("history_size", &DemSystem::history_size)
      .def_property_readonly("memory_bytes", &DemSystem::memory_bytes)
      .def_property_readonly("friction_on", &DemSystem::friction_on)
      .def("contact_energy", &DemSystem::contact_energy);
}
