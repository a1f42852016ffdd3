#pragma once
// Elastic-plastic spring-dashpot rolling resistance ("model C" of Ai et al. 2011, Powder
// Technol. 206:269, after Iwashita & Oda 1998): a rolling spring M_k, incremented by
// -k_r w_r dt and capped at the full mobilisation torque mu_r R* F_n, plus a viscous torque
// -C_r w_r while the spring is below the cap (none once it slips, f = 0 in Ai et al.).
// k_r = 2.25 k_n mu_r^2 R*^2 (Ai et al. Eq. 16, k_n the normal law's secant stiffness),
// C_r = eta_r 2 sqrt(I_r k_r). Stores the spring torque (3 values per contact).
#include "dem_core/contact/geometry.hpp"
#include "dem_core/contact/materials.hpp"
#include "dem_core/contact/normal.hpp"
#include <cmath>

namespace dem {

struct EpsdRolling {
  static constexpr int width = 3;
  static constexpr bool active = true;
  static double stiffness(const PairCoefficients& k, double secant, double r_eff) {
    const double mr = k.rolling_friction * r_eff;
    return 2.25 * secant * mr * mr;
  }
  DEM_KERNEL static V3 torque(const ContactPoint& c, const PairCoefficients& k, const NormalResult& n,
                              double fn, double* history, double hist_dt, double /*dt*/) {
    V3 m = V3::load(history);
    turn_into_tangent_plane(m, c.normal);  // a rolling torque lies in the tangent plane
    const V3 wr = rolling_velocity(c);
    const double kr = stiffness(k, n.secant, c.r_eff);
    m -= (kr * hist_dt) * wr;
    const double cap = k.rolling_friction * c.r_eff * fn;
    const double m2 = dot(m, m);
    // fully mobilised: the spring slips at the cap, no damping
    const bool slips = m2 > cap * cap;
    const V3 capped = m * (cap / std::sqrt(m2));
    select(slips, capped, m).store(history);
    return select(slips, capped, m - (k.rolling_damping * 2.0 * std::sqrt(c.rolling_inertia * kr)) * wr);
  }
  /// Elastic energy of the spring: |M_k|^2 / (2 k_r).
  static double energy(const double* history, double secant, double r_eff, const PairCoefficients& k) {
    const double kr = stiffness(k, secant, r_eff);
    const V3 m = V3::load(history);
    return kr > 0.0 ? 0.5 * dot(m, m) / kr : 0.0;
  }
};

}  // namespace dem
