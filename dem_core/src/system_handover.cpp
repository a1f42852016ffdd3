// Parallel runs: the blocks ranks exchange (handover.hpp names their columns) and the
// redistribution of rows at a rebuild.
#include "dem_core/system.hpp"

#include <stdexcept>

namespace dem {

namespace col = handover;

DemSystem::Block DemSystem::pack(const std::vector<Index>& rows, Index cols) const {
  if (cols != col::motion_cols && cols != col::ghost_cols && cols != col::migrant_cols &&
      !(cols == col::gas_migrant_cols && gas_on_))
    throw std::invalid_argument("pack: unknown block width");
  Block b(static_cast<Index>(rows.size()), cols);
  for (Index k = 0; k < b.rows(); ++k) {
    const Index i = rows[static_cast<std::size_t>(k)];
    if (i < 0 || i >= p_.size()) throw std::out_of_range("pack: row out of range");
    b.block<1, 3>(k, col::x) = p_.x.col(i).transpose();
    b.block<1, 3>(k, col::v) = p_.v.col(i).transpose();
    b.block<1, 3>(k, col::omega) = p_.omega.col(i).transpose();
    if (cols == col::motion_cols) continue;
    b(k, col::radius) = p_.radius[i];
    b(k, col::density) = p_.density[i];
    b(k, col::material) = p_.material[static_cast<std::size_t>(i)];
    if (cols == col::ghost_cols) continue;
    b.block<1, 3>(k, col::force) = p_.force.col(i).transpose();
    b.block<1, 3>(k, col::torque) = p_.torque.col(i).transpose();
    if (cols == col::migrant_cols) continue;
    b.block<1, 3>(k, col::gas_velocity) = gas_.velocity.col(i).transpose();
    b.block<1, 3>(k, col::pressure_gradient) = gas_.pressure_gradient.col(i).transpose();
    b.block<1, 3>(k, col::gas_force) = gas_.force.col(i).transpose();
    b(k, col::fraction) = gas_.fraction[i];
    b(k, col::scale) = gas_.scale[i];
  }
  return b;
}

void DemSystem::set_ghost_motion(const Eigen::Ref<const Block>& motion) {
  const Index first = p_.n_owned;
  if (motion.rows() != p_.size() - first || motion.cols() != col::motion_cols)
    throw std::invalid_argument("set_ghost_motion: need one motion row per ghost");
  for (Index k = 0; k < motion.rows(); ++k) {
    p_.x.col(first + k) = motion.block<1, 3>(k, col::x).transpose();
    p_.v.col(first + k) = motion.block<1, 3>(k, col::v).transpose();
    p_.omega.col(first + k) = motion.block<1, 3>(k, col::omega).transpose();
  }
}

void DemSystem::compact_rows(const std::vector<char>& keep) {
  if (gas_on_) {
    Index out = 0;
    for (Index i = 0; i < p_.size(); ++i) {
      if (!keep[static_cast<std::size_t>(i)]) continue;
      for (Mat3X* a : {&gas_.velocity, &gas_.pressure_gradient, &gas_.force})
        a->col(out) = a->col(i);
      for (Eigen::VectorXd* a : {&gas_.fraction, &gas_.scale}) (*a)[out] = (*a)[i];
      ++out;
    }
    for (Mat3X* a : {&gas_.velocity, &gas_.pressure_gradient, &gas_.force})
      a->conservativeResize(3, out);
    for (Eigen::VectorXd* a : {&gas_.fraction, &gas_.scale}) a->conservativeResize(out);
  }
  p_.compact(keep);
}

void DemSystem::redistribute(const std::vector<char>& keep,
                             const Eigen::Ref<const Block>& arrivals,
                             const std::vector<std::int64_t>& arrival_ids,
                             const Eigen::Ref<const Block>& ghosts,
                             const std::vector<std::int64_t>& ghost_ids) {
  const Index migrant_cols = gas_on_ ? col::gas_migrant_cols : col::migrant_cols;
  if (static_cast<Index>(keep.size()) != p_.n_owned)
    throw std::invalid_argument("redistribute: keep needs one flag per owned row");
  if (arrivals.rows() != static_cast<Index>(arrival_ids.size()) ||
      (arrivals.rows() > 0 && arrivals.cols() != migrant_cols))
    throw std::invalid_argument("redistribute: arrivals need one migrant row per id");
  if (ghosts.rows() != static_cast<Index>(ghost_ids.size()) ||
      (ghosts.rows() > 0 && ghosts.cols() != col::ghost_cols))
    throw std::invalid_argument("redistribute: ghosts need one ghost row per id");
  std::vector<char> rows(keep);
  rows.resize(static_cast<std::size_t>(p_.size()), 0);  // every old ghost goes
  pair_history_to_pending();
  if (wall_slots_.enabled()) wall_slots_.keep_rows(rows, p_.n_owned);  // blocks move with their rows
  compact_rows(rows);
  const auto append = [&](const Eigen::Ref<const Block>& b, const std::vector<std::int64_t>& ids,
                          bool ghost) {
    if (b.rows() == 0) return;
    const Mat3X x = b.middleCols<3>(col::x).transpose(), v = b.middleCols<3>(col::v).transpose();
    std::vector<std::int32_t> materials(static_cast<std::size_t>(b.rows()));
    for (Index k = 0; k < b.rows(); ++k)
      materials[static_cast<std::size_t>(k)] = static_cast<std::int32_t>(b(k, col::material));
    p_.add(x, v, b.col(col::radius), b.col(col::density), &ids, ghost, &materials);
    p_.omega.rightCols(b.rows()) = b.middleCols<3>(col::omega).transpose();
    if (ghost) return;
    p_.force.rightCols(b.rows()) = b.middleCols<3>(col::force).transpose();
    p_.torque.rightCols(b.rows()) = b.middleCols<3>(col::torque).transpose();
    if (!gas_on_) return;
    size_gas_arrays();
    gas_.velocity.rightCols(b.rows()) = b.middleCols<3>(col::gas_velocity).transpose();
    gas_.pressure_gradient.rightCols(b.rows()) = b.middleCols<3>(col::pressure_gradient).transpose();
    gas_.force.rightCols(b.rows()) = b.middleCols<3>(col::gas_force).transpose();
    gas_.fraction.tail(b.rows()) = b.col(col::fraction);
    gas_.scale.tail(b.rows()) = b.col(col::scale);
  };
  append(arrivals, arrival_ids, false);
  append(ghosts, ghost_ids, true);
  x_at_handover_ = p_.x.leftCols(p_.n_owned);
  size_gas_arrays();
  size_wall_slots();
  history_.resize(width_, 0);
  nl_.release();
  list_valid_ = false;
}

void DemSystem::pair_history_to_pending() {
  if (!friction_on()) return;  // history leaves the row layout (by ids), back at the build
  std::vector<PairHistory> listed = pair_history();
  listed.insert(listed.end(), pending_history_.begin(), pending_history_.end());
  pending_history_ = std::move(listed);
}

void DemSystem::reorder(const std::vector<Index>& order) {
  const Index n = p_.n_owned;
  if (static_cast<Index>(order.size()) != n)
    throw std::invalid_argument("reorder: order needs one entry per owned row");
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  for (const Index r : order) {
    if (r < 0 || r >= n || seen[static_cast<std::size_t>(r)])
      throw std::invalid_argument("reorder: order must be a permutation of the owned rows");
    seen[static_cast<std::size_t>(r)] = 1;
  }
  pair_history_to_pending();
  if (wall_slots_.enabled()) wall_slots_.permute(order, n);
  p_.permute_owned(order);
  if (gas_on_) {
    for (Mat3X* a : {&gas_.velocity, &gas_.pressure_gradient, &gas_.force}) permute_leading(*a, order);
    for (Eigen::VectorXd* a : {&gas_.fraction, &gas_.scale}) permute_leading(*a, order);
  }
  if (x_at_handover_.cols() == n) permute_leading(x_at_handover_, order);
  worst_ = {};
  history_.resize(width_, 0);
  nl_.release();
  list_valid_ = false;
}

}  // namespace dem
