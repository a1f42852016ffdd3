#pragma once
// Rolling resistance: a torque that opposes the relative rolling of two bodies in contact.
// Each law is a struct with `width` (history values per contact) and `torque`, the torque
// on body i (body j receives its opposite); see rolling_constant.hpp, rolling_epsd.hpp.
#include "dem_core/contact/geometry.hpp"

namespace dem {

/// No rolling resistance.
struct NoRolling {
  static constexpr int width = 0;
  static constexpr bool active = false;
};

}  // namespace dem
