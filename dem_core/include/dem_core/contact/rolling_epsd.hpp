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
  DEM_KERNEL static Vec3 torque(const ContactPoint& c, const PairCoefficients& k, const NormalResult& n,
                     double fn, double* history, double hist_dt, double /*dt*/) {
    Eigen::Map<Vec3> spring(history);
    Vec3 m = spring;
    turn_into_tangent_plane(m, c.normal);  // a rolling torque lies in the tangent plane
    const Vec3 wr = rolling_velocity(c);
    const double kr = stiffness(k, n.secant, c.r_eff);
    m -= (kr * hist_dt) * wr;
    const double cap = k.rolling_friction * c.r_eff * fn;
    const double m2 = m.squaredNorm();
    if (m2 > cap * cap) {  // fully mobilised: the spring slips at the cap, no damping
      m *= m2 > 0.0 ? cap / std::sqrt(m2) : 0.0;
      spring = m;
      return m;
    }
    spring = m;
    return m - (k.rolling_damping * 2.0 * std::sqrt(c.rolling_inertia * kr)) * wr;
  }
  /// Elastic energy of the spring: |M_k|^2 / (2 k_r).
  static double energy(const double* history, double secant, double r_eff, const PairCoefficients& k) {
    const double kr = stiffness(k, secant, r_eff);
    return kr > 0.0 ? 0.5 * Eigen::Map<const Vec3>(history).squaredNorm() / kr : 0.0;
  }
};

}  // namespace dem
