#include "dem_core/system.hpp"

#include "dem_core/contact_normal.hpp"
#include "dem_core/contact_tangential.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace dem {

DemSystem::DemSystem(const ContactParams& contact, const Vec3& gravity, double dt,
                     double skin)
    : contact_(contact), gravity_(gravity), nl_(skin), nl_prev_(skin) {
  contact_.validate();
  zeta_ = contact_.damping_ratio();
  set_skin(skin);
  set_dt(dt);
}

void DemSystem::set_skin(double skin) {
  if (!(skin >= 0.0 && std::isfinite(skin)))
    throw std::invalid_argument("skin must be >= 0 (m)");
  if (skin == nl_.skin()) return;  // keep restored forces and a valid list
  nl_.set_skin(skin);
  nl_prev_.set_skin(skin);
  invalidate();
}

void DemSystem::set_dt(double dt) {
  if (!(dt > 0.0 && std::isfinite(dt))) {
    std::ostringstream msg;
    msg << "dt = " << dt << " is invalid: it must be > 0 (s)";
    throw std::invalid_argument(msg.str());
  }
  dt_ = dt;
}

Index DemSystem::add_particles(const Eigen::Ref<const Mat3X>& x,
                               const Eigen::Ref<const Mat3X>& v,
                               const Eigen::Ref<const Eigen::VectorXd>& radius,
                               const Eigen::Ref<const Eigen::VectorXd>& density,
                               const std::vector<std::int64_t>& ids) {
  if (v.cols() != x.cols() || radius.size() != x.cols() || density.size() != x.cols() ||
      (!ids.empty() && static_cast<Index>(ids.size()) != x.cols()))
    throw std::invalid_argument("add_particles: x, v, radius, density, ids differ in length");
  for (Index i = 0; i < x.cols(); ++i) {
    if (!(radius[i] > 0.0 && std::isfinite(radius[i])))
      throw std::invalid_argument("add_particles: every radius must be > 0 (m)");
    if (!(density[i] > 0.0 && std::isfinite(density[i])))
      throw std::invalid_argument("add_particles: every density must be > 0 (kg/m^3)");
  }
  const Index first = p_.add(x, v, radius, density, ids.empty() ? nullptr : &ids);
  size_wall_slots();
  size_gas_arrays();
  invalidate();
  return first;
}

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

void DemSystem::size_wall_slots() {
  if (!friction_on() || (planes_.empty() && meshes_.empty())) return;
  const Index old = static_cast<Index>(wall_key_.size()), total = p_.size() * kWallSlots;
  wall_key_.resize(static_cast<std::size_t>(total), -1);
  wall_shear_.conservativeResize(3, total);
  wall_normal_.conservativeResize(3, total);
  wall_shear_.rightCols(total - old).setZero();
}

void DemSystem::add_plane(const Vec3& point, const Vec3& normal) {
  if (!(normal.norm() > 0.0)) throw std::invalid_argument("plane wall: normal must be non-zero");
  planes_.push_back({point, normal.normalized()});
  size_wall_slots();
  invalidate();
}

void DemSystem::add_mesh(TriangleMesh mesh) {
  meshes_.push_back(std::move(mesh));
  size_wall_slots();
  invalidate();
}

void DemSystem::refresh_list() {
  std::swap(nl_, nl_prev_);
  nl_.build(p_);
  nl_.set_damping(p_, 2.0 * zeta_ * std::sqrt(contact_.kn));
  if (friction_on()) {
    std::swap(shear_, shear_prev_);
    nl_.carry_over(nl_prev_, shear_prev_, shear_);
    shear_prev_.resize(3, 0);
    if (!pending_springs_.empty()) place_pending_springs();
  }
  // The old list was only needed for the carry-over; holding it would double the
  // largest per-pair arrays.
  nl_prev_.release();
  // Walls get a Verlet list too: only rows within r + skin of a wall can touch one
  // before the next build.
  wall_near_.clear();
  const double skin = nl_.skin();
  for (Index i = 0; i < p_.n_owned; ++i) {
    const Vec3 xi = p_.x.col(i);
    const double reach = p_.radius[i] + skin;
    bool near = false;
    for (const auto& w : planes_) near = near || w.normal.dot(xi - w.point) < reach;
    for (const auto& m : meshes_) near = near || m.near(xi);
    if (near) wall_near_.push_back(i);
  }
  ++builds_;
  list_valid_ = true;
}

