#pragma once
// Broad phase: an O(N) cell grid feeding a Verlet half list with a skin.
#include "dem_core/particles.hpp"
#include <algorithm>
#include <cstdint>
#include <vector>

namespace dem {

/// Pairs (i, j), i < j, closer than r_i + r_j + skin at build time, in CSR form with
/// each row sorted by j. Valid until some particle has moved more than skin/2.
class NeighborList {
 public:
  explicit NeighborList(double skin = 0.0) : skin_(skin) {}

  void build(const Particles& p);
  /// True once some row in [0, n) has moved more than skin/2 since the last build.
  bool stale(const Mat3X& x, Index n) const;

  double skin() const { return skin_; }
  void set_skin(double skin) { skin_ = skin; }
  Index n_pairs() const { return static_cast<Index>(j_.size()); }
  Index row_begin(Index i) const { return start_[i]; }
  Index row_end(Index i) const { return start_[i + 1]; }
  Index partner(Index k) const { return j_[k]; }
  /// Position k of pair (i, j), i < j, in the list, or -1 if it is not listed.
  Index find(Index i, Index j) const {
    const auto first = j_.begin() + start_[i], last = j_.begin() + start_[i + 1];
    const auto it = std::lower_bound(first, last, static_cast<std::int32_t>(j));
    return it != last && *it == j ? static_cast<Index>(it - j_.begin()) : -1;
  }
  /// Frees all storage (the list is then empty and stale).
  void release();
  /// Heap bytes held (capacities), for memory accounting.
  std::size_t memory_bytes() const;
  bool built_for(Index n) const { return static_cast<Index>(start_.size()) == n + 1; }
  const Mat3X& positions_at_build() const { return x_at_build_; }
  /// Moves per-pair data (contact history, one column per pair) from `old` to this
  /// list: a pair present in both keeps its column, a new pair starts at zero.
  void carry_over(const NeighborList& old, const Eigen::MatrixXd& old_data,
                  Eigen::MatrixXd& data) const;

 private:
  double skin_;
  std::vector<Index> start_;
  std::vector<std::int32_t> j_;  // 32-bit partners: half the bytes of the largest array
  Mat3X x_at_build_;
  // cell grid scratch, kept to avoid reallocating at each build
  std::vector<Index> cell_of_, cell_start_, cell_items_;
};

/// For each point of `a`, whether some point of `b` lies closer than `cut` (a cell
/// grid over `b`): the parallel DEM keeps only the ghosts a neighbour can touch.
std::vector<char> points_near(const Mat3X& a, const Mat3X& b, double cut);

}  // namespace dem
