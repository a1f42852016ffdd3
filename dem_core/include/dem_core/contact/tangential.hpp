#pragma once
// Tangential force: an incremental spring k_t sum(v_t dt) with damping C_t v_t, capped by
// Coulomb friction mu F_n (paper Eq. 7), with the linear law's constant k_t or Mindlin's
// k_t = 8 G* a (Mindlin 1949; the no-slip form of Di Renzo & Di Maio 2004, Chem. Eng. Sci.
// 59:525). Both store the spring (3 values per contact).
#include "dem_core/contact/geometry.hpp"
#include "dem_core/contact/materials.hpp"
#include "dem_core/contact/normal.hpp"
#include <cmath>

namespace dem {

/// Updates the stored spring `s` and returns the tangential force on body i.
DEM_KERNEL V3 coulomb_spring(V3& s, const V3& n, const V3& vt, double hist_dt, double kt, double ct,
                             double mu, double fn) {
  turn_into_tangent_plane(s, n);
  s = fused_minus_scaled(s, -hist_dt, vt);  // s + v_t dt
  const V3 ft = fused_minus_scaled(-(ct * vt), kt, s);  // -k_t s - C_t v_t
  const double cap = mu * fn;
  const double ft2 = fused_dot(ft, ft);
  // Sliding: the force scaled onto the Coulomb cone, and the spring kept consistent
  // with it, so the contact sticks again without a jump when sliding stops.
  const bool sliding = ft2 > cap * cap;
  const V3 capped = ft * (cap / std::sqrt(ft2));
  s = select(sliding, -(capped + ct * vt) / kt, s);
  return select(sliding, capped, ft);
}

/// No tangential force: frictionless contacts, no history, no torque.
struct NoTangential {
  static constexpr int width = 0;
};

/// Tangential force of a spring with stiffness Stiffness::kt and damping Stiffness::ct.
template <class Stiffness>
struct SpringTangential {
  static constexpr int width = 3;
  template <bool Rotation>
  DEM_KERNEL static V3 force(const ContactPoint& c, const PairCoefficients& k, const NormalResult& n,
                             double cn, double fn, double* history, double hist_dt) {
    const double kt = Stiffness::kt(k, n);
    V3 spring = V3::load(history);
    const V3 ft = coulomb_spring(spring, c.normal, tangential_velocity<Rotation>(c), hist_dt, kt,
                                 Stiffness::ct(c, k, kt, cn), k.friction, fn);
    // a frictionless pair (of a frictional law) stores no spring
    const bool frictionless = k.friction == 0.0;
    select(frictionless, V3::zero(), spring).store(history);
    return select(frictionless, V3::zero(), ft);
  }
  /// Elastic energy of the stored spring: k_t |s|^2 / 2.
  static double energy(const double* history, double overlap, double r_eff, const PairCoefficients& k) {
    const NormalResult n{0.0, std::sqrt(r_eff * overlap)};
    const V3 s = V3::load(history);
    return 0.5 * Stiffness::kt(k, n) * dot(s, s);
  }
};

/// Linear law: constant k_t, C_t = ratio x C_n.
struct LinearTangentialStiffness {
  static double kt(const PairCoefficients& k, const NormalResult&) { return k.kt; }
  static double ct(const ContactPoint&, const PairCoefficients& k, double, double cn) {
    return k.tangential_damping_ratio * cn;
  }
};

/// Mindlin: k_t = 8 G* a, C_t = eta sqrt(m* k_t) with the normal law's eta (Tsuji form).
struct MindlinStiffness {
  static double kt(const PairCoefficients& k, const NormalResult& n) {
    return 8.0 * k.g_star * n.contact_radius;
  }
  static double ct(const ContactPoint& c, const PairCoefficients& k, double kt, double) {
    return k.damping * std::sqrt(c.m_eff * kt);
  }
};

using IncrementalSpring = SpringTangential<LinearTangentialStiffness>;
using MindlinSpring = SpringTangential<MindlinStiffness>;

}  // namespace dem
