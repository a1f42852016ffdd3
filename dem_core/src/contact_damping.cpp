#include "dem_core/contact/damping.hpp"

#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>

namespace dem {

namespace {
// Linear law: time from first touch until k d + C d' = 0, in units of 1/w0. The overlap
// obeys d'' + 2 b d' + w0^2 d = 0, d(0) = 0; at that instant d' = -v0 exp(-b t), so
// e = exp(-b t).
double scaled_duration(double zeta) {
  if (zeta < 1.0) {
    const double w = std::sqrt(1.0 - zeta * zeta);
    return (M_PI - std::atan2(2.0 * zeta * w, w * w - zeta * zeta)) / w;
  }
  if (zeta == 1.0) return 2.0;
  const double l = std::sqrt(zeta * zeta - 1.0);
  return std::atanh(2.0 * zeta * l / (zeta * zeta + l * l)) / l;
}

/// Inverse of a restitution function falling monotonically from 1 at damping 0.
template <class Restitution>
double invert_restitution(double e, Restitution restitution) {
  if (!(e > 0.0 && e <= 1.0)) throw std::invalid_argument("restitution must lie in (0, 1]");
  if (e >= 1.0) return 0.0;
  double lo = 0.0, hi = 1.0;
  while (restitution(hi) > e) hi *= 2.0;
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (restitution(mid) > e ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Scaled Hertz impact: state (x, x'), acceleration -(x^1.5 + c x^0.25 x'), c = eta sqrt(1.5).
struct State {
  double x, v;
};
double restoring(const State& s, double c) {
  const double x = s.x > 0.0 ? s.x : 0.0;
  return x * std::sqrt(x) + c * std::sqrt(std::sqrt(x)) * s.v;
}
State rk4(const State& s, double h, double c) {
  const auto acc = [c](const State& q) { return -restoring(q, c); };
  const State k1{s.v, acc(s)};
  const State q2{s.x + 0.5 * h * k1.x, s.v + 0.5 * h * k1.v};
  const State k2{q2.v, acc(q2)};
  const State q3{s.x + 0.5 * h * k2.x, s.v + 0.5 * h * k2.v};
  const State k3{q3.v, acc(q3)};
  const State q4{s.x + h * k3.x, s.v + h * k3.v};
  const State k4{q4.v, acc(q4)};
  return {s.x + h / 6.0 * (k1.x + 2.0 * k2.x + 2.0 * k3.x + k4.x),
          s.v + h / 6.0 * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v)};
}
}  // namespace

double restitution_for_damping_ratio(double zeta) {
  return zeta <= 0.0 ? 1.0 : std::exp(-zeta * scaled_duration(zeta));
}

double damping_ratio_for_restitution(double e) {
  return invert_restitution(e, restitution_for_damping_ratio);
}

double contact_duration(double m_eff, double kn, double zeta) {
  return scaled_duration(zeta) * std::sqrt(m_eff / kn);
}

HertzImpact hertz_impact(double eta) {
  const double c = eta * std::sqrt(1.5);
  // The scaled contact lasts ~3.2 time units; steps of 2e-4 give e and the duration to
  // ~1e-10 (halving the step changes them by less).
  const double h = 2e-4;
  State s{0.0, 1.0};
  double t = 0.0;
  for (int it = 0; it < 1000000; ++it) {
    const State next = rk4(s, h, c);
    const bool ends = next.v < 0.0 && (restoring(next, c) <= 0.0 || next.x <= 0.0);
    if (!ends) {
      s = next;
      t += h;
      continue;
    }
    // the force vanishes within this step: find where by bisection of the step length
    double lo = 0.0, hi = h;
    for (int k = 0; k < 60; ++k) {
      const double mid = 0.5 * (lo + hi);
      const State q = rk4(s, mid, c);
      (q.v < 0.0 && (restoring(q, c) <= 0.0 || q.x <= 0.0) ? hi : lo) = mid;
    }
    return {-rk4(s, hi, c).v, t + hi};
  }
  throw std::runtime_error("hertz_impact: the scaled contact did not end");
}

double hertz_damping_for_restitution(double e) {
  // ~50 integrations per value: kept, as every simulation asks again for its pairs
  static std::map<double, double> known;
  static std::mutex guard;
  const std::lock_guard<std::mutex> lock(guard);
  const auto it = known.find(e);
  if (it != known.end()) return it->second;
  const double eta = invert_restitution(e, [](double x) { return hertz_impact(x).restitution; });
  known.emplace(e, eta);
  return eta;
}

double hertz_contact_duration(double m_eff, double r_eff, double e_star, double eta, double v) {
  const double k = 4.0 / 3.0 * e_star * std::sqrt(r_eff);
  return hertz_impact(eta).scaled_duration * std::pow(m_eff / k, 0.4) * std::pow(v, -0.2);
}

}  // namespace dem
