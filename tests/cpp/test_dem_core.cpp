// C++ unit tests of dem_core (run by ctest). Each check names its reference.
#include "dem_core/contact/damping.hpp"
#include "dem_core/contact/materials.hpp"
#include "dem_core/neighbor_list.hpp"
#include "dem_core/system.hpp"
#include "dem_core/walls.hpp"

#include <cmath>
#include <cstdio>
#include <random>
#include <set>

namespace {
int failures = 0;
void check(bool ok, const char* what, double got = 0.0, double want = 0.0) {
  std::printf("%s %s (got %.12g, want %.12g)\n", ok ? "ok  " : "FAIL", what, got, want);
  if (!ok) ++failures;
}
bool close(double a, double b, double rel) { return std::abs(a - b) <= rel * std::abs(b); }
}  // namespace

int main() {
  using namespace dem;
  // Tolerances: closed forms compared with closed forms are round-off (1e-14, 1e-12 for
  // the e -> zeta -> e round trip through a root find); the others say why below.
  // Undamped limit: e = 1, duration pi sqrt(m/k) (harmonic half period).
  check(restitution_for_damping_ratio(0.0) == 1.0, "zeta=0 gives e=1", 1.0, 1.0);
  check(close(contact_duration(2.0, 8.0, 0.0), M_PI * 0.5, 1e-14), "undamped duration",
        contact_duration(2.0, 8.0, 0.0), M_PI * 0.5);
  // Critical damping: e = exp(-2) from the closed form (t = 2/b).
  check(close(restitution_for_damping_ratio(1.0), std::exp(-2.0), 1e-14), "critical e",
        restitution_for_damping_ratio(1.0), std::exp(-2.0));
  // e(zeta) is continuous across zeta = 1 (its branches there differ by O(1e-9) x de/dzeta,
  // so 1e-6) and inverts to round-off.
  check(close(restitution_for_damping_ratio(1.0 - 1e-9), restitution_for_damping_ratio(1.0 + 1e-9), 1e-6),
        "e continuous at zeta=1");
  for (double e : {0.05, 0.1, 0.5, 0.9, 0.999}) {
    const double z = damping_ratio_for_restitution(e);
    check(close(restitution_for_damping_ratio(z), e, 1e-12), "e -> zeta -> e round trip",
          restitution_for_damping_ratio(z), e);
  }

  // Closest point on a triangle: one point per Voronoi region.
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  auto cp = closest_point_on_triangle(Vec3(0.2, 0.2, 1), a, b, c);
  check(cp.feature == Feature::face && (cp.point - Vec3(0.2, 0.2, 0)).norm() < 1e-15, "face region");
  cp = closest_point_on_triangle(Vec3(0.5, -1, 0.3), a, b, c);
  check(cp.feature == Feature::edge && cp.local == 0 && (cp.point - Vec3(0.5, 0, 0)).norm() < 1e-15,
        "edge region");
  cp = closest_point_on_triangle(Vec3(2, 2, 0), a, b, c);
  check(cp.feature == Feature::edge && cp.local == 1 && (cp.point - Vec3(0.5, 0.5, 0)).norm() < 1e-15,
        "hypotenuse region");
  cp = closest_point_on_triangle(Vec3(-1, -1, 0), a, b, c);
  check(cp.feature == Feature::vertex && cp.local == 0, "vertex region");

  // Neighbour list equals the brute-force pair set within r_i + r_j + skin.
  {
    Particles p;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.0, 0.1), ur(0.002, 0.005);
    const Index n = 800;
    Mat3X x(3, n), v = Mat3X::Zero(3, n);
    Eigen::VectorXd r(n), rho = Eigen::VectorXd::Constant(n, 1000.0);
    for (Index i = 0; i < n; ++i) {
      x.col(i) = Vec3(u(rng), u(rng), u(rng));
      r[i] = ur(rng);
    }
    p.add(x, v, r, rho);
    NeighborList nl(0.001);
    nl.build(p);
    std::set<std::pair<Index, Index>> got, want;
    for (Index i = 0; i < n; ++i)
      for (Index k = nl.row_begin(i); k < nl.row_end(i); ++k) got.insert({i, nl.partner(k)});
    for (Index i = 0; i < n; ++i)
      for (Index j = i + 1; j < n; ++j)
        if ((x.col(i) - x.col(j)).norm() < r[i] + r[j] + 0.001) want.insert({i, j});
    check(got == want, "neighbour list equals brute force", double(got.size()), double(want.size()));
  }

  // Head-on collision of two equal spheres, e = 0.5, mu = 0: relative speed ratio. At
  // dt = t_c/2000 the contact-onset error is at most 0.42 (dt/t_c)/e = 4.2e-4: bound 1e-3.
  {
    ContactSettings cpar;
    cpar.materials[0].stiffness = 1e4;
    cpar.materials[0].restitution = 0.5;
    cpar.materials[0].friction = 0.0;
    const double rad = 0.003, rho = 1000.0;
    const double m = rho * 4.0 / 3.0 * M_PI * rad * rad * rad;
    const double tc = contact_duration(0.5 * m, 1e4, damping_ratio_for_restitution(0.5));
    DemSystem sys(cpar, Vec3::Zero(), tc / 2000.0, 0.0005);
    Mat3X x(3, 2), v(3, 2);
    x << -0.00301, 0.00301, 0, 0, 0, 0;
    v << 0.1, -0.1, 0, 0, 0, 0;
    sys.add_particles(x, v, Eigen::Vector2d(rad, rad), Eigen::Vector2d(rho, rho));
    sys.step(static_cast<Index>(2.0 * tc / sys.dt()) + 4000);
    const double e = (sys.particles().v(0, 1) - sys.particles().v(0, 0)) / 0.2;
    check(close(e, 0.5, 1e-3), "two-sphere restitution (no-attraction law)", e, 0.5);
  }
  std::printf("%d failure(s)\n", failures);
  return failures == 0 ? 0 : 1;
}
