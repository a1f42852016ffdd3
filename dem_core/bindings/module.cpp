// pybind11 module dem_core._core: thin bindings only, no physics here.
#include "dem_core/particles.hpp"

#include <pybind11/pybind11.h>

namespace py = pybind11;

void bind_cell_locator(py::module_& m);
void bind_particles(py::module_& m);
void bind_contact(py::module_& m);
void bind_walls(py::module_& m);
void bind_system(py::module_& m);

PYBIND11_MODULE(_core, m) {
  m.doc() = "Compiled DEM core of gasgrain (private: use the dem_core package)";
  py::register_exception<dem::Unstable>(m, "UnstableError", PyExc_RuntimeError);
  bind_cell_locator(m);
  bind_particles(m);
  bind_contact(m);
  bind_walls(m);
  bind_system(m);
}
