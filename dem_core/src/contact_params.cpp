#include "dem_core/contact_params.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dem {

namespace {
void require(bool ok, const char* field, double value, const char* allowed) {
  if (ok) return;
  std::ostringstream msg;
  msg << "contact." << field << " = " << value << " is invalid: it must be " << allowed;
  throw std::invalid_argument(msg.str());
}

// Time from first touch until k d + C d' = 0, in units of 1/w0. The overlap obeys
// d'' + 2 b d' + w0^2 d = 0, d(0) = 0; at that instant d' = -v0 exp(-b t), so e = exp(-b t).
double scaled_duration(double zeta) {
  if (zeta < 1.0) {
    const double w = std::sqrt(1.0 - zeta * zeta);
    return (M_PI - std::atan2(2.0 * zeta * w, w * w - zeta * zeta)) / w;
  }
  if (zeta == 1.0) return 2.0;
  const double l = std::sqrt(zeta * zeta - 1.0);
  return std::atanh(2.0 * zeta * l / (zeta * zeta + l * l)) / l;
}
}  // namespace

void ContactParams::validate() const {
  require(kn > 0.0 && std::isfinite(kn), "kn", kn, "> 0 (N/m)");
  require(restitution > 0.0 && restitution <= 1.0, "restitution", restitution,
          "in (0, 1]");
  require(friction >= 0.0 && std::isfinite(friction), "friction", friction, ">= 0");
  if (friction > 0.0) {
    require(kt > 0.0 && std::isfinite(kt), "kt", kt, "> 0 (N/m) when friction > 0");
    require(tangential_damping_ratio >= 0.0, "tangential_damping_ratio",
            tangential_damping_ratio, ">= 0");
  }
}

double ContactParams::damping_ratio() const {
  return damping_ratio_for_restitution(restitution);
}

double restitution_for_damping_ratio(double zeta) {
  return zeta <= 0.0 ? 1.0 : std::exp(-zeta * scaled_duration(zeta));
}

double damping_ratio_for_restitution(double e) {
  if (e >= 1.0) return 0.0;
  // e(zeta) falls monotonically from 1 (zeta = 0) towards 0 (e ~ 1/(4 zeta^2)).
  double lo = 0.0, hi = 1.0;
  while (restitution_for_damping_ratio(hi) > e) hi *= 2.0;
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (restitution_for_damping_ratio(mid) > e ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double contact_duration(double m_eff, double kn, double zeta) {
  return scaled_duration(zeta) * std::sqrt(m_eff / kn);
}

}  // namespace dem
