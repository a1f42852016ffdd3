#pragma once
// numpy views of Eigen storage: no copies; `owner` keeps the storage alive.
#include "dem_core/particles.hpp"

#include <pybind11/numpy.h>

namespace dem_bindings {

/// (N, 3) view of a 3 x N column-major matrix.
inline pybind11::array view3(dem::Mat3X& a, pybind11::handle owner) {
  return pybind11::array_t<double>({a.cols(), Eigen::Index(3)},
                                   {3 * sizeof(double), sizeof(double)}, a.data(), owner);
}

inline pybind11::array view1(Eigen::VectorXd& a, pybind11::handle owner) {
  return pybind11::array_t<double>({a.size()}, {sizeof(double)}, a.data(), owner);
}

}  // namespace dem_bindings
