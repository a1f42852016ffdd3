#pragma once
// Which gas cell holds each particle: incremental tracking on an unstructured mesh of
// linear tetrahedra or trilinear hexahedra (dolfinx's vertex ordering), so that a
// coupling step costs a containment test per particle, not a tree search.
#include "dem_core/particles.hpp"
#include <array>
#include <cstdint>
#include <vector>

namespace dem {

class CellLocator {
 public:
  /// `cells` holds 4 (tetrahedra) or 8 (hexahedra, lexicographic corners) vertex
  /// indices per cell, row by row.
  CellLocator(std::vector<Vec3> vertices, std::vector<std::int64_t> cells, int corners);

  /// Reference coordinates of x in `cell`: barycentric (lambda_1..3) for a
  /// tetrahedron, trilinear xi in [0, 1]^3 for a hexahedron.
  Vec3 reference(Index cell, const Vec3& x) const;
  bool contains(Index cell, const Vec3& x, double tol = 1e-10) const;
  /// The cell holding x, starting from `guess` (its vertex neighbours next, then a
  /// walk towards x); -1 if x is outside the mesh. `walked` tells whether the guess
  /// and its neighbours were not enough.
  Index locate(const Vec3& x, Index guess, bool* walked = nullptr) const;
  /// Updates cells[i] for every point (-1: outside); returns how many walked.
  Index track(const Eigen::Ref<const Mat3X>& x, Eigen::Ref<Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>> cells) const;

  /// Linear (tetrahedron) or trilinear (hexahedron) shape functions of the cell's
  /// corners at x: non-negative inside the cell and summing to one.
  void shape(Index cell, const Vec3& x, double* n) const;
  /// Gradients of the shape functions at x, as the columns of a 3 x corners matrix.
  void shape_gradients(Index cell, const Vec3& x, double* dn) const;

  /// Particle -> field: adds value[i] * N_a(x_i) to nodal[vertex a] for every point
  /// with a cell >= 0. The shape functions partition unity, so the total deposited
  /// equals the total of the values (to round-off). Returns the points skipped.
  Index deposit(const Eigen::Ref<const Mat3X>& x,
                const Eigen::Ref<const Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>>& cells,
                const Eigen::Ref<const Eigen::VectorXd>& value,
                Eigen::Ref<Eigen::VectorXd> nodal) const;
  /// Field -> particle: out[:, i] = sum_a N_a(x_i) nodal[:, vertex a] (rows are
  /// components); NaN for points without a cell.
  void interpolate(const Eigen::Ref<const Mat3X>& x,
                   const Eigen::Ref<const Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>>& cells,
                   const Eigen::Ref<const Eigen::MatrixXd>& nodal,
                   Eigen::Ref<Eigen::MatrixXd> out) const;
  /// Gradient of a scalar nodal field at the points (3 x n); NaN without a cell.
  void gradient(const Eigen::Ref<const Mat3X>& x,
                const Eigen::Ref<const Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>>& cells,
                const Eigen::Ref<const Eigen::VectorXd>& nodal, Eigen::Ref<Mat3X> out) const;

  Index n_cells() const { return n_cells_; }
  Index n_vertices() const { return static_cast<Index>(verts_.size()); }
  int corners() const { return corners_; }

 private:
  Vec3 corner(Index c, int k) const { return verts_[cells_[c * corners_ + k]]; }
  Index search(const Vec3& x, Index start) const;

  std::vector<Vec3> verts_;
  std::vector<std::int64_t> cells_;
  int corners_;
  Index n_cells_;
  std::vector<Index> nbr_start_, nbr_;       // cells sharing a vertex (CSR)
  std::vector<Eigen::Matrix3d> inv_jac_;     // affine cells: x -> reference
  std::vector<std::uint8_t> affine_;
  std::vector<Vec3> centroid_;
};

}  // namespace dem
