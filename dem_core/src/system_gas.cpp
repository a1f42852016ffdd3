// Gas forces of coupled runs: drag and pressure-gradient force at each particle.
#include "dem_core/system.hpp"

#include <stdexcept>

namespace dem {

void DemSystem::enable_gas(DragLaw law, const GasProperties& gas, GasForceOptions options) {
  if (!(gas.density > 0.0) || !(gas.viscosity > 0.0))
    throw std::invalid_argument("gas density and viscosity must be > 0");
  gas_on_ = true;
  drag_law_ = law;
  gas_props_ = gas;
  gas_options_ = options;
  size_gas_arrays();
  invalidate();
}

void DemSystem::size_gas_arrays() {
  if (!gas_on_) return;
  const Index old = gas_.fraction.size(), n = p_.size();
  for (Mat3X* a : {&gas_.velocity, &gas_.pressure_gradient, &gas_.force}) {
    a->conservativeResize(3, n);
    a->rightCols(n - old).setZero();
  }
  gas_.fraction.conservativeResize(n);
  gas_.fraction.tail(n - old).setOnes();
  gas_.scale.conservativeResize(n);
  gas_.scale.tail(n - old).setOnes();
}

void DemSystem::evaluate_gas_forces() {
  const bool grad_p = gas_options_.pressure_gradient;
  for (Index i = 0; i < p_.n_owned; ++i) {
    const double r = p_.radius[i];
    const Vec3 ur = gas_.velocity.col(i) - p_.v.col(i);
    Vec3 f = grain_drag(drag_law_, ur, gas_.fraction[i], 2.0 * r, gas_.scale[i], gas_props_);
    if (grad_p) f -= (4.0 / 3.0 * M_PI * r * r * r) * gas_.pressure_gradient.col(i);
    gas_.force.col(i) = f;
  }
}

void DemSystem::gas_forces() {
  if (!gas_options_.hold) evaluate_gas_forces();
  p_.force.leftCols(p_.n_owned) += gas_.force.leftCols(p_.n_owned);
}

void DemSystem::refresh_gas_forces() {
  if (!gas_on_) throw std::logic_error("gas forces are off; enable them first");
  if (!forces_valid_ || !list_valid_) {
    const bool all = !forces_valid_;
    if (all && gas_options_.hold) evaluate_gas_forces();  // what the forces will hold
    prepare(all);  // with forces: everything, the gas forces included
    if (all) return;
  }
  p_.force.leftCols(p_.n_owned) -= gas_.force.leftCols(p_.n_owned);
  evaluate_gas_forces();
  p_.force.leftCols(p_.n_owned) += gas_.force.leftCols(p_.n_owned);
}

}  // namespace dem
