#pragma once
// Normal contact force, paper Eq. 6: linear spring plus dashpot, never attractive.
#include <cmath>

namespace dem {

/// Damping coefficient C_n = 2 zeta sqrt(m_eff k_n).
inline double normal_damping(double zeta, double m_eff, double kn) {
  return 2.0 * zeta * std::sqrt(m_eff * kn);
}

/// Magnitude of the repulsive normal force for overlap `overlap` > 0 and normal
/// relative velocity `vn` (negative while approaching). The sum k d - C v_n is clamped
/// at zero: a separating, damped contact would otherwise pull the spheres together.
inline double normal_force(double overlap, double vn, double kn, double cn) {
  const double f = kn * overlap - cn * vn;
  return f > 0.0 ? f : 0.0;
}

}  // namespace dem
