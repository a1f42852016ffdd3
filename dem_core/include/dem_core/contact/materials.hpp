#pragma once
// Materials, the laws a simulation chooses, and the coefficients of every material
// pair (effective moduli, mixed restitution and friction, the damping that realises
// the restitution), computed once when the simulation is made.
#include <string>
#include <vector>

namespace dem {

enum class NormalLaw : int { linear = 0, hertz = 1 };
enum class RollingLaw : int { none = 0, constant = 1, epsd = 2 };

/// One material. The linear law reads stiffness (and tangential_stiffness); Hertz-Mindlin
/// reads youngs_modulus and poisson_ratio. Both read restitution and the frictions.
struct Material {
  std::string name = "default";
  double stiffness = 0.0;             ///< linear: normal spring k_n [N/m]
  double tangential_stiffness = 0.0;  ///< linear: k_t [N/m]; 0 means k_t = k_n
  double youngs_modulus = 0.0;        ///< Hertz: E [Pa]
  double poisson_ratio = 0.3;         ///< Hertz: nu in [0, 0.5)
  double restitution = 0.5;           ///< normal coefficient of restitution e in (0, 1]
  double friction = 0.1;              ///< sliding (Coulomb) coefficient mu >= 0
  double rolling_friction = 0.0;      ///< rolling coefficient mu_r >= 0 (torque mu_r R* F_n)
};

/// Values that replace the mixed ones for the pair (a, b); a negative value keeps the mix.
struct PairOverride {
  int a = 0, b = 0;
  double restitution = -1.0, friction = -1.0, rolling_friction = -1.0, stiffness = -1.0,
         tangential_stiffness = -1.0;
};

/// Everything chosen once per simulation: the laws, the materials, the pair overrides.
struct ContactSettings {
  NormalLaw law = NormalLaw::linear;
  RollingLaw rolling = RollingLaw::none;
  double tangential_damping_ratio = 1.0;  ///< linear: C_t = ratio x C_n
  double rolling_damping = 0.3;           ///< EPSD: eta_r, fraction of critical damping
  int wall_material = 0;                  ///< default material of walls
  std::vector<Material> materials = {Material{"default", 1e4, 0.0, 0.0, 0.3, 0.5, 0.1, 0.0}};
  std::vector<PairOverride> overrides;

  /// Throws std::invalid_argument naming the material, the field and the allowed range.
  void validate() const;
};

/// What the force kernels read for one material pair.
struct PairCoefficients {
  double kn = 0.0, kt = 0.0;          ///< linear springs [N/m]
  double e_star = 0.0, g_star = 0.0;  ///< Hertz: effective Young's and shear moduli [Pa]
  double restitution = 0.0, friction = 0.0, rolling_friction = 0.0;
  /// Normal damping: linear C_n = damping / sqrt(1/m_i + 1/m_j) (damping = 2 zeta sqrt(k_n));
  /// Hertz C_n = damping x sqrt(m* S_n) (damping = eta of the Tsuji form).
  double damping = 0.0;
  double tangential_damping_ratio = 1.0;  ///< linear: C_t / C_n
  double rolling_damping = 0.0;           ///< EPSD eta_r
};

/// The pair table: mixing rules, overrides and the damping of each pair.
/// Mixing: E* = 1 / ((1 - nu_a^2)/E_a + (1 - nu_b^2)/E_b), G* = 1 / ((2 - nu_a)/G_a +
/// (2 - nu_b)/G_b) with G = E / (2 (1 + nu)); e, mu, mu_r, k_n, k_t take the harmonic mean
/// 2 x y / (x + y) of the two materials' values (a material's own value for a like pair,
/// 0 if either is 0). Walls use the same table with their material.
class MaterialTable {
 public:
  explicit MaterialTable(const ContactSettings& settings);
  int size() const { return n_; }
  const PairCoefficients& pair(int a, int b) const { return table_[static_cast<std::size_t>(a * n_ + b)]; }
  /// Some pair has sliding friction (otherwise no tangential history or torque exists).
  bool any_friction() const;

 private:
  int n_;
  std::vector<PairCoefficients> table_;
};

}  // namespace dem
