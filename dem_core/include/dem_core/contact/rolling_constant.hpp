#pragma once
// Constant directional torque (Zhou et al. 1999, Physica A 269:536; "model A" of Ai et al.
// 2011, Powder Technol. 206:269): M = -mu_r R* F_n w_r / |w_r| against the rolling
// velocity w_r. The torque is capped at I_r |w_r| / dt, the torque that stops the relative
// rolling within one step, so that the law brings a contact to rest instead of flipping
// its sign every step.
#include "dem_core/contact/geometry.hpp"
#include "dem_core/contact/materials.hpp"
#include "dem_core/contact/normal.hpp"
#include <algorithm>
#include <cmath>

namespace dem {

struct ConstantRollingTorque {
  static constexpr int width = 0;
  static constexpr bool active = true;
  static Vec3 torque(const ContactPoint& c, const PairCoefficients& k, const NormalResult&,
                     double fn, double* /*history*/, double /*hist_dt*/, double dt) {
    const Vec3 wr = rolling_velocity(c);
    const double w = wr.norm();
    if (w == 0.0) return Vec3::Zero();
    const double m = std::min(k.rolling_friction * c.r_eff * fn, c.rolling_inertia * w / dt);
    return (-m / w) * wr;
  }
  static double energy(const double*, double, double, const PairCoefficients&) { return 0.0; }
};

}  // namespace dem
