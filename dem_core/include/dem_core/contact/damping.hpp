#pragma once
// Normal damping C_n of each normal law, and the damping that realises a requested
// restitution for that law with the total normal force clamped at zero (no attraction).
#include "dem_core/contact/geometry.hpp"
#include "dem_core/contact/materials.hpp"
#include "dem_core/contact/normal.hpp"
#include <cmath>

namespace dem {

/// Linear law: C_n = 2 zeta sqrt(m* k_n), zeta from the restitution (the pair table holds
/// 2 zeta sqrt(k_n)); e is then independent of the impact speed and of m*. It depends on
/// the pair alone, so a particle pair's is computed once per neighbour-list build
/// (pair_constant) instead of a square root and a division per contact and step.
struct LinearDamping {
  static constexpr bool per_pair = true;
  static double pair_constant(const PairCoefficients& k, double inv_mass_sum) {
    return k.damping / std::sqrt(inv_mass_sum);
  }
  DEM_KERNEL static double coefficient(const ContactPoint& c, const PairCoefficients& k, const NormalResult&) {
    return c.wall ? k.damping * std::sqrt(c.m_eff) : c.pair_damping;
  }
};

/// Hertz law, the Tsuji form (Tsuji, Tanaka & Ishida 1992, Powder Technol. 71:239):
/// C_n = eta sqrt(m* S_n), S_n = 2 E* a = dF/dd. Its damping grows as d^(1/4), which makes
/// the restitution independent of the impact speed (Antypov & Elliott 2011, EPL 94:50004);
/// eta is chosen from the restitution by hertz_damping_for_restitution.
struct HertzDamping {
  static constexpr bool per_pair = false;
  DEM_KERNEL static double coefficient(const ContactPoint& c, const PairCoefficients& k, const NormalResult& n) {
    return k.damping * std::sqrt(c.m_eff * 1.5 * n.secant);
  }
};

/// Linear law. Restitution realised by a linear spring-dashpot whose total normal force
/// is clamped at zero, as a function of zeta = C_n / (2 sqrt(m* k_n)). The contact ends
/// when k d + C d' = 0, which gives e = exp(-b t_c), b = zeta w0 (Schwager & Poeschel
/// 2007, Granular Matter 9:465, rederived for all zeta).
double restitution_for_damping_ratio(double zeta);
/// Inverse of restitution_for_damping_ratio (monotone; bisection to round-off).
double damping_ratio_for_restitution(double e);
/// Contact duration of the clamped linear law for effective mass m_eff.
double contact_duration(double m_eff, double kn, double zeta);

/// Hertz law with Tsuji damping, clamped at zero force. In units d0 = (m* v0^2 / K)^(2/5),
/// t0 = d0 / v0 (K = (4/3) E* sqrt(R*)) every impact obeys x'' = -x^(3/2) - eta sqrt(3/2)
/// x^(1/4) x', x(0) = 0, x'(0) = 1: restitution and scaled duration depend on eta alone.
/// Both are found by integrating that equation (fourth-order Runge-Kutta to 1e-9).
struct HertzImpact {
  double restitution;
  double scaled_duration;  ///< contact time / t0 (until the force vanishes)
};
HertzImpact hertz_impact(double eta);
/// eta of the Tsuji form that rebounds with restitution e (bisection on hertz_impact).
double hertz_damping_for_restitution(double e);
/// Duration of a Hertz impact at normal speed v (until the force vanishes):
/// scaled_duration(eta) x (m* / K)^(2/5) v^(-1/5).
double hertz_contact_duration(double m_eff, double r_eff, double e_star, double eta, double v);

}  // namespace dem
