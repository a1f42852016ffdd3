#pragma once
// Normal elastic force: the linear spring (paper Eq. 6) or Hertz's sphere contact
// (Hertz 1882; Johnson 1985, Contact Mechanics, ch. 4).
#include "dem_core/contact/geometry.hpp"
#include "dem_core/contact/materials.hpp"
#include <cmath>

namespace dem {

/// The elastic part of the normal force, secant x overlap, and what the other sub-models
/// derive from it.
struct NormalResult {
  double secant;          ///< elastic force / overlap [N/m] (the rolling spring's k_n)
  double contact_radius;  ///< Hertz a = sqrt(R* d) [m] (0 for the linear law)
};

/// F = k_n d; stored energy k_n d^2 / 2.
struct LinearNormal {
  static constexpr double energy_factor = 0.5;  ///< energy = factor x secant x d^2
  DEM_KERNEL static NormalResult elastic(const ContactPoint&, const PairCoefficients& k) {
    return {k.kn, 0.0};
  }
  static double secant(double, double, const PairCoefficients& k) { return k.kn; }
};

/// F = (4/3) E* sqrt(R*) d^(3/2) = (4/3) E* a d; stored energy (8/15) E* sqrt(R*) d^(5/2).
struct HertzNormal {
  static constexpr double energy_factor = 0.4;
  DEM_KERNEL static NormalResult elastic(const ContactPoint& c, const PairCoefficients& k) {
    const double a = std::sqrt(c.r_eff * c.overlap);
    return {(4.0 / 3.0) * k.e_star * a, a};
  }
  static double secant(double overlap, double r_eff, const PairCoefficients& k) {
    return (4.0 / 3.0) * k.e_star * std::sqrt(r_eff * overlap);
  }
};

}  // namespace dem
