#pragma once
// Constant directional torque (Zhou et al. 1999, Physica A 269:536; "model A" of Ai et al.
// 2011, Powder Technol. 206:269): M = -mu_r R* F_n w_r / |w_r| against the rolling
// velocity w_r. The torque is capped at I |w_r| / dt, with I = 1/(1/I_i + 1/I_j) the
// bodies' inertia about their centres (through which the torque changes their spins):
// the torque that stops the relative rolling within one step, so that the law brings
// a contact to rest instead of flipping its sign every step.
#include "dem_core/contact/geometry.hpp"
#include "dem_core/contact/materials.hpp"
#include "dem_core/contact/normal.hpp"
#include <cmath>

namespace dem {

struct ConstantRollingTorque {
  static constexpr int width = 0;
  static constexpr bool active = true;
  DEM_KERNEL static V3 torque(const ContactPoint& c, const PairCoefficients& k, const NormalResult&,
                              double fn, double* /*history*/, double /*hist_dt*/, double dt) {
    const V3 wr = rolling_velocity(c);
    const double w = std::sqrt(dot(wr, wr));
    // about the centres: I = I_r / 3.5 for solid spheres (I + m r^2 = 3.5 I)
    const double full = k.rolling_friction * c.r_eff * fn, stop = c.rolling_inertia / 3.5 * w / dt;
    const double m = stop < full ? stop : full;
    return select(w == 0.0, V3::zero(), (-m / w) * wr);
  }
  static double energy(const double*, double, double, const PairCoefficients&) { return 0.0; }
};

}  // namespace dem