namespace {
std::unordered_map<std::int64_t, Index> rows_by_id(const Particles& p) {
  std::unordered_map<std::int64_t, Index> rows;
  rows.reserve(static_cast<std::size_t>(p.size()));
  for (Index i = 0; i < p.size(); ++i) rows.emplace(p.id[i], i);
  return rows;
}

void require_id(const std::unordered_map<std::int64_t, Index>& rows, std::int64_t id) {
  if (rows.find(id) == rows.end()) {
    std::ostringstream msg;
    msg << "contact history names particle id " << id << ", which is not in the system";
    throw std::invalid_argument(msg.str());
  }
}
}  // namespace

void DemSystem::set_pair_springs(std::vector<PairSpring> springs) {
  if (springs.empty()) return;
  if (!friction_on())
    throw std::invalid_argument("pair springs given, but this system has no friction");
  const auto rows = rows_by_id(p_);
  for (const PairSpring& s : springs) {
    require_id(rows, s.id_a);
    require_id(rows, s.id_b);
  }
  pending_springs_ = std::move(springs);
  list_valid_ = false;  // placed at the build; forces stay as they are
}

void DemSystem::place_pending_springs() {
  // rows by id in a direct table (ids are dense: drawn in sequence), then each spring
  // into its pair's column by a binary search of the sorted list row
  std::int64_t lo = 0, hi = -1;
  if (p_.size() > 0) {
    lo = *std::min_element(p_.id.begin(), p_.id.end());
    hi = *std::max_element(p_.id.begin(), p_.id.end());
  }
  std::vector<Index> row_of(static_cast<std::size_t>(hi - lo + 1), -1);
  for (Index i = 0; i < p_.size(); ++i) row_of[static_cast<std::size_t>(p_.id[i] - lo)] = i;
  const auto row = [&](std::int64_t id) {
    return id < lo || id > hi ? Index(-1) : row_of[static_cast<std::size_t>(id - lo)];
  };
  for (const PairSpring& s : pending_springs_) {
    const Index ra = row(s.id_a), rb = row(s.id_b);
    if (ra < 0 || rb < 0) continue;  // a particle not here: the pair is another rank's
    const Index i = std::min(ra, rb), j = std::max(ra, rb);
    if (i >= p_.n_owned) continue;
    const Index k = nl_.find(i, j);
    if (k >= 0) shear_.col(k) = i == ra ? s.shear : Vec3(-s.shear);
  }
  pending_springs_.clear();
}

std::vector<PairSpring> DemSystem::pair_springs() {
  // springs not yet placed, or particles added since the build: list them first
  if (!pending_springs_.empty() || !nl_.built_for(p_.size())) refresh_list();
  std::vector<PairSpring> out;
  if (!friction_on() || shear_.cols() != nl_.n_pairs()) return out;
  for (Index i = 0; i < p_.n_owned; ++i)
    for (Index k = nl_.row_begin(i); k < nl_.row_end(i); ++k)
      if (shear_.col(k).squaredNorm() > 0.0)
        out.push_back({p_.id[i], p_.id[nl_.partner(k)], shear_.col(k)});
  return out;
}

std::vector<WallSpring> DemSystem::wall_springs() const {
  std::vector<WallSpring> out;
  for (std::size_t s = 0; s < wall_key_.size(); ++s)
    if (wall_key_[s] != -1) {
      const Index slot = static_cast<Index>(s);
      out.push_back({p_.id[slot / kWallSlots], wall_key_[s], wall_shear_.col(slot),
                     wall_normal_.col(slot)});
    }
  return out;
}

