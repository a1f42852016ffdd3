#pragma once
// Gas-particle drag laws (paper Eq. 8, and the closures the coupling offers), as
// stateless functions of the relative velocity u_r = u_gas - v, the local gas
// fraction eps and the particle diameter. Coarse grain (paper Eq. 25, 28): a grain of
// diameter d = s d_f feels kappa = s^3 times the drag of one fine particle of
// diameter d_f, its drag coefficient evaluated at d_f.
#include "dem_core/particles.hpp"
#include <cmath>

namespace dem {

enum class DragLaw : int { di_felice = 0, gidaspow = 1, beetstra = 2 };

struct GasProperties {
  double density = 1.2;      ///< rho_g [kg/m^3]
  double viscosity = 1.8e-5; ///< eta [Pa s]
};

/// Drag on one fine sphere of diameter d (u_r relative velocity, eps gas fraction).
inline Vec3 fine_drag(DragLaw law, const Vec3& ur, double eps, double d, const GasProperties& g) {
  const double speed = ur.norm();
  if (speed == 0.0) return Vec3::Zero();
  const double re = g.density * eps * speed * d / g.viscosity;
  const double phi = 1.0 - eps;
  switch (law) {
    case DragLaw::di_felice: {  // Di Felice (1994)
      const double cd = std::pow(0.63 + 4.8 / std::sqrt(re), 2);
      const double l = 1.5 - std::log10(re);
      const double chi = 3.7 - 0.65 * std::exp(-0.5 * l * l);
      return (0.5 * cd * g.density * (M_PI * d * d / 4.0) * std::pow(eps, 2.0 - chi) * speed) * ur;
    }
    case DragLaw::gidaspow: {  // Ergun below eps = 0.8, Wen-Yu above; F = beta V_p u_r / phi
      double beta_over_phi;
      if (eps <= 0.8) {
        beta_over_phi = 150.0 * phi * g.viscosity / (eps * d * d) + 1.75 * g.density * speed / d;
      } else {
        const double cd = re < 1000.0 ? 24.0 / re * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44;
        beta_over_phi = 0.75 * cd * eps * g.density * speed * std::pow(eps, -2.65) / d;
      }
      return (beta_over_phi * M_PI * d * d * d / 6.0) * ur;
    }
    case DragLaw::beetstra: {  // Beetstra, van der Hoef & Kuipers (2007)
      const double e2 = eps * eps;
      const double f = 10.0 * phi / e2 + e2 * (1.0 + 1.5 * std::sqrt(phi)) +
                       0.413 * re / (24.0 * e2) * (1.0 / eps + 3.0 * eps * phi + 8.4 * std::pow(re, -0.343)) /
                           (1.0 + std::pow(10.0, 3.0 * phi) * std::pow(re, -(1.0 + 4.0 * phi) / 2.0));
      return (3.0 * M_PI * g.viscosity * d * eps * f) * ur;
    }
  }
  return Vec3::Zero();
}

/// Drag on a (coarse) grain of diameter d representing fine spheres of d / s.
inline Vec3 grain_drag(DragLaw law, const Vec3& ur, double eps, double d, double s,
                       const GasProperties& g) {
  return (s * s * s) * fine_drag(law, ur, eps, d / s, g);
}

}  // namespace dem
