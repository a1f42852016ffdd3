// Contact history keyed by ids: how it leaves the row layout (checkpoints, migration,
// removals) and is put back, for pairs (placed at the next list build) and walls (slots).
#include "dem_core/system.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace dem {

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

HistoryValues values_of(const Eigen::MatrixXd& h, Index k, double sign = 1.0) {
  HistoryValues v{};
  for (Index r = 0; r < h.rows(); ++r) v[static_cast<std::size_t>(r)] = sign * h(r, k);
  return v;
}

void put_values(Eigen::MatrixXd& h, Index k, const HistoryValues& v, double sign = 1.0) {
  for (Index r = 0; r < h.rows(); ++r) h(r, k) = sign * v[static_cast<std::size_t>(r)];
}
}  // namespace

void DemSystem::size_wall_slots() {
  if (!friction_on() || (planes_.empty() && meshes_.empty())) return;
  wall_slots_.enable(width_);
  wall_slots_.resize(p_.size());
}

void DemSystem::set_pair_history(std::vector<PairHistory> history) {
  if (history.empty()) return;
  if (!friction_on())
    throw std::invalid_argument("pair contact history given, but this system has no friction");
  const auto rows = rows_by_id(p_);
  for (const PairHistory& s : history) {
    require_id(rows, s.id_a);
    require_id(rows, s.id_b);
  }
  pending_history_ = std::move(history);
  list_valid_ = false;  // placed at the build; forces stay as they are
}

void DemSystem::place_pending_history() {
  // rows by id in a direct table (ids are dense: drawn in sequence), then each history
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
  for (const PairHistory& s : pending_history_) {
    const Index ra = row(s.id_a), rb = row(s.id_b);
    if (ra < 0 || rb < 0) continue;  // a particle not here: the pair is another rank's
    const Index i = std::min(ra, rb), j = std::max(ra, rb);
    if (i >= p_.n_owned) continue;
    const Index k = nl_.find(i, j);
    if (k >= 0) put_values(history_, k, s.values, i == ra ? 1.0 : -1.0);
  }
  pending_history_.clear();
}

std::vector<PairHistory> DemSystem::pair_history_marked(const std::vector<char>& mark) {
  if (!pending_history_.empty() || !nl_.built_for(p_.size())) refresh_list();
  std::vector<PairHistory> out;
  if (!friction_on() || history_.cols() != nl_.n_pairs()) return out;
  for (Index i = 0; i < p_.n_owned; ++i)
    for (Index k = nl_.row_begin(i); k < nl_.row_end(i); ++k) {
      const Index j = nl_.partner(k);
      if ((mark[static_cast<std::size_t>(i)] || mark[static_cast<std::size_t>(j)]) &&
          history_.col(k).squaredNorm() > 0.0)
        out.push_back({p_.id[i], p_.id[j], values_of(history_, k)});
    }
  return out;
}

std::vector<PairHistory> DemSystem::pair_history_of(const std::vector<Index>& rows) {
  std::vector<char> mark(static_cast<std::size_t>(p_.size()), 0);
  for (const Index r : rows) mark.at(static_cast<std::size_t>(r)) = 1;
  return pair_history_marked(mark);
}

std::vector<PairHistory> DemSystem::pair_history() {
  return pair_history_marked(std::vector<char>(static_cast<std::size_t>(p_.size()), 1));
}

std::vector<WallHistory> DemSystem::wall_history_of(const std::vector<Index>& rows) const {
  std::vector<WallHistory> out;
  if (!wall_slots_.enabled()) return out;
  for (const Index r : rows) {
    const std::int32_t b = wall_slots_.block(r);
    for (int q = 0; b >= 0 && q < kWallSlots; ++q) {
      if (wall_slots_.keys(b)[q] == -1) continue;
      WallHistory w{p_.id[r], wall_slots_.keys(b)[q], {}, Vec3(wall_slots_.normal(b, q))};
      std::copy_n(wall_slots_.history(b, q), width_, w.values.begin());
      out.push_back(w);
    }
  }
  return out;
}

std::vector<WallHistory> DemSystem::wall_history() const {
  std::vector<Index> rows(static_cast<std::size_t>(wall_slots_.rows()));
  for (std::size_t r = 0; r < rows.size(); ++r) rows[r] = static_cast<Index>(r);
  return wall_history_of(rows);
}

void DemSystem::set_wall_history(const std::vector<WallHistory>& history) {
  if (history.empty()) return;
  if (!wall_slots_.enabled())
    throw std::invalid_argument("wall contact history given, but this system has no walls or no friction");
  const auto rows = rows_by_id(p_);
  for (const WallHistory& w : history) require_id(rows, w.id);
  wall_slots_.clear();
  add_history({}, history);
}

void DemSystem::add_history(const std::vector<PairHistory>& pairs,
                            const std::vector<WallHistory>& walls) {
  if (!friction_on()) return;  // no history is kept without friction
  pending_history_.insert(pending_history_.end(), pairs.begin(), pairs.end());
  if (!pairs.empty()) list_valid_ = false;
  if (walls.empty() || !wall_slots_.enabled()) return;
  const auto rows = rows_by_id(p_);
  for (const WallHistory& w : walls) {
    const auto it = rows.find(w.id);
    if (it == rows.end() || it->second >= p_.n_owned) continue;  // another rank's particle
    const std::int32_t b = wall_slots_.acquire(it->second);
    std::int64_t* keys = wall_slots_.keys(b);
    int q = 0;
    while (q < kWallSlots && keys[q] != -1) ++q;
    if (q == kWallSlots) continue;  // as in the force loop: contacts beyond the slots keep none
    keys[q] = w.key;
    std::copy_n(w.values.begin(), width_, wall_slots_.history(b, q));
    Eigen::Map<Vec3>(wall_slots_.normal(b, q)) = w.normal;
  }
}

}  // namespace dem
