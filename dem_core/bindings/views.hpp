#pragma once
// numpy views of Eigen storage: no copies; `owner` keeps the storage alive.
#include "dem_core/particles.hpp"

#include <pybind11/numpy.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace dem_bindings {

/// (N, 3) view of a 3 x N column-major matrix.
inline pybind11::array view3(dem::Mat3X& a, pybind11::handle owner) {
  return pybind11::array_t<double>({a.cols(), Eigen::Index(3)},
                                   {3 * sizeof(double), sizeof(double)}, a.data(), owner);
}

inline pybind11::array view1(Eigen::VectorXd& a, pybind11::handle owner) {
  return pybind11::array_t<double>({a.size()}, {sizeof(double)}, a.data(), owner);
}

using PointArray = pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>;

/// Points from an (n, 3) array; `what` names the argument in the error.
inline std::vector<dem::Vec3> to_points(const PointArray& a, const std::string& what) {
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw std::invalid_argument(what + " must have shape (n, 3)");
  std::vector<dem::Vec3> v(static_cast<std::size_t>(a.shape(0)));
  auto r = a.unchecked<2>();
  for (pybind11::ssize_t i = 0; i < a.shape(0); ++i) v[i] = dem::Vec3(r(i, 0), r(i, 1), r(i, 2));
  return v;
}

}  // namespace dem_bindings
