#pragma once
// Contact geometry and kinematics, shared by particle pairs and particle-wall contacts:
// what every sub-model of the contact law reads.
//
// The force kernels are compiled without floating-point contraction (CMakeLists.txt);
// where a product is fused into a sum, it says so with std::fma. So every build rounds
// them alike, whatever its compiler would contract: a run's bits depend on the code,
// not on the optimiser.
#include "dem_core/particles.hpp"
#include <cmath>

/// The contact kernels' small functions run once per contact per step: always inlined
/// (GCC's size heuristics otherwise keep some out of the pair loop).
#define DEM_KERNEL inline __attribute__((always_inline))

namespace dem {

/// One contact seen from body i; j is the partner particle or the wall.
struct ContactPoint {
  Vec3 normal;       ///< unit, from j to i
  double overlap;    ///< r_i + r_j - |x_i - x_j| (wall: r_i - distance) > 0
  Vec3 v_rel;        ///< v_i - v_j of the centres
  double vn;         ///< v_rel . normal (negative while approaching)
  Vec3 spin_arm;     ///< r_i w_i + r_j w_j: the contact points' rotational velocity is -spin_arm x n
  Vec3 w_rel;        ///< w_i - w_j (rolling laws)
  double r_i, r_j;   ///< lever arms (r_j = 0 for a wall)
  double r_eff;      ///< R* = r_i r_j / (r_i + r_j); wall: r_i
  double m_eff;      ///< m* = m_i m_j / (m_i + m_j); wall: m_i
  double inv_mass_sum;      ///< 1/m_i + 1/m_j; wall: 1/m_i
  double rolling_inertia;   ///< I_r = 1 / (1/(I_i + m_i r_i^2) + 1/(I_j + m_j r_j^2)); wall: I_i + m_i r_i^2
  double pair_damping;      ///< a damping law's per-pair constant (LinearDamping: C_n)
  bool wall;
};

/// a . b with the last product fused into the sum of the first two.
DEM_KERNEL double fused_dot(const Vec3& a, const Vec3& b) {
  return std::fma(a[2], b[2], a[0] * b[0] + a[1] * b[1]);
}

/// a x b with each component's first product unrounded (a fused multiply-add).
DEM_KERNEL Vec3 fused_cross(const Vec3& a, const Vec3& b) {
  return {std::fma(a[1], b[2], -(a[2] * b[1])), std::fma(a[2], b[0], -(a[0] * b[2])),
          std::fma(a[0], b[1], -(a[1] * b[0]))};
}

/// s - f v, fused per component.
DEM_KERNEL Vec3 fused_minus_scaled(const Vec3& s, double f, const Vec3& v) {
  return {std::fma(-f, v[0], s[0]), std::fma(-f, v[1], s[1]), std::fma(-f, v[2], s[2])};
}

/// Tangential velocity of the contact points (i relative to j): the centres' relative
/// velocity plus rotation, without its normal part.
template <bool Rotation>
DEM_KERNEL Vec3 tangential_velocity(const ContactPoint& c) {
  Vec3 vc = c.v_rel;
  if constexpr (Rotation) vc -= fused_cross(c.spin_arm, c.normal);
  return fused_minus_scaled(vc, fused_dot(vc, c.normal), c.normal);
}

/// The contact frame turns as the bodies roll: bring a stored tangential vector (a
/// spring) back into the current tangent plane, keeping its length, so turning alone
/// neither stores nor frees energy.
DEM_KERNEL void turn_into_tangent_plane(Vec3& s, const Vec3& n) {
  const double len2 = fused_dot(s, s);
  if (len2 > 0.0) {
    const double sn = fused_dot(s, n);
    const double x = sn * sn / len2;  // sin^2 of the turn since the last step
    s = fused_minus_scaled(s, sn, n);
    // rescale by 1/sqrt(1 - x); the turn per step is tiny, so the series is exact
    // to round-off (error ~ x^3) and saves a square root in the hot loop
    if (x < 1e-4) {
      s *= std::fma(x, std::fma(0.375, x, 0.5), 1.0);
    } else if (x < 1.0) {
      s /= std::sqrt(1.0 - x);
    }
  }
}

/// Relative rotation that rolls (w_i - w_j without its twist about the normal).
DEM_KERNEL Vec3 rolling_velocity(const ContactPoint& c) {
  return c.w_rel - c.w_rel.dot(c.normal) * c.normal;
}

/// I + m r^2 of a solid sphere (I = 2/5 m r^2): its inertia about the contact point.
DEM_KERNEL double inertia_about_contact(double m, double r) { return 1.4 * m * r * r; }

}  // namespace dem
