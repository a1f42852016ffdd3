#pragma once
// Contact geometry and kinematics, shared by particle pairs and particle-wall contacts:
// what every sub-model of the contact law reads.
#include "dem_core/particles.hpp"
#include <cmath>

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
  bool wall;
};

/// Tangential velocity of the contact points (i relative to j): the centres' relative
/// velocity plus rotation, without its normal part.
template <bool Rotation>
inline Vec3 tangential_velocity(const ContactPoint& c) {
  Vec3 vc = c.v_rel;
  if constexpr (Rotation) vc -= c.spin_arm.cross(c.normal);
  return vc - vc.dot(c.normal) * c.normal;
}

/// The contact frame turns as the bodies roll: bring a stored tangential vector (a
/// spring) back into the current tangent plane, keeping its length, so turning alone
/// neither stores nor frees energy.
inline void turn_into_tangent_plane(Vec3& s, const Vec3& n) {
  const double len2 = s.squaredNorm();
  if (len2 > 0.0) {
    const double sn = s.dot(n);
    const double x = sn * sn / len2;  // sin^2 of the turn since the last step
    s -= sn * n;
    // rescale by 1/sqrt(1 - x); the turn per step is tiny, so the series is exact
    // to round-off (error ~ x^3) and saves a square root in the hot loop
    if (x < 1e-4) {
      s *= 1.0 + x * (0.5 + 0.375 * x);
    } else if (x < 1.0) {
      s /= std::sqrt(1.0 - x);
    }
  }
}

/// Relative rotation that rolls (w_i - w_j without its twist about the normal).
inline Vec3 rolling_velocity(const ContactPoint& c) {
  return c.w_rel - c.w_rel.dot(c.normal) * c.normal;
}

/// I + m r^2 of a solid sphere (I = 2/5 m r^2): its inertia about the contact point.
inline double inertia_about_contact(double m, double r) { return 1.4 * m * r * r; }

}  // namespace dem