void DemSystem::set_wall_springs(const std::vector<WallSpring>& springs) {
  if (springs.empty()) return;
  if (wall_key_.empty())
    throw std::invalid_argument("wall springs given, but this system has no walls or no friction");
  const auto rows = rows_by_id(p_);
  std::fill(wall_key_.begin(), wall_key_.end(), -1);
  for (const WallSpring& w : springs) {
    require_id(rows, w.id);
    const Index base = rows.at(w.id) * kWallSlots;
    Index q = 0;
    while (q < kWallSlots && wall_key_[static_cast<std::size_t>(base + q)] != -1) ++q;
    if (q == kWallSlots) continue;  // as in the force loop: contacts beyond the slots keep none
    wall_key_[static_cast<std::size_t>(base + q)] = w.key;
    wall_shear_.col(base + q) = w.shear;
    wall_normal_.col(base + q) = w.normal;
  }
}

void DemSystem::set_forces_current() {
  if (p_.force.cols() != p_.size() || p_.torque.cols() != p_.size())
    throw std::invalid_argument("forces and torques must have one column per particle");
  forces_valid_ = true;
}

void DemSystem::prepare(bool with_forces) {
  if (p_.size() > 0) {
    double rmax = 0.0;
    for (Index i = 0; i < p_.size(); ++i) rmax = std::max(rmax, p_.radius[i]);
    for (auto& m : meshes_) m.prepare(rmax + nl_.skin());
  }
  if (!list_valid_ || nl_.stale(p_.x, p_.size())) refresh_list();
  // Forces at the current state; history is not advanced: no time has passed.
  if (with_forces) compute_forces(false);
  forces_valid_ = true;
}

void DemSystem::step(Index n) {
  if (!forces_valid_ || !list_valid_) prepare(!forces_valid_);
  overlap_exceeded_ = false;
  for (Index s = 0; s < n && !overlap_exceeded_; ++s) finish_step(begin_step() != 0);
}

int DemSystem::begin_step() {
  kick(0.5 * dt_);
  return drift(dt_);
}

void DemSystem::set_handover_skin(double skin) {
  if (!(skin >= 0.0 && std::isfinite(skin)))
    throw std::invalid_argument("hand-over skin must be >= 0 (m)");
  handover_limit2_ = 0.25 * skin * skin;
}

bool DemSystem::finish_step(bool rebuild) {
  if (rebuild || !list_valid_) refresh_list();
  compute_forces(true);
  kick(0.5 * dt_);
  time_ += dt_;
  ++steps_;
  overlap_exceeded_ = overlap_limit_ > 0.0 && worst_overlap_ > overlap_limit_;
  return overlap_exceeded_;
}

DemSystem::Block DemSystem::pack(const std::vector<Index>& rows, Index cols) const {
  if (cols != kMotionCols && cols != kGhostCols && cols != kMigrantCols &&
      !(cols == kGasMigrantCols && gas_on_))
    throw std::invalid_argument("pack: unknown block width");
  Block b(static_cast<Index>(rows.size()), cols);
  for (Index k = 0; k < b.rows(); ++k) {
    const Index i = rows[static_cast<std::size_t>(k)];
    if (i < 0 || i >= p_.size()) throw std::out_of_range("pack: row out of range");
    b.block<1, 3>(k, 0) = p_.x.col(i).transpose();
    b.block<1, 3>(k, 3) = p_.v.col(i).transpose();
    b.block<1, 3>(k, 6) = p_.omega.col(i).transpose();
    if (cols == kMotionCols) continue;
    b(k, 9) = p_.radius[i];
    b(k, 10) = p_.density[i];
    if (cols == kGhostCols) continue;
    b.block<1, 3>(k, 11) = p_.force.col(i).transpose();
    b.block<1, 3>(k, 14) = p_.torque.col(i).transpose();
    if (cols == kMigrantCols) continue;
    b.block<1, 3>(k, 17) = gas_.velocity.col(i).transpose();
    b.block<1, 3>(k, 20) = gas_.pressure_gradient.col(i).transpose();
    b.block<1, 3>(k, 23) = gas_.force.col(i).transpose();
    b(k, 26) = gas_.fraction[i];
    b(k, 27) = gas_.scale[i];
  }
  return b;
}

