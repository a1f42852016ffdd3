#pragma once
// Contact geometry and kinematics, shared by particle pairs and particle-wall contacts:
// what every sub-model of the contact law reads.
//
// The force kernels are compiled without floating-point contraction (CMakeLists.txt);
// where a product is fused into a sum, it says so with std::fma. So every build rounds
// them alike, whatever its compiler would contract: a run's bits depend on the code,
// not on the optimiser.
//
// The kernels are written without branches: where a law has cases, both are computed
// and one is selected (`select`), the other possibly inf or NaN (the kernels' file is
// compiled with -fno-trapping-math). So the pair loop runs over a block of contacts as
// one loop that the compiler vectorises (system_forces.cpp).
#include <cmath>

/// The contact kernels' small functions run once per contact per step: always inlined
/// (GCC's size heuristics otherwise keep some out of the pair loop).
#define DEM_KERNEL inline __attribute__((always_inline))

namespace dem {

/// The kernels' 3-vector: three plain doubles. (GCC's loop vectoriser keeps Eigen's
/// fixed-size vectors in memory and gives up on the loop; this one it vectorises.)
struct V3 {
  double x, y, z;
  static V3 zero() { return {0.0, 0.0, 0.0}; }
  static V3 load(const double* p) { return {p[0], p[1], p[2]}; }
  void store(double* p) const {
    p[0] = x;
    p[1] = y;
    p[2] = z;
  }
};

DEM_KERNEL V3 operator+(const V3& a, const V3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
DEM_KERNEL V3 operator-(const V3& a, const V3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
DEM_KERNEL V3 operator-(const V3& a) { return {-a.x, -a.y, -a.z}; }
DEM_KERNEL V3 operator*(double s, const V3& a) { return {s * a.x, s * a.y, s * a.z}; }
DEM_KERNEL V3 operator*(const V3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
DEM_KERNEL V3 operator/(const V3& a, double s) { return {a.x / s, a.y / s, a.z / s}; }
DEM_KERNEL V3& operator+=(V3& a, const V3& b) { return a = a + b; }
DEM_KERNEL V3& operator-=(V3& a, const V3& b) { return a = a - b; }

/// a where `pick`, else b, per component (both already computed).
DEM_KERNEL V3 select(bool pick, const V3& a, const V3& b) {
  return {pick ? a.x : b.x, pick ? a.y : b.y, pick ? a.z : b.z};
}

/// a . b, summed left to right.
DEM_KERNEL double dot(const V3& a, const V3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

/// a . b with the last product fused into the sum of the first two.
DEM_KERNEL double fused_dot(const V3& a, const V3& b) { return std::fma(a.z, b.z, a.x * b.x + a.y * b.y); }

/// a x b with each component's first product unrounded (a fused multiply-add).
DEM_KERNEL V3 fused_cross(const V3& a, const V3& b) {
  return {std::fma(a.y, b.z, -(a.z * b.y)), std::fma(a.z, b.x, -(a.x * b.z)),
          std::fma(a.x, b.y, -(a.y * b.x))};
}

/// s - f v, fused per component.
DEM_KERNEL V3 fused_minus_scaled(const V3& s, double f, const V3& v) {
  return {std::fma(-f, v.x, s.x), std::fma(-f, v.y, s.y), std::fma(-f, v.z, s.z)};
}

/// One contact seen from body i; j is the partner particle or the wall.
struct ContactPoint {
  V3 normal;         ///< unit, from j to i
  double overlap;    ///< r_i + r_j - |x_i - x_j| (wall: r_i - distance) > 0
  V3 v_rel;          ///< v_i - v_j of the centres
  double vn;         ///< v_rel . normal (negative while approaching)
  V3 spin_arm;       ///< r_i w_i + r_j w_j: the contact points' rotational velocity is -spin_arm x n
  V3 w_rel;          ///< w_i - w_j (rolling laws)
  double r_i, r_j;   ///< lever arms (r_j = 0 for a wall)
  double r_eff;      ///< R* = r_i r_j / (r_i + r_j); wall: r_i
  double m_eff;      ///< m* = m_i m_j / (m_i + m_j); wall: m_i
  double rolling_inertia;   ///< I_r = 1 / (1/(I_i + m_i r_i^2) + 1/(I_j + m_j r_j^2)); wall: I_i + m_i r_i^2
  double pair_damping;      ///< a damping law's per-pair constant (LinearDamping: C_n)
  bool wall;
};

/// Tangential velocity of the contact points (i relative to j): the centres' relative
/// velocity plus rotation, without its normal part.
template <bool Rotation>
DEM_KERNEL V3 tangential_velocity(const ContactPoint& c) {
  V3 vc = c.v_rel;
  if constexpr (Rotation) vc -= fused_cross(c.spin_arm, c.normal);
  return fused_minus_scaled(vc, fused_dot(vc, c.normal), c.normal);
}

/// The contact frame turns as the bodies roll: bring a stored tangential vector (a
/// spring) back into the current tangent plane, keeping its length, so turning alone
/// neither stores nor frees energy.
DEM_KERNEL void turn_into_tangent_plane(V3& s, const V3& n) {
  const double len2 = fused_dot(s, s);
  const double sn = fused_dot(s, n);
  const double x = sn * sn / len2;  // sin^2 of the turn since the last step
  const V3 t = fused_minus_scaled(s, sn, n);
  // rescale by 1/sqrt(1 - x): its series for the tiny turn of one step (exact to
  // round-off, error ~ x^3), the root itself for larger turns
  const V3 series = t * std::fma(x, std::fma(0.375, x, 0.5), 1.0);
  const V3 exact = t / std::sqrt(1.0 - x);
  s = select(len2 > 0.0, select(x < 1e-4, series, select(x < 1.0, exact, t)), s);
}

/// Relative rotation that rolls (w_i - w_j without its twist about the normal).
DEM_KERNEL V3 rolling_velocity(const ContactPoint& c) {
  return c.w_rel - dot(c.w_rel, c.normal) * c.normal;
}

/// I + m r^2 of a solid sphere (I = 2/5 m r^2): its inertia about the contact point.
DEM_KERNEL double inertia_about_contact(double m, double r) { return 1.4 * m * r * r; }

}  // namespace dem
