#pragma once
// Spheres as a struct of arrays: one contiguous array per quantity, so the force loop
// streams through memory and Python sees each array as a numpy view without a copy.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace dem {

using Vec3 = Eigen::Vector3d;
using Mat3X = Eigen::Matrix<double, 3, Eigen::Dynamic>;
using Index = Eigen::Index;

/// The particle state went non-finite (NaN or inf): the run is unstable.
struct Unstable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Column (entry) k of the first order.size() becomes old column (entry) order[k]: a
/// permutation applied in place, so the array keeps its storage (and views of it).
inline void permute_leading(Mat3X& a, const std::vector<Index>& order) {
  const Index n = static_cast<Index>(order.size());
  Mat3X cols(3, n);
  for (Index k = 0; k < n; ++k) cols.col(k) = a.col(order[static_cast<std::size_t>(k)]);
  a.leftCols(n) = cols;
}
inline void permute_leading(Eigen::VectorXd& a, const std::vector<Index>& order) {
  const Index n = static_cast<Index>(order.size());
  Eigen::VectorXd values(n);
  for (Index k = 0; k < n; ++k) values[k] = a[order[static_cast<std::size_t>(k)]];
  a.head(n) = values;
}

/// Rows [0, n_owned) are particles this rank integrates; rows [n_owned, size()) are
/// ghosts, read-only copies of neighbours owned elsewhere (none in a serial run).
/// `id` is global and stable: history and output key on it, never on the row.
struct Particles {
  Mat3X x, v, omega, force, torque;
  Eigen::VectorXd radius, density, mass, inv_mass, inv_inertia;
  std::vector<std::int64_t> id;
  std::vector<std::int32_t> material;  ///< row of the material table

  Index n_owned = 0;
  std::int64_t next_id = 0;

  Index size() const { return radius.size(); }

  /// Append owned spheres (solid, I = 2/5 m r^2), or ghosts (after every owned row),
  /// returns the first new row.
  /// `ids` (optional, one per sphere) keeps the global ids of spheres that existed
  /// before (restart, hand-over from another rank); otherwise new ids are drawn.
  /// `materials` (optional, one per sphere) indexes the material table (default 0).
  Index add(const Eigen::Ref<const Mat3X>& pos, const Eigen::Ref<const Mat3X>& vel,
            const Eigen::Ref<const Eigen::VectorXd>& rad,
            const Eigen::Ref<const Eigen::VectorXd>& rho,
            const std::vector<std::int64_t>* ids = nullptr, bool ghosts = false,
            const std::vector<std::int32_t>* materials = nullptr);

  /// Keep the rows with keep[i] != 0, in order (owned rows stay before ghosts).
  void compact(const std::vector<char>& keep);
  /// Owned row k becomes old owned row order[k] (a permutation of [0, n_owned)); the
  /// ghosts stay. The arrays keep their storage, so views of them stay valid.
  void permute_owned(const std::vector<Index>& order);
};

}  // namespace dem
