#include "dem_core/contact/damping.hpp"
#include "dem_core/contact/materials.hpp"

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

namespace py = pybind11;

void bind_contact(py::module_& m) {
  using dem::Material;
  py::enum_<dem::NormalLaw>(m, "NormalLaw")
      .value("linear", dem::NormalLaw::linear)
      .value("hertz", dem::NormalLaw::hertz);
  py::enum_<dem::RollingLaw>(m, "RollingLaw")
      .value("none", dem::RollingLaw::none)
      .value("constant", dem::RollingLaw::constant)
      .value("epsd", dem::RollingLaw::epsd);
  py::class_<Material>(m, "Material")
      .def(py::init<>())
      .def_readwrite("name", &Material::name)
      .def_readwrite("stiffness", &Material::stiffness)
      .def_readwrite("tangential_stiffness", &Material::tangential_stiffness)
      .def_readwrite("youngs_modulus", &Material::youngs_modulus)
      .def_readwrite("poisson_ratio", &Material::poisson_ratio)
      .def_readwrite("restitution", &Material::restitution)
      .def_readwrite("friction", &Material::friction)
      .def_readwrite("rolling_friction", &Material::rolling_friction);
  py::class_<dem::PairOverride>(m, "PairOverride")
      .def(py::init<>())
      .def_readwrite("a", &dem::PairOverride::a)
      .def_readwrite("b", &dem::PairOverride::b)
      .def_readwrite("restitution", &dem::PairOverride::restitution)
      .def_readwrite("friction", &dem::PairOverride::friction)
      .def_readwrite("rolling_friction", &dem::PairOverride::rolling_friction)
      .def_readwrite("stiffness", &dem::PairOverride::stiffness)
      .def_readwrite("tangential_stiffness", &dem::PairOverride::tangential_stiffness);
  py::class_<dem::ContactSettings>(m, "ContactSettings")
      .def(py::init<>())
      .def_readwrite("law", &dem::ContactSettings::law)
      .def_readwrite("rolling", &dem::ContactSettings::rolling)
      .def_readwrite("tangential_damping_ratio", &dem::ContactSettings::tangential_damping_ratio)
      .def_readwrite("rolling_damping", &dem::ContactSettings::rolling_damping)
      .def_readwrite("wall_material", &dem::ContactSettings::wall_material)
      .def_readwrite("materials", &dem::ContactSettings::materials)
      .def_readwrite("overrides", &dem::ContactSettings::overrides)
      .def("validate", &dem::ContactSettings::validate);
  py::class_<dem::PairCoefficients>(m, "PairCoefficients")
      .def_readonly("kn", &dem::PairCoefficients::kn)
      .def_readonly("kt", &dem::PairCoefficients::kt)
      .def_readonly("e_star", &dem::PairCoefficients::e_star)
      .def_readonly("g_star", &dem::PairCoefficients::g_star)
      .def_readonly("restitution", &dem::PairCoefficients::restitution)
      .def_readonly("friction", &dem::PairCoefficients::friction)
      .def_readonly("rolling_friction", &dem::PairCoefficients::rolling_friction)
      .def_readonly("damping", &dem::PairCoefficients::damping);
  py::class_<dem::MaterialTable>(m, "MaterialTable")
      .def(py::init<const dem::ContactSettings&>(), py::arg("settings"))
      .def("pair", &dem::MaterialTable::pair, py::arg("a"), py::arg("b"),
           py::return_value_policy::copy)
      .def_property_readonly("size", &dem::MaterialTable::size)
      .def_property_readonly("any_friction", &dem::MaterialTable::any_friction);
  m.def("restitution_for_damping_ratio", &dem::restitution_for_damping_ratio);
  m.def("damping_ratio_for_restitution", &dem::damping_ratio_for_restitution);
  m.def("contact_duration", &dem::contact_duration, py::arg("m_eff"), py::arg("kn"),
        py::arg("zeta"));
  m.def("hertz_impact", [](double eta) {
    const auto r = dem::hertz_impact(eta);
    return py::make_tuple(r.restitution, r.scaled_duration);
  }, py::arg("eta"));
  m.def("hertz_damping_for_restitution", &dem::hertz_damping_for_restitution);
  m.def("hertz_contact_duration", &dem::hertz_contact_duration, py::arg("m_eff"),
        py::arg("r_eff"), py::arg("e_star"), py::arg("eta"), py::arg("v"));
}
