#pragma once
// Coefficients of the linear spring-dashpot contact law (paper Eq. 6-7), validated once.
#include <string>

namespace dem {

/// Material of all contacts, particle-particle and particle-wall alike.
/// The normal damping is derived per contact from the restitution e and the
/// effective mass: C_n = 2 zeta sqrt(m_eff k_n), with zeta chosen so that the
/// *no-attraction* law (force clamped at 0) realises exactly e; see
/// damping_ratio_for_restitution.
struct ContactParams {
  double kn = 1e4;            ///< normal stiffness [N/m]
  double kt = 1e4;            ///< tangential stiffness [N/m]
  double restitution = 0.5;   ///< normal coefficient of restitution e in (0, 1]
  double friction = 0.1;      ///< Coulomb coefficient mu >= 0
  double tangential_damping_ratio = 1.0;  ///< C_t = ratio * C_n

  /// Throws std::invalid_argument naming the field and the allowed range.
  void validate() const;
  /// zeta for this->restitution (cached by the system, not per contact).
  double damping_ratio() const;
};

/// Restitution realised by a linear spring-dashpot whose total normal force is clamped
/// at zero, as a function of the damping ratio zeta = C_n / (2 sqrt(m_eff k_n)).
/// The contact ends when k d + C d' = 0, which gives e = exp(-b t_c), b = zeta w0
/// (Schwager & Poeschel 2007, Granular Matter 9:465, rederived for all zeta).
double restitution_for_damping_ratio(double zeta);
/// Inverse of restitution_for_damping_ratio (monotone; bisection to round-off).
double damping_ratio_for_restitution(double e);
/// Contact duration of the no-attraction law for effective mass m_eff.
double contact_duration(double m_eff, double kn, double zeta);

}  // namespace dem
