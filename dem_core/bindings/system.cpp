#include "dem_core/system.hpp"

#include "views.hpp"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdexcept>

namespace py = pybind11;
using dem::DemSystem;
using dem::Vec3;

namespace {
using IntArray = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
using RealArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

void require_rows(const py::array& a, py::ssize_t n, py::ssize_t cols, const char* name) {
  if (a.shape(0) != n || (cols > 0 && (a.ndim() != 2 || a.shape(1) != cols)))
    throw std::invalid_argument(std::string("contact history: ") + name +
                                " has the wrong shape");
}

py::tuple pairs_to_numpy(const std::vector<dem::PairHistory>& history, int width) {
  const py::ssize_t n = static_cast<py::ssize_t>(history.size());
  IntArray ids({n, py::ssize_t(2)});
  RealArray values({n, py::ssize_t(width)});
  auto id = ids.mutable_unchecked<2>();
  auto h = values.mutable_unchecked<2>();
  for (py::ssize_t k = 0; k < n; ++k) {
    id(k, 0) = history[k].id_a;
    id(k, 1) = history[k].id_b;
    for (int d = 0; d < width; ++d) h(k, d) = history[k].values[d];
  }
  return py::make_tuple(ids, values);
}

std::vector<dem::PairHistory> pairs_from_numpy(IntArray ids, RealArray values, int width) {
  const py::ssize_t n = ids.ndim() == 2 ? ids.shape(0) : 0;
  require_rows(ids, n, 2, "pair ids");
  require_rows(values, n, width, "pair histories (one column per history value of the law)");
  auto id = ids.unchecked<2>();
  auto h = values.unchecked<2>();
  std::vector<dem::PairHistory> history(n);
  for (py::ssize_t k = 0; k < n; ++k) {
    history[k] = {id(k, 0), id(k, 1), {}};
    for (int d = 0; d < width; ++d) history[k].values[d] = h(k, d);
  }
  return history;
}

py::tuple walls_to_numpy(const std::vector<dem::WallHistory>& history, int width) {
  const py::ssize_t n = static_cast<py::ssize_t>(history.size());
  IntArray ids({n}), keys({n});
  RealArray values({n, py::ssize_t(width)}), normal({n, py::ssize_t(3)});
  for (py::ssize_t k = 0; k < n; ++k) {
    ids.mutable_at(k) = history[k].id;
    keys.mutable_at(k) = history[k].key;
    for (int d = 0; d < width; ++d) values.mutable_at(k, d) = history[k].values[d];
    for (int d = 0; d < 3; ++d) normal.mutable_at(k, d) = history[k].normal[d];
  }
  return py::make_tuple(ids, keys, values, normal);
}

std::vector<dem::WallHistory> walls_from_numpy(IntArray ids, IntArray keys, RealArray values,
                                               RealArray normal, int width) {
  const py::ssize_t n = ids.shape(0);
  require_rows(keys, n, 0, "wall keys");
  require_rows(values, n, width, "wall histories (one column per history value of the law)");
  require_rows(normal, n, 3, "wall normals");
  std::vector<dem::WallHistory> history(n);
  for (py::ssize_t k = 0; k < n; ++k) {
    history[k] = {ids.at(k), keys.at(k), {}, Vec3(normal.at(k, 0), normal.at(k, 1), normal.at(k, 2))};
    for (int d = 0; d < width; ++d) history[k].values[d] = values.at(k, d);
  }
  return history;
}

std::vector<Eigen::Index> to_rows(const IntArray& rows) {
  return std::vector<Eigen::Index>(rows.data(), rows.data() + rows.size());
}
}  // namespace