void DemSystem::set_ghost_motion(const Eigen::Ref<const Block>& motion) {
  const Index first = p_.n_owned;
  if (motion.rows() != p_.size() - first || motion.cols() != kMotionCols)
    throw std::invalid_argument("set_ghost_motion: need one row of 9 per ghost");
  for (Index k = 0; k < motion.rows(); ++k) {
    p_.x.col(first + k) = motion.block<1, 3>(k, 0).transpose();
    p_.v.col(first + k) = motion.block<1, 3>(k, 3).transpose();
    p_.omega.col(first + k) = motion.block<1, 3>(k, 6).transpose();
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
  const Index migrant_cols = gas_on_ ? kGasMigrantCols : kMigrantCols;
  if (static_cast<Index>(keep.size()) != p_.n_owned)
    throw std::invalid_argument("redistribute: keep needs one flag per owned row");
  if (arrivals.rows() != static_cast<Index>(arrival_ids.size()) ||
      (arrivals.rows() > 0 && arrivals.cols() != migrant_cols))
    throw std::invalid_argument("redistribute: arrivals need one migrant row per id");
  if (ghosts.rows() != static_cast<Index>(ghost_ids.size()) ||
      (ghosts.rows() > 0 && ghosts.cols() != kGhostCols))
    throw std::invalid_argument("redistribute: ghosts need one ghost row per id");
  std::vector<char> rows(keep);
  rows.resize(static_cast<std::size_t>(p_.size()), 0);  // every old ghost goes
  if (friction_on()) {  // springs leave the row layout (by ids) and come back at the build
    std::vector<PairSpring> listed = pair_springs();
    listed.insert(listed.end(), pending_springs_.begin(), pending_springs_.end());
    pending_springs_ = std::move(listed);
  }
  if (!wall_key_.empty()) {  // wall slots move with their rows
    Index out = 0;
    for (Index i = 0; i < p_.n_owned; ++i) {
      if (!rows[static_cast<std::size_t>(i)]) continue;
      for (Index q = 0; q < kWallSlots; ++q) {
        const Index from = i * kWallSlots + q, to = out * kWallSlots + q;
        wall_key_[static_cast<std::size_t>(to)] = wall_key_[static_cast<std::size_t>(from)];
        wall_shear_.col(to) = wall_shear_.col(from);
        wall_normal_.col(to) = wall_normal_.col(from);
      }
      ++out;
    }
    wall_key_.resize(static_cast<std::size_t>(out * kWallSlots));
    wall_shear_.conservativeResize(3, out * kWallSlots);
    wall_normal_.conservativeResize(3, out * kWallSlots);
  }
  compact_rows(rows);
  const auto append = [&](const Eigen::Ref<const Block>& b, const std::vector<std::int64_t>& ids,
                          bool ghost) {
    if (b.rows() == 0) return;
    const Mat3X x = b.middleCols<3>(0).transpose(), v = b.middleCols<3>(3).transpose();
    p_.add(x, v, b.col(9), b.col(10), &ids, ghost);
    p_.omega.rightCols(b.rows()) = b.middleCols<3>(6).transpose();
    if (ghost) return;
    p_.force.rightCols(b.rows()) = b.middleCols<3>(11).transpose();
    p_.torque.rightCols(b.rows()) = b.middleCols<3>(14).transpose();
    if (!gas_on_) return;
    size_gas_arrays();
    gas_.velocity.rightCols(b.rows()) = b.middleCols<3>(17).transpose();
    gas_.pressure_gradient.rightCols(b.rows()) = b.middleCols<3>(20).transpose();
    gas_.force.rightCols(b.rows()) = b.middleCols<3>(23).transpose();
    gas_.fraction.tail(b.rows()) = b.col(26);
    gas_.scale.tail(b.rows()) = b.col(27);
  };
  append(arrivals, arrival_ids, false);
  append(ghosts, ghost_ids, true);
  x_at_handover_ = p_.x.leftCols(p_.n_owned);
  size_gas_arrays();
  size_wall_slots();
  shear_.resize(3, 0);
  nl_.release();
  list_valid_ = false;
}

std::vector<PairSpring> DemSystem::pair_springs_of(const std::vector<Index>& rows) {
  if (!pending_springs_.empty() || !nl_.built_for(p_.size())) refresh_list();
  std::vector<char> mark(static_cast<std::size_t>(p_.size()), 0);
  for (const Index r : rows) mark.at(static_cast<std::size_t>(r)) = 1;
  std::vector<PairSpring> out;
  if (!friction_on() || shear_.cols() != nl_.n_pairs()) return out;
  for (Index i = 0; i < p_.n_owned; ++i)
    for (Index k = nl_.row_begin(i); k < nl_.row_end(i); ++k) {
      const Index j = nl_.partner(k);
      if ((mark[static_cast<std::size_t>(i)] || mark[static_cast<std::size_t>(j)]) &&
          shear_.col(k).squaredNorm() > 0.0)
        out.push_back({p_.id[i], p_.id[j], shear_.col(k)});
    }
  return out;
}

std::vector<WallSpring> DemSystem::wall_springs_of(const std::vector<Index>& rows) const {
  std::vector<WallSpring> out;
  if (wall_key_.empty()) return out;
  for (const Index r : rows)
    for (Index q = 0; q < kWallSlots; ++q) {
      const Index slot = r * kWallSlots + q;
      if (wall_key_.at(static_cast<std::size_t>(slot)) != -1)
        out.push_back({p_.id[r], wall_key_[static_cast<std::size_t>(slot)], wall_shear_.col(slot),
                       wall_normal_.col(slot)});
    }
  return out;
}

void DemSystem::add_springs(const std::vector<PairSpring>& pairs,
                            const std::vector<WallSpring>& walls) {
  if (!friction_on()) return;  // no history is kept without friction
  pending_springs_.insert(pending_springs_.end(), pairs.begin(), pairs.end());
  if (!pairs.empty()) list_valid_ = false;
  if (walls.empty() || wall_key_.empty()) return;
  const auto rows = rows_by_id(p_);
  for (const WallSpring& w : walls) {
    const auto it = rows.find(w.id);
    if (it == rows.end() || it->second >= p_.n_owned) continue;
    const Index base = it->second * kWallSlots;
    Index q = 0;
    while (q < kWallSlots && wall_key_[static_cast<std::size_t>(base + q)] != -1) ++q;
    if (q == kWallSlots) continue;
    wall_key_[static_cast<std::size_t>(base + q)] = w.key;
    wall_shear_.col(base + q) = w.shear;
    wall_normal_.col(base + q) = w.normal;
  }
}

void DemSystem::set_overlap_limit(double limit) {
  if (!(limit >= 0.0 && std::isfinite(limit)))
    throw std::invalid_argument("overlap limit must be >= 0 (fraction of a diameter; 0: off)");
  overlap_limit_ = limit;
}

void DemSystem::set_clock(double time, std::int64_t steps) {
  if (!std::isfinite(time) || steps < 0)
    throw std::invalid_argument("clock: time must be finite and steps >= 0");
  time_ = time;
  steps_ = steps;
}

Index DemSystem::remove_particles(std::vector<Index> rows) {
  std::sort(rows.begin(), rows.end());
  rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
  if (rows.empty()) return 0;
  if (rows.front() < 0 || rows.back() >= p_.n_owned)
    throw std::invalid_argument("remove_particles: rows must be owned rows [0, n_owned)");
  // springs leave the row layout first (keyed by ids), then come back without the
  // removed particles' contacts
  std::vector<PairSpring> pairs;
  std::vector<WallSpring> walls;
  if (friction_on()) {
    pairs = pair_springs();
    walls = wall_springs();
  }
  std::vector<char> keep(static_cast<std::size_t>(p_.size()), 1);
  std::vector<std::int64_t> gone;
  for (const Index r : rows) {
    keep[static_cast<std::size_t>(r)] = 0;
    gone.push_back(p_.id[r]);
  }
  std::sort(gone.begin(), gone.end());
  const auto removed = [&](std::int64_t id) {
    return std::binary_search(gone.begin(), gone.end(), id);
  };
  compact_rows(keep);
  if (!wall_key_.empty()) {
    const Index slots = p_.size() * kWallSlots;
    wall_key_.assign(static_cast<std::size_t>(slots), -1);
    wall_shear_.setZero(3, slots);
    wall_normal_.setZero(3, slots);
  }
  pairs.erase(std::remove_if(pairs.begin(), pairs.end(), [&](const PairSpring& s) {
                return removed(s.id_a) || removed(s.id_b);
              }), pairs.end());
  walls.erase(std::remove_if(walls.begin(), walls.end(),
                             [&](const WallSpring& w) { return removed(w.id); }),
              walls.end());
  shear_.resize(3, 0);
  nl_.release();
  set_pair_springs(std::move(pairs));
  set_wall_springs(walls);
  invalidate();
  return static_cast<Index>(rows.size());
}

void DemSystem::kick(double h) {
  const Index n = p_.n_owned;
  for (Index i = 0; i < n; ++i) p_.v.col(i) += (h * p_.inv_mass[i]) * p_.force.col(i);
  if (rotation_on())
    for (Index i = 0; i < n; ++i)
      p_.omega.col(i) += (h * p_.inv_inertia[i]) * p_.torque.col(i);
}

int DemSystem::drift(double h) {
  const Index n = p_.n_owned;
  const Mat3X& x0 = nl_.positions_at_build();
  const double limit2 = 0.25 * nl_.skin() * nl_.skin();
  bool stale = !nl_.built_for(p_.size());
  for (Index i = 0; i < n; ++i) {
    p_.x.col(i) += h * p_.v.col(i);
    stale = stale || (p_.x.col(i) - x0.col(i)).squaredNorm() > limit2;
  }
  if (handover_limit2_ > 0.0 && stale) {  // only a list that went stale can need it
    if (x_at_handover_.cols() != n) return kHandoverStale;
    for (Index i = 0; i < n; ++i)
      if ((p_.x.col(i) - x_at_handover_.col(i)).squaredNorm() > handover_limit2_)
        return kHandoverStale;
  }
  return stale ? kListStale : 0;
}

void DemSystem::compute_forces(bool advance_history) {
  const Index n = p_.size();
  if (gravity_.squaredNorm() > 0.0) {
    for (Index i = 0; i < n; ++i) p_.force.col(i) = p_.mass[i] * gravity_;
  } else {
    p_.force.setZero();
  }
  n_contacts_ = 0;
  worst_overlap_ = 0.0;
  worst_row_ = -1;
  const double hist_dt = advance_history ? dt_ : 0.0;
  if (rotation_on()) {
    p_.torque.setZero();
    contact_forces<true, true>(hist_dt);
  } else if (friction_on()) {
    contact_forces<true, false>(hist_dt);
  } else {
    contact_forces<false, false>(hist_dt);
  }
  if (gas_on_) gas_forces();
}

template <bool Friction, bool Rotation>
void DemSystem::contact_forces(double hist_dt) {
  // pair overlaps tracked only when watched
  overlap_limit_ > 0.0 ? pair_forces<Friction, Rotation, true>(hist_dt)
                       : pair_forces<Friction, Rotation, false>(hist_dt);
  if (!planes_.empty() || !meshes_.empty()) wall_forces<Friction, Rotation>(hist_dt);
}

void DemSystem::set_rotation(bool on) {
  rotation_ = on;
  if (!on) {
    p_.omega.setZero();
    p_.torque.setZero();
  }
}

template <bool Friction, bool Rotation, bool Monitor>
void DemSystem::pair_forces(double hist_dt) {
  const double kn = contact_.kn, kt = contact_.kt, mu = contact_.friction;
  const double ct_ratio = contact_.tangential_damping_ratio;
  const Index n = p_.n_owned;
  double* f = p_.force.data();
  double* t = p_.torque.data();
  const double* x = p_.x.data();
  const double* v = p_.v.data();
  const double* w = p_.omega.data();
  Index touching = 0;
  for (Index i = 0; i < n; ++i) {
    const Vec3 xi(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
    const double ri = p_.radius[i];
    Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
    for (Index k = nl_.row_begin(i), end = nl_.row_end(i); k < end; ++k) {
      const Index j = nl_.partner(k);
      const Vec3 d = xi - Vec3(x[3 * j], x[3 * j + 1], x[3 * j + 2]);
      const double rsum = ri + p_.radius[j];
      const double r2 = d.squaredNorm();
      if (r2 >= rsum * rsum) {
        if constexpr (Friction) shear_.col(k).setZero();  // contact over: spring reset
        continue;
      }
      const double r = std::sqrt(r2);
      const Vec3 nrm = d * (1.0 / r);  // from j to i
      const Vec3 vij = Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]) -
                       Vec3(v[3 * j], v[3 * j + 1], v[3 * j + 2]);
      const double vn = vij.dot(nrm);
      const double cn = nl_.damping(k);
      const double fn = normal_force(rsum - r, vn, kn, cn);
      touching += fn > 0.0;
      if constexpr (Monitor) note_overlap(rsum - r, 2.0 * std::min(ri, p_.radius[j]), i);
      Vec3 fij = fn * nrm;
      if constexpr (Friction) {
        const double rj = p_.radius[j];
        // contact-point velocity of i relative to j, tangential part
        Vec3 vc = vij;
        if constexpr (Rotation)
          vc -= (ri * Vec3(w[3 * i], w[3 * i + 1], w[3 * i + 2]) +
                 rj * Vec3(w[3 * j], w[3 * j + 1], w[3 * j + 2])).cross(nrm);
        const Vec3 vt = vc - vc.dot(nrm) * nrm;
        Vec3 s = shear_.col(k);
        const Vec3 ft = tangential_force(s, nrm, vt, hist_dt, kt, ct_ratio * cn, mu, fn);
        shear_.col(k) = s;
        fij += ft;
        if constexpr (Rotation) {
          const Vec3 arm = nrm.cross(ft);  // torque = (-r n) x ft on both bodies
          ti -= ri * arm;
          t[3 * j] -= rj * arm[0];
          t[3 * j + 1] -= rj * arm[1];
          t[3 * j + 2] -= rj * arm[2];
        }
      }
      fi += fij;
      f[3 * j] -= fij[0];
      f[3 * j + 1] -= fij[1];
      f[3 * j + 2] -= fij[2];
    }
    f[3 * i] += fi[0];
    f[3 * i + 1] += fi[1];
    f[3 * i + 2] += fi[2];
    if constexpr (Rotation) {
      t[3 * i] += ti[0];
      t[3 * i + 1] += ti[1];
      t[3 * i + 2] += ti[2];
    }
  }
  n_contacts_ += touching;
}

