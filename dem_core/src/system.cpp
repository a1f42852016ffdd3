// The DEM system's orchestration: building the scene, the time loop (velocity Verlet),
// neighbour-list rebuilds, removals. Forces, history, hand-over, gas forces and
// diagnostics live in the system_*.cpp files of the same name.
#include "dem_core/contact/laws.hpp"
#include "dem_core/system.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dem {

DemSystem::DemSystem(const ContactSettings& contact, const Vec3& gravity, double dt, double skin)
    : contact_(contact), table_(contact), friction_(table_.any_friction()),
      width_(dem::history_width(contact, friction_)), gravity_(gravity), nl_(skin), nl_prev_(skin) {
  if (contact_.rolling != RollingLaw::none && !friction_)
    throw std::invalid_argument(
        "contact: a rolling-resistance law needs sliding friction in some material pair "
        "(every friction is 0); set friction > 0 or rolling to none");
  history_.resize(width_, 0);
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
                               const std::vector<std::int64_t>& ids,
                               const std::vector<std::int32_t>& materials) {
  if (v.cols() != x.cols() || radius.size() != x.cols() || density.size() != x.cols() ||
      (!ids.empty() && static_cast<Index>(ids.size()) != x.cols()) ||
      (!materials.empty() && static_cast<Index>(materials.size()) != x.cols()))
    throw std::invalid_argument("add_particles: x, v, radius, density, ids, materials differ in length");
  for (Index i = 0; i < x.cols(); ++i) {
    if (!(radius[i] > 0.0 && std::isfinite(radius[i])))
      throw std::invalid_argument("add_particles: every radius must be > 0 (m)");
    if (!(density[i] > 0.0 && std::isfinite(density[i])))
      throw std::invalid_argument("add_particles: every density must be > 0 (kg/m^3)");
  }
  for (const std::int32_t m : materials)
    if (m < 0 || m >= table_.size())
      throw std::invalid_argument("add_particles: a material index is out of range");
  const Index first = p_.add(x, v, radius, density, ids.empty() ? nullptr : &ids, false,
                             materials.empty() ? nullptr : &materials);
  size_wall_slots();
  size_gas_arrays();
  invalidate();
  return first;
}

void DemSystem::add_plane(const Vec3& point, const Vec3& normal, int material) {
  if (!(normal.norm() > 0.0)) throw std::invalid_argument("plane wall: normal must be non-zero");
  if (material >= table_.size()) throw std::invalid_argument("plane wall: material index out of range");
  // planes come before meshes in the wall numbering
  wall_material_.insert(wall_material_.begin() + static_cast<std::ptrdiff_t>(planes_.size()),
                        material < 0 ? contact_.wall_material : material);
  planes_.push_back({point, normal.normalized()});
  size_wall_slots();
  invalidate();
}

void DemSystem::add_mesh(TriangleMesh mesh, int material) {
  if (material >= table_.size()) throw std::invalid_argument("triangle wall: material index out of range");
  wall_material_.push_back(material < 0 ? contact_.wall_material : material);
  meshes_.push_back(std::move(mesh));
  mesh_active_.push_back(1);
  size_wall_slots();
  invalidate();
}

void DemSystem::set_mesh_active(std::size_t mesh, bool active) {
  if (mesh >= meshes_.size()) throw std::invalid_argument("set_mesh_active: no such triangle wall");
  mesh_active_[mesh] = active ? 1 : 0;
  invalidate();
}

void DemSystem::refresh_list() {
  std::swap(nl_, nl_prev_);
  nl_.build(p_);
  if (friction_on()) {
    std::swap(history_, history_prev_);
    nl_.carry_over(nl_prev_, history_prev_, history_);
    history_prev_.resize(width_, 0);
    if (!pending_history_.empty()) place_pending_history();
  }
  compute_pair_constants();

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
    for (std::size_t m = 0; m < meshes_.size(); ++m)
      near = near || (mesh_active_[m] && meshes_[m].near(xi));
    if (near) wall_near_.push_back(i);
  }
  ++builds_;
  list_valid_ = true;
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
  overlap_exceeded_ = overlap_limit_ > 0.0 && worst_.relative > overlap_limit_;
  return overlap_exceeded_;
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
  // history leaves the row layout first (keyed by ids), then comes back without the
  // removed particles' contacts
  std::vector<PairHistory> pairs;
  std::vector<WallHistory> walls;
  if (friction_on()) {
    pairs = pair_history();
    walls = wall_history();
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
  if (wall_slots_.enabled()) {  // the kept rows' wall histories come back below, by id
    wall_slots_.clear();
    wall_slots_.resize(p_.size());
  }
  pairs.erase(std::remove_if(pairs.begin(), pairs.end(), [&](const PairHistory& s) {
                return removed(s.id_a) || removed(s.id_b);
              }), pairs.end());
  walls.erase(std::remove_if(walls.begin(), walls.end(),
                             [&](const WallHistory& w) { return removed(w.id); }),
              walls.end());
  history_.resize(width_, 0);
  nl_.release();
  set_pair_history(std::move(pairs));
  set_wall_history(walls);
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

void DemSystem::set_rotation(bool on) {
  if (!on && contact_.rolling != RollingLaw::none)
    throw std::invalid_argument("rotation cannot be switched off with a rolling-resistance law "
                                "(the law acts on the particles' spin); set rolling to none");
  rotation_ = on;
  if (!on) {
    p_.omega.setZero();
    p_.torque.setZero();
  }
}

}  // namespace dem
