#pragma once
// Tangential contact force, paper Eq. 7: incremental spring k_t sum(v_t dt) plus damping
// C_t v_t, capped by Coulomb friction mu F_n.
#include "dem_core/particles.hpp"
#include <cmath>

namespace dem {

/// Updates the contact's stored spring `shear` (the sum of v_t dt) and returns the
/// tangential force on the first body. `n` is the unit contact normal, `vt` the
/// tangential relative velocity of the contact points (first minus second body).
inline Vec3 tangential_force(Vec3& shear, const Vec3& n, const Vec3& vt, double dt,
                             double kt, double ct, double mu, double fn) {
  // The contact frame turns as the bodies roll: bring the spring back into the current
  // tangent plane, keeping its length, so turning alone neither stores nor frees energy.
  const double len2 = shear.squaredNorm();
  if (len2 > 0.0) {
    const double sn = shear.dot(n);
    const double x = sn * sn / len2;  // sin^2 of the turn since the last step
    shear -= sn * n;
    // rescale by 1/sqrt(1 - x); the turn per step is tiny, so the series is exact
    // to round-off (error ~ x^3) and saves a square root in the hot loop
    if (x < 1e-4) {
      shear *= 1.0 + x * (0.5 + 0.375 * x);
    } else if (x < 1.0) {
      shear /= std::sqrt(1.0 - x);
    }
  }
  shear += vt * dt;
  Vec3 ft = -kt * shear - ct * vt;
  const double cap = mu * fn;
  const double ft2 = ft.squaredNorm();
  if (ft2 > cap * cap) {
    // Sliding: scale the force onto the Coulomb cone and keep the spring consistent
    // with it, so the contact sticks again without a jump when sliding stops.
    ft *= cap / std::sqrt(ft2);
    shear = -(ft + ct * vt) / kt;
  }
  return ft;
}

}  // namespace dem
