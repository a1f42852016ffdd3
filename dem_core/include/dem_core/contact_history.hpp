#pragma once
// Tangential springs keyed by global particle ids, not by rows: the form in which
// contact history leaves the row layout (checkpoints, migration to another rank,
// reordering) and is put back.
#include "dem_core/particles.hpp"
#include <cstdint>

namespace dem {

/// Spring of the contact between particles id_a and id_b, as seen from a
/// (the spring seen from b is -shear).
struct PairSpring {
  std::int64_t id_a, id_b;
  Vec3 shear;
};

/// Spring of a particle's wall contact; `key` names the wall (and triangle), `normal`
/// the contact normal, used to hand the spring on to a neighbouring triangle.
struct WallSpring {
  std::int64_t id, key;
  Vec3 shear, normal;
};

}  // namespace dem
