#pragma once
// Tangential histories of the particles' wall contacts. A particle touching walls holds
// a block of kSlots slots (key, history, normal of each contact) from a pool; the others
// hold none, so a bed pays 4 bytes per particle plus a block per particle at its walls,
// not a block for every particle. Blocks are reused in any order: a row's contacts are
// found through its own block only, so the results do not depend on the pool's layout.
#include "dem_core/particles.hpp"
#include <cstdint>
#include <vector>

namespace dem {

class WallSlots {
 public:
  static constexpr int kSlots = 6;

  /// Slots of `width` history values each (width > 0: a law with history).
  void enable(int width) {
    enabled_ = true;
    width_ = width;
  }
  bool enabled() const { return enabled_; }
  /// Rows beyond the current ones start without a block.
  void resize(Index rows) { block_.resize(static_cast<std::size_t>(rows), -1); }
  Index rows() const { return static_cast<Index>(block_.size()); }

  /// Row i's block, or -1 without one.
  std::int32_t block(Index i) const { return block_[static_cast<std::size_t>(i)]; }
  /// The keys of block b (kSlots, -1 = free).
  std::int64_t* keys(std::int32_t b) { return &key_[static_cast<std::size_t>(b) * kSlots]; }
  const std::int64_t* keys(std::int32_t b) const { return &key_[static_cast<std::size_t>(b) * kSlots]; }
  double* history(std::int32_t b, int q) { return &history_[slot(b, q) * static_cast<std::size_t>(width_)]; }
  const double* history(std::int32_t b, int q) const {
    return &history_[slot(b, q) * static_cast<std::size_t>(width_)];
  }
  double* normal(std::int32_t b, int q) { return &normal_[3 * slot(b, q)]; }
  const double* normal(std::int32_t b, int q) const { return &normal_[3 * slot(b, q)]; }

  /// Row i's block, a free one (every key -1) given to it if it had none.
  std::int32_t acquire(Index i) {
    std::int32_t& b = block_[static_cast<std::size_t>(i)];
    if (b >= 0) return b;
    if (free_.empty()) {
      b = static_cast<std::int32_t>(key_.size() / kSlots);
      key_.resize(key_.size() + kSlots, -1);
      history_.resize(history_.size() + static_cast<std::size_t>(kSlots * width_), 0.0);
      normal_.resize(normal_.size() + 3 * kSlots, 0.0);
    } else {
      b = free_.back();
      free_.pop_back();
    }
    return b;
  }
  /// Row i gives its block back (its contacts are over).
  void release(Index i) {
    std::int32_t& b = block_[static_cast<std::size_t>(i)];
    if (b < 0) return;
    std::fill(keys(b), keys(b) + kSlots, -1);
    free_.push_back(b);
    b = -1;
  }
  /// Every row without a block.
  void clear() {
    for (Index i = 0; i < rows(); ++i) release(i);
  }
  /// The rows with keep[i] (of the first n), in order, take their blocks along; the
  /// others give theirs back, and rows from n on are dropped.
  void keep_rows(const std::vector<char>& keep, Index n) {
    Index out = 0;
    for (Index i = 0; i < n; ++i) {
      if (!keep[static_cast<std::size_t>(i)]) {
        release(i);
        continue;
      }
      block_[static_cast<std::size_t>(out++)] = block_[static_cast<std::size_t>(i)];
    }
    for (Index i = n; i < rows(); ++i) release(i);
    block_.resize(static_cast<std::size_t>(out));
  }

  /// Row k of the first n takes the block of old row order[k] (a permutation).
  void permute(const std::vector<Index>& order, Index n) {
    const std::vector<std::int32_t> old(block_.begin(), block_.begin() + n);
    for (Index k = 0; k < n; ++k)
      block_[static_cast<std::size_t>(k)] = old[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])];
  }

  /// Slots held (in blocks given out or free).
  Index slots() const { return static_cast<Index>(key_.size()); }
  std::size_t memory_bytes() const {
    return sizeof(std::int32_t) * (block_.capacity() + free_.capacity()) +
           sizeof(std::int64_t) * key_.capacity() +
           sizeof(double) * (history_.capacity() + normal_.capacity());
  }

 private:
  static std::size_t slot(std::int32_t b, int q) {
    return static_cast<std::size_t>(b) * kSlots + static_cast<std::size_t>(q);
  }

  bool enabled_ = false;
  int width_ = 0;
  std::vector<std::int32_t> block_;  // per row
  std::vector<std::int64_t> key_;    // kSlots per block
  std::vector<double> history_;      // width_ per slot
  std::vector<double> normal_;       // 3 per slot
  std::vector<std::int32_t> free_;   // blocks given back
};

}  // namespace dem