template <bool Friction, bool Rotation>
void DemSystem::wall_forces(double hist_dt) {
  const double kn = contact_.kn, kt = contact_.kt, mu = contact_.friction;
  const double ct_ratio = contact_.tangential_damping_ratio;
  const double two_zeta_sqrt_kn = 2.0 * zeta_ * std::sqrt(kn);
  wall_load_.setZero(3, static_cast<Index>(planes_.size() + meshes_.size()));
  for (const Index i : wall_near_) {
    const Vec3 xi = p_.x.col(i);
    const double ri = p_.radius[i];
    scratch_.clear();
    for (std::size_t w = 0; w < planes_.size(); ++w) {
      const double dist = planes_[w].normal.dot(xi - planes_[w].point);
      if (dist < ri) scratch_.push_back({planes_[w].normal, ri - dist,
                                         static_cast<std::int64_t>(w) << 32});
    }
    for (std::size_t m = 0; m < meshes_.size(); ++m)
      meshes_[m].contacts(xi, ri, static_cast<std::int64_t>(planes_.size() + m) << 32,
                          scratch_);
    std::int64_t* keys = Friction ? &wall_key_[static_cast<std::size_t>(i * kWallSlots)] : nullptr;
    if (scratch_.empty()) {
      if constexpr (Friction)
        if (keys[0] != -1) std::fill(keys, keys + kWallSlots, -1);
      continue;
    }
    const double cn = two_zeta_sqrt_kn * std::sqrt(p_.mass[i]);
    Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
    const Vec3 vi = p_.v.col(i);
    // springs of this step's contacts, matched to last step's slots by key; a contact
    // that moved onto a neighbouring triangle of the same mesh keeps its spring
    Vec3 new_shear[kWallSlots], new_normal[kWallSlots];
    std::int64_t new_key[kWallSlots];
    int used = 0;
    for (const WallContact& c : scratch_) {
      const double vn = vi.dot(c.normal);
      const double fn = normal_force(c.overlap, vn, kn, cn);
      n_contacts_ += fn > 0.0;
      note_overlap(c.overlap, 2.0 * ri, i);
      Vec3 fw = fn * c.normal;
      if constexpr (Friction) {
        Vec3 vc = vi;
        if constexpr (Rotation) vc -= (ri * p_.omega.col(i)).cross(c.normal);
        const Vec3 vt = vc - vc.dot(c.normal) * c.normal;
        Vec3 s = Vec3::Zero();
        const Index base = i * kWallSlots;
        int match = -1;
        for (int q = 0; q < kWallSlots && match < 0; ++q)
          if (keys[q] == c.key) match = q;
        for (int q = 0; q < kWallSlots && match < 0; ++q)
          if (keys[q] != -1 && (keys[q] >> 32) == (c.key >> 32) &&
              wall_normal_.col(base + q).dot(c.normal) > 0.9)
            match = q;
        if (match >= 0) s = wall_shear_.col(base + match);
        const Vec3 ft = tangential_force(s, c.normal, vt, hist_dt, kt, ct_ratio * cn, mu, fn);
        fw += ft;
        if constexpr (Rotation) ti -= ri * c.normal.cross(ft);
        if (used < kWallSlots) {
          new_shear[used] = s;
          new_key[used] = c.key;
          new_normal[used] = c.normal;
          ++used;
        }
      }
      fi += fw;
      wall_load_.col(c.key >> 32) -= fw;
    }
    p_.force.col(i) += fi;
    if constexpr (Rotation) p_.torque.col(i) += ti;
    if constexpr (Friction) {
      const Index base = i * kWallSlots;
      for (int q = 0; q < kWallSlots; ++q) {
        keys[q] = q < used ? new_key[q] : -1;
        if (q < used) {
          wall_shear_.col(base + q) = new_shear[q];
          wall_normal_.col(base + q) = new_normal[q];
        }
      }
    }
  }
}