void bind_system(py::module_& m) {
  m.def("points_near", [](const dem_bindings::PointArray& a, const dem_bindings::PointArray& b,
                          double cut) {
    const auto to_mat = [](const dem_bindings::PointArray& p) {
      if (p.ndim() != 2 || p.shape(1) != 3) throw std::invalid_argument("points must be (n, 3)");
      return dem::Mat3X(Eigen::Map<const dem::Mat3X>(p.data(), 3, p.shape(0)));
    };
    const auto near = dem::points_near(to_mat(a), to_mat(b), cut);
    py::array_t<bool> out(static_cast<py::ssize_t>(near.size()));
    std::copy(near.begin(), near.end(), out.mutable_data());
    return out;
  }, py::arg("a"), py::arg("b"), py::arg("cut"));
  py::class_<DemSystem>(m, "DemSystem")
      .def(py::init<const dem::ContactSettings&, const Vec3&, double, double>(),
           py::arg("contact"), py::arg("gravity"), py::arg("dt"), py::arg("skin"))
      .def_property_readonly("particles", py::overload_cast<>(&DemSystem::particles),
                             py::return_value_policy::reference_internal)
      .def("add_particles", &DemSystem::add_particles, py::arg("x"), py::arg("v"),
           py::arg("radius"), py::arg("density"), py::arg("ids") = std::vector<std::int64_t>{},
           py::arg("materials") = std::vector<std::int32_t>{})
      .def("add_plane", &DemSystem::add_plane, py::arg("point"), py::arg("normal"),
           py::arg("material") = -1)
      .def("add_mesh", &DemSystem::add_mesh, py::arg("mesh"), py::arg("material") = -1)
      .def("set_mesh_active", &DemSystem::set_mesh_active, py::arg("mesh"), py::arg("active"))
      .def_property_readonly("history_width", &DemSystem::history_width)
      .def("invalidate", &DemSystem::invalidate)
      .def("set_forces_current", &DemSystem::set_forces_current)
      .def("invalidate_list", &DemSystem::invalidate_list)
      .def("ensure_forces", &DemSystem::ensure_forces)
      .def("remove_particles", &DemSystem::remove_particles, py::arg("rows"))
      .def("set_clock", &DemSystem::set_clock, py::arg("time"), py::arg("steps"))
      .def_property("overlap_limit", &DemSystem::overlap_limit, &DemSystem::set_overlap_limit)
      .def_property_readonly("overlap_exceeded", &DemSystem::overlap_exceeded)
      .def("largest_overlap", [](DemSystem& s) {
             s.ensure_forces();
             return py::make_tuple(s.largest_overlap(), s.largest_overlap_row());
           })
      .def("step", &DemSystem::step, py::arg("n"), py::call_guard<py::gil_scoped_release>())
      .def("begin_step", &DemSystem::begin_step, py::call_guard<py::gil_scoped_release>())
      .def("finish_step", &DemSystem::finish_step, py::arg("rebuild"),
           py::call_guard<py::gil_scoped_release>())
      .def("pack", [](const DemSystem& s, const IntArray& rows, Eigen::Index cols) {
             return s.pack(to_rows(rows), cols);
           }, py::arg("rows"), py::arg("cols"))
      .def("set_ghost_motion", &DemSystem::set_ghost_motion, py::arg("motion"))
      .def("reorder", [](DemSystem& s, const IntArray& order) { s.reorder(to_rows(order)); },
           py::arg("order"))
      .def("set_handover_skin", &DemSystem::set_handover_skin, py::arg("skin"))
      .def_readonly_static("HANDOVER_STALE", &DemSystem::kHandoverStale)
      .def("redistribute", [](DemSystem& s, const py::array_t<bool, py::array::c_style | py::array::forcecast>& keep,
                              const Eigen::Ref<const DemSystem::Block>& arrivals,
                              const IntArray& arrival_ids,
                              const Eigen::Ref<const DemSystem::Block>& ghosts,
                              const IntArray& ghost_ids) {
             const auto ids = [](const IntArray& a) {
               return std::vector<std::int64_t>(a.data(), a.data() + a.size());
             };
             s.redistribute(std::vector<char>(keep.data(), keep.data() + keep.size()), arrivals,
                            ids(arrival_ids), ghosts, ids(ghost_ids));
           }, py::arg("keep"), py::arg("arrivals"), py::arg("arrival_ids"), py::arg("ghosts"),
           py::arg("ghost_ids"))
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
      .def("wall_loads", [](const DemSystem& s) -> Eigen::MatrixXd {
             return s.wall_loads().transpose();  // a copy, (walls, 3)
           })
      .def_property_readonly("friction_on", &DemSystem::friction_on)
      .def_property("rotation", &DemSystem::rotation_on, &DemSystem::set_rotation,
                    "particles spin (only with friction); off zeroes omega and torque")
      .def("contact_energy", &DemSystem::contact_energy)
      .def("enable_gas", [](DemSystem& s, int law, double rho, double eta,
                            bool pressure_gradient, bool hold) {
             if (law < 0 || law > 2) throw std::invalid_argument("unknown drag law");
             s.enable_gas(static_cast<dem::DragLaw>(law), dem::GasProperties{rho, eta},
                          {pressure_gradient, hold});
           }, py::arg("law"), py::arg("density"), py::arg("viscosity"),
           py::arg("pressure_gradient") = true, py::arg("hold") = false)
      .def_property_readonly("gas_pressure_gradient",
                             [](const DemSystem& s) { return s.gas_options().pressure_gradient; })
      .def_property_readonly("gas_forces_held",
                             [](const DemSystem& s) { return s.gas_options().hold; })
      .def_property_readonly("gas_on", &DemSystem::gas_on)
      .def("refresh_gas_forces", &DemSystem::refresh_gas_forces)
      .def("gas_view", [](py::object self, const std::string& what) -> py::array {
             auto& g = self.cast<DemSystem&>().gas();
             if (what == "velocity") return dem_bindings::view3(g.velocity, self);
             if (what == "pressure_gradient") return dem_bindings::view3(g.pressure_gradient, self);
             if (what == "force") return dem_bindings::view3(g.force, self);
             if (what == "fraction") return dem_bindings::view1(g.fraction, self);
             if (what == "scale") return dem_bindings::view1(g.scale, self);
             throw std::invalid_argument("unknown gas array " + what);
           })
      .def_static("fine_drag", [](int law, const Vec3& ur, double eps, double d, double rho,
                                  double eta) {
             return dem::fine_drag(static_cast<dem::DragLaw>(law), ur, eps, d, {rho, eta});
           })
      .def("pair_history", [](DemSystem& s) { return pairs_to_numpy(s.pair_history(), s.history_width()); })
      .def("set_pair_history", [](DemSystem& s, IntArray ids, RealArray values) {
             s.set_pair_history(pairs_from_numpy(ids, values, s.history_width()));
           }, py::arg("ids"), py::arg("values"))
      .def("wall_history", [](const DemSystem& s) { return walls_to_numpy(s.wall_history(), s.history_width()); })
      .def("set_wall_history", [](DemSystem& s, IntArray ids, IntArray keys, RealArray values,
                                  RealArray normal) {
             s.set_wall_history(walls_from_numpy(ids, keys, values, normal, s.history_width()));
           }, py::arg("ids"), py::arg("keys"), py::arg("values"), py::arg("normal"))
      .def("history_of", [](DemSystem& s, const IntArray& rows) {
             const auto r = to_rows(rows);
             const int w = s.history_width();
             return py::make_tuple(pairs_to_numpy(s.pair_history_of(r), w),
                                   walls_to_numpy(s.wall_history_of(r), w));
           }, py::arg("rows"))
      .def("add_history", [](DemSystem& s, IntArray pair_ids, RealArray pair_values,
                             IntArray wall_ids, IntArray wall_keys, RealArray wall_values,
                             RealArray wall_normal) {
             const int w = s.history_width();
             s.add_history(pairs_from_numpy(pair_ids, pair_values, w),
                           walls_from_numpy(wall_ids, wall_keys, wall_values, wall_normal, w));
           }, py::arg("pair_ids"), py::arg("pair_values"), py::arg("wall_ids"),
           py::arg("wall_keys"), py::arg("wall_values"), py::arg("wall_normal"));
  namespace col = dem::handover;
  py::dict columns;
  for (const auto& [name, value] : std::initializer_list<std::pair<const char*, Eigen::Index>>{
           {"x", col::x}, {"v", col::v}, {"omega", col::omega}, {"motion_cols", col::motion_cols},
           {"radius", col::radius}, {"density", col::density}, {"material", col::material},
           {"ghost_cols", col::ghost_cols}, {"force", col::force}, {"torque", col::torque},
           {"migrant_cols", col::migrant_cols}, {"gas_velocity", col::gas_velocity},
           {"pressure_gradient", col::pressure_gradient}, {"gas_force", col::gas_force},
           {"fraction", col::fraction}, {"scale", col::scale},
           {"gas_migrant_cols", col::gas_migrant_cols}})
    columns[name] = value;
  m.attr("BLOCK_COLUMNS") = columns;
}
