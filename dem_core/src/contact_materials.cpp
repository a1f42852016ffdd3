#include "dem_core/contact/damping.hpp"
#include "dem_core/contact/materials.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dem {

namespace {
void require(bool ok, const Material& m, const char* field, double value, const char* allowed) {
  if (ok) return;
  std::ostringstream msg;
  msg << "material '" << m.name << "': " << field << " = " << value << " is invalid: it must be "
      << allowed;
  throw std::invalid_argument(msg.str());
}

bool finite_positive(double x) { return x > 0.0 && std::isfinite(x); }

/// 2 x y / (x + y): a like pair keeps its value, a zero (frictionless) side gives zero.
double harmonic_mean(double x, double y) { return x + y > 0.0 ? 2.0 * x * y / (x + y) : 0.0; }

double shear_modulus(const Material& m) { return m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio)); }
}  // namespace

void ContactSettings::validate() const {
  if (materials.empty()) throw std::invalid_argument("contact: at least one material is needed");
  const int n = static_cast<int>(materials.size());
  for (const Material& m : materials) {
    if (law == NormalLaw::linear) {
      require(finite_positive(m.stiffness), m, "stiffness", m.stiffness, "> 0 (N/m) for the linear law");
      require(m.tangential_stiffness >= 0.0 && std::isfinite(m.tangential_stiffness), m,
              "tangential_stiffness", m.tangential_stiffness, ">= 0 (N/m; 0: equal to stiffness)");
    } else {
      require(finite_positive(m.youngs_modulus), m, "youngs_modulus", m.youngs_modulus,
              "> 0 (Pa) for the Hertz-Mindlin law");
      require(m.poisson_ratio >= 0.0 && m.poisson_ratio < 0.5, m, "poisson_ratio", m.poisson_ratio,
              "in [0, 0.5)");
    }
    require(m.restitution > 0.0 && m.restitution <= 1.0, m, "restitution", m.restitution, "in (0, 1]");
    require(m.friction >= 0.0 && std::isfinite(m.friction), m, "friction", m.friction, ">= 0");
    require(m.rolling_friction >= 0.0 && std::isfinite(m.rolling_friction), m, "rolling_friction",
            m.rolling_friction, ">= 0");
  }
  if (wall_material < 0 || wall_material >= n)
    throw std::invalid_argument("contact: the wall material index is out of range");
  if (!(tangential_damping_ratio >= 0.0 && std::isfinite(tangential_damping_ratio)))
    throw std::invalid_argument("contact: tangential_damping_ratio must be >= 0");
  if (!(rolling_damping >= 0.0 && std::isfinite(rolling_damping)))
    throw std::invalid_argument("contact: rolling_damping must be >= 0 (fraction of critical)");
  for (const PairOverride& o : overrides) {
    if (o.a < 0 || o.a >= n || o.b < 0 || o.b >= n)
      throw std::invalid_argument("contact: a pair override names a material index out of range");
    if (o.restitution >= 0.0 && !(o.restitution > 0.0 && o.restitution <= 1.0))
      throw std::invalid_argument("contact: a pair's restitution must lie in (0, 1]");
  }
}

MaterialTable::MaterialTable(const ContactSettings& s) : n_(static_cast<int>(s.materials.size())) {
  s.validate();
  table_.resize(static_cast<std::size_t>(n_ * n_));
  for (int a = 0; a < n_; ++a)
    for (int b = 0; b < n_; ++b) {
      const Material &ma = s.materials[a], &mb = s.materials[b];
      PairCoefficients& c = table_[static_cast<std::size_t>(a * n_ + b)];
      const auto kt_of = [](const Material& m) {
        return m.tangential_stiffness > 0.0 ? m.tangential_stiffness : m.stiffness;
      };
      c.kn = a == b ? ma.stiffness : harmonic_mean(ma.stiffness, mb.stiffness);
      c.kt = a == b ? kt_of(ma) : harmonic_mean(kt_of(ma), kt_of(mb));
      c.restitution = a == b ? ma.restitution : harmonic_mean(ma.restitution, mb.restitution);
      c.friction = a == b ? ma.friction : harmonic_mean(ma.friction, mb.friction);
      c.rolling_friction = a == b ? ma.rolling_friction : harmonic_mean(ma.rolling_friction, mb.rolling_friction);
      if (s.law == NormalLaw::hertz) {
        c.e_star = 1.0 / ((1.0 - ma.poisson_ratio * ma.poisson_ratio) / ma.youngs_modulus +
                          (1.0 - mb.poisson_ratio * mb.poisson_ratio) / mb.youngs_modulus);
        c.g_star = 1.0 / ((2.0 - ma.poisson_ratio) / shear_modulus(ma) +
                          (2.0 - mb.poisson_ratio) / shear_modulus(mb));
      }
      for (const PairOverride& o : s.overrides) {
        if (!((o.a == a && o.b == b) || (o.a == b && o.b == a))) continue;
        if (o.restitution >= 0.0) c.restitution = o.restitution;
        if (o.friction >= 0.0) c.friction = o.friction;
        if (o.rolling_friction >= 0.0) c.rolling_friction = o.rolling_friction;
        if (o.stiffness >= 0.0) c.kn = o.stiffness;
        if (o.tangential_stiffness >= 0.0) c.kt = o.tangential_stiffness;
      }
      c.tangential_damping_ratio = s.tangential_damping_ratio;
      c.rolling_damping = s.rolling_damping;
      c.damping = s.law == NormalLaw::linear
                      ? 2.0 * damping_ratio_for_restitution(c.restitution) * std::sqrt(c.kn)
                      : hertz_damping_for_restitution(c.restitution);
    }
}

bool MaterialTable::any_friction() const {
  for (const PairCoefficients& c : table_)
    if (c.friction > 0.0) return true;
  return false;
}

}  // namespace dem
