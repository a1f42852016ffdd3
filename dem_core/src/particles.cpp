#include "dem_core/particles.hpp"

#include <algorithm>
#include <cmath>

namespace dem {

Index Particles::add(const Eigen::Ref<const Mat3X>& pos, const Eigen::Ref<const Mat3X>& vel,
                     const Eigen::Ref<const Eigen::VectorXd>& rad,
                     const Eigen::Ref<const Eigen::VectorXd>& rho,
                     const std::vector<std::int64_t>* ids, bool ghosts,
                     const std::vector<std::int32_t>* materials) {
  if (!ghosts && n_owned != size())
    throw std::logic_error("particles: owned rows must be added before the ghosts");
  const Index first = size(), n = pos.cols(), total = first + n;
  for (Mat3X* a : {&x, &v, &omega, &force, &torque}) a->conservativeResize(3, total);
  for (Eigen::VectorXd* a : {&radius, &density, &mass, &inv_mass, &inv_inertia})
    a->conservativeResize(total);
  x.rightCols(n) = pos;
  v.rightCols(n) = vel;
  omega.rightCols(n).setZero();
  force.rightCols(n).setZero();
  torque.rightCols(n).setZero();
  radius.tail(n) = rad;
  density.tail(n) = rho;
  for (Index i = first; i < total; ++i) {
    const double r = radius[i];
    mass[i] = density[i] * (4.0 / 3.0) * M_PI * r * r * r;
    inv_mass[i] = 1.0 / mass[i];
    inv_inertia[i] = 1.0 / (0.4 * mass[i] * r * r);
    const std::int64_t given = ids ? (*ids)[static_cast<std::size_t>(i - first)] : next_id;
    id.push_back(given);
    material.push_back(materials ? (*materials)[static_cast<std::size_t>(i - first)] : 0);
    next_id = std::max(next_id, given + 1);
  }
  if (!ghosts) n_owned = total;
  return first;
}

void Particles::compact(const std::vector<char>& keep) {
  Index out = 0, owned = 0;
  for (Index i = 0; i < size(); ++i) {
    if (!keep[static_cast<std::size_t>(i)]) continue;
    for (Mat3X* a : {&x, &v, &omega, &force, &torque}) a->col(out) = a->col(i);
    for (Eigen::VectorXd* a : {&radius, &density, &mass, &inv_mass, &inv_inertia})
      (*a)[out] = (*a)[i];
    id[static_cast<std::size_t>(out)] = id[static_cast<std::size_t>(i)];
    material[static_cast<std::size_t>(out)] = material[static_cast<std::size_t>(i)];
    owned += i < n_owned;
    ++out;
  }
  for (Mat3X* a : {&x, &v, &omega, &force, &torque}) a->conservativeResize(3, out);
  for (Eigen::VectorXd* a : {&radius, &density, &mass, &inv_mass, &inv_inertia})
    a->conservativeResize(out);
  id.resize(static_cast<std::size_t>(out));
  material.resize(static_cast<std::size_t>(out));
  n_owned = owned;
}

void Particles::permute_owned(const std::vector<Index>& order) {
  for (Mat3X* a : {&x, &v, &omega, &force, &torque}) permute_leading(*a, order);
  for (Eigen::VectorXd* a : {&radius, &density, &mass, &inv_mass, &inv_inertia})
    permute_leading(*a, order);
  const std::vector<std::int64_t> old_id(id);
  const std::vector<std::int32_t> old_material(material);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto from = static_cast<std::size_t>(order[k]);
    id[k] = old_id[from];
    material[k] = old_material[from];
  }
}

}  // namespace dem
