#pragma once
// Contact history keyed by global particle ids, not by rows: the form in which it
// leaves the row layout (checkpoints, migration to another rank, reordering) and is put
// back. A contact holds the chosen law's history values (tangential spring, then the
// rolling spring): up to kMaxHistory, of which the system's history width are used.
#include "dem_core/particles.hpp"
#include <array>
#include <cstdint>

namespace dem {

constexpr int kMaxHistory = 6;
using HistoryValues = std::array<double, kMaxHistory>;

/// History of the contact between particles id_a and id_b, as seen from a (seen from b
/// every value changes sign: both springs are vectors of a relative to b).
struct PairHistory {
  std::int64_t id_a, id_b;
  HistoryValues values;
};

/// History of a particle's wall contact; `key` names the wall (and triangle), `normal`
/// the contact normal, used to hand the history on to a neighbouring triangle.
struct WallHistory {
  std::int64_t id, key;
  HistoryValues values;
  Vec3 normal;
};

}  // namespace dem
