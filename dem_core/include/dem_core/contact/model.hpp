#pragma once
// A contact law as the composition of one sub-model per physics axis (normal spring,
// normal damping, tangential force, rolling resistance), chosen once per simulation:
// stateless inline kernels, resolved at compile time, no virtual call per contact.
#include "dem_core/contact/damping.hpp"
#include "dem_core/contact/geometry.hpp"
#include "dem_core/contact/materials.hpp"
#include "dem_core/contact/normal.hpp"
#include "dem_core/contact/rolling.hpp"
#include "dem_core/contact/tangential.hpp"
#include "dem_core/contact_history.hpp"

#include <cmath>
#include <type_traits>

namespace dem {

/// Forces of one contact on body i (body j receives the opposite force and rolling
/// torque; the tangential force's torques are -r_i n x f_t on i and -r_j n x f_t on j).
struct ContactForces {
  V3 force;           ///< normal plus tangential [N]
  V3 tangential;      ///< tangential part [N]
  V3 rolling_torque;  ///< rolling resistance on i [N m]
  double fn;            ///< normal force magnitude, >= 0 [N]
};

template <class Normal, class Damping, class Tangential, class Rolling>
struct ContactModel {
  static constexpr int tangential_width = Tangential::width;
  static constexpr int history_width = Tangential::width + Rolling::width;
  static constexpr bool friction = Tangential::width > 0;
  static constexpr bool rolling = Rolling::active;
  static constexpr bool damping_per_pair = Damping::per_pair;
  using DampingLaw = Damping;
  /// Whether the sub-models read R* and m* (Hertz, Tsuji damping, rolling): the linear
  /// law's pair loop skips their two divisions.
  static constexpr bool effective_pair =
      !std::is_same_v<Normal, LinearNormal> || !Damping::per_pair || Rolling::active;
  static_assert(history_width <= kMaxHistory, "the law's history exceeds HistoryValues");

  /// `history` holds this contact's history_width values (tangential spring, then the
  /// rolling spring), advanced by hist_dt (0: forces at a state, no time passes); dt is
  /// the time step.
  template <bool Rotation>
  DEM_KERNEL static ContactForces evaluate(const ContactPoint& c, const PairCoefficients& k, double* history,
                                double hist_dt, double dt) {
    const NormalResult n = Normal::elastic(c, k);
    const double cn = Damping::coefficient(c, k, n);
    // k d - C v_n with k d unrounded (a fused multiply-add: the same result in every
    // build, whatever the compiler contracts); never attractive: a separating, damped
    // contact would otherwise pull the bodies together
    const double f = std::fma(n.secant, c.overlap, -(cn * c.vn));
    ContactForces out;
    out.fn = f > 0.0 ? f : 0.0;
    out.force = out.fn * c.normal;
    if constexpr (friction) {
      out.tangential = Tangential::template force<Rotation>(c, k, n, cn, out.fn, history, hist_dt);
      out.force += out.tangential;
    }
    if constexpr (rolling)
      out.rolling_torque = Rolling::torque(c, k, n, out.fn, history + Tangential::width, hist_dt, dt);
    return out;
  }

  /// Elastic energy of a contact at `overlap` (<= 0: the normal spring is relaxed) with
  /// its history.
  static double energy(double overlap, double r_eff, const PairCoefficients& k, const double* history) {
    const double d = overlap > 0.0 ? overlap : 0.0;
    const double secant = d > 0.0 ? Normal::secant(d, r_eff, k) : 0.0;
    double e = Normal::energy_factor * secant * d * d;
    if constexpr (friction) e += Tangential::energy(history, d, r_eff, k);
    if constexpr (Rolling::width > 0) e += Rolling::energy(history + Tangential::width, secant, r_eff, k);
    return e;
  }
};

}  // namespace dem