std::size_t DemSystem::memory_bytes() const {
  const std::size_t n = static_cast<std::size_t>(p_.size());
  const std::size_t doubles = n * (5 * 3 + 5) + static_cast<std::size_t>(
      gas_.velocity.size() + gas_.pressure_gradient.size() + gas_.force.size() +
      gas_.fraction.size() + gas_.scale.size()) + static_cast<std::size_t>(
      shear_.size() + shear_prev_.size() + wall_shear_.size() + wall_normal_.size());
  return sizeof(double) * doubles + sizeof(std::int64_t) * (p_.id.capacity() + wall_key_.capacity()) +
         sizeof(Index) * wall_near_.capacity() + nl_.memory_bytes() + nl_prev_.memory_bytes();
}

double DemSystem::contact_energy() const {
  double e = 0.0;
  const bool fr = friction_on() && shear_.cols() == nl_.n_pairs();
  for (Index i = 0; i < p_.n_owned && nl_.built_for(p_.size()); ++i)
    for (Index k = nl_.row_begin(i); k < nl_.row_end(i); ++k) {
      const Index j = nl_.partner(k);
      const double gap = (p_.x.col(i) - p_.x.col(j)).norm() - p_.radius[i] - p_.radius[j];
      const double share = j < p_.n_owned ? 0.5 : 0.25;  // a ghost's owner counts half
      if (gap < 0.0) e += share * contact_.kn * gap * gap;
      if (fr) e += share * contact_.kt * shear_.col(k).squaredNorm();
    }
  for (Index i = 0; i < p_.n_owned; ++i)
    for (const auto& w : planes_) {
      const double gap = w.normal.dot(p_.x.col(i) - w.point) - p_.radius[i];
      if (gap < 0.0) e += 0.5 * contact_.kn * gap * gap;
    }
  std::vector<WallContact> found;
  for (std::size_t m = 0; m < meshes_.size(); ++m)
    for (Index i = 0; i < p_.n_owned; ++i) {
      found.clear();
      meshes_[m].contacts(p_.x.col(i), p_.radius[i], 0, found);
      for (const WallContact& c : found) e += 0.5 * contact_.kn * c.overlap * c.overlap;
    }
  for (std::size_t s = 0; s < wall_key_.size(); ++s)
    if (wall_key_[s] != -1)
      e += 0.5 * contact_.kt * wall_shear_.col(static_cast<Index>(s)).squaredNorm();
  return e;
}

}  // namespace dem
