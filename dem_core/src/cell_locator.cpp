#include "dem_core/cell_locator.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace dem {

namespace {
// Trilinear map of a hexahedron with lexicographic corners k = i + 2 j + 4 l.
Vec3 trilinear(const std::array<Vec3, 8>& c, const Vec3& xi, Eigen::Matrix3d* jac) {
  Vec3 x = Vec3::Zero();
  if (jac) jac->setZero();
  for (int k = 0; k < 8; ++k) {
    const int b[3] = {k & 1, (k >> 1) & 1, (k >> 2) & 1};
    double n[3], dn[3];
    for (int d = 0; d < 3; ++d) {
      n[d] = b[d] ? xi[d] : 1.0 - xi[d];
      dn[d] = b[d] ? 1.0 : -1.0;
    }
    x += n[0] * n[1] * n[2] * c[k];
    if (jac) {
      jac->col(0) += dn[0] * n[1] * n[2] * c[k];
      jac->col(1) += n[0] * dn[1] * n[2] * c[k];
      jac->col(2) += n[0] * n[1] * dn[2] * c[k];
    }
  }
  return x;
}
}  // namespace

CellLocator::CellLocator(std::vector<Vec3> vertices, std::vector<std::int64_t> cells,
                         int corners)
    : verts_(std::move(vertices)), cells_(std::move(cells)), corners_(corners) {
  if (corners_ != 4 && corners_ != 8)
    throw std::invalid_argument("CellLocator: cells must be tetrahedra (4) or hexahedra (8)");
  if (cells_.size() % static_cast<std::size_t>(corners_) != 0)
    throw std::invalid_argument("CellLocator: cell array length is not a multiple of corners");
  n_cells_ = static_cast<Index>(cells_.size()) / corners_;
  for (const auto v : cells_)
    if (v < 0 || v >= static_cast<std::int64_t>(verts_.size()))
      throw std::invalid_argument("CellLocator: vertex index out of range");
  // vertex -> cells, then cell -> cells sharing a vertex
  std::vector<Index> vstart(verts_.size() + 1, 0), vcells(cells_.size());
  for (const auto v : cells_) ++vstart[static_cast<std::size_t>(v) + 1];
  for (std::size_t v = 0; v < verts_.size(); ++v) vstart[v + 1] += vstart[v];
  {
    std::vector<Index> fill(vstart.begin(), vstart.end() - 1);
    for (Index c = 0; c < n_cells_; ++c)
      for (int k = 0; k < corners_; ++k) vcells[fill[cells_[c * corners_ + k]]++] = c;
  }
  nbr_start_.assign(1, 0);
  std::vector<Index> row;
  for (Index c = 0; c < n_cells_; ++c) {
    row.clear();
    for (int k = 0; k < corners_; ++k) {
      const auto v = cells_[c * corners_ + k];
      row.insert(row.end(), vcells.begin() + vstart[v], vcells.begin() + vstart[v + 1]);
    }
    std::sort(row.begin(), row.end());
    row.erase(std::unique(row.begin(), row.end()), row.end());
    row.erase(std::remove(row.begin(), row.end(), c), row.end());
    nbr_.insert(nbr_.end(), row.begin(), row.end());
    nbr_start_.push_back(static_cast<Index>(nbr_.size()));
  }
  // Affine cells (all tetrahedra, parallelepiped hexahedra) get their inverse map.
  inv_jac_.resize(n_cells_);
  affine_.assign(n_cells_, 0);
  centroid_.resize(n_cells_);
  for (Index c = 0; c < n_cells_; ++c) {
    Vec3 mid = Vec3::Zero();
    for (int k = 0; k < corners_; ++k) mid += corner(c, k);
    centroid_[c] = mid / corners_;
    const Vec3 o = corner(c, 0);
    Eigen::Matrix3d j;
    j.col(0) = corner(c, 1) - o;
    j.col(1) = corner(c, 2) - o;
    j.col(2) = corners_ == 4 ? Vec3(corner(c, 3) - o) : Vec3(corner(c, 4) - o);
    if (std::abs(j.determinant()) <= 0.0) throw std::invalid_argument("CellLocator: degenerate cell");
    bool affine = true;
    if (corners_ == 8) {
      const double scale = j.norm();
      for (int k = 0; k < 8 && affine; ++k) {
        const Vec3 xi(k & 1, (k >> 1) & 1, (k >> 2) & 1);
        affine = (o + j * xi - corner(c, k)).norm() <= 1e-12 * scale;
      }
    }
    affine_[c] = affine;
    inv_jac_[c] = j.inverse();
  }
}

Vec3 CellLocator::reference(Index c, const Vec3& x) const {
  if (affine_[c]) return inv_jac_[c] * (x - corner(c, 0));
  std::array<Vec3, 8> cn;
  for (int k = 0; k < 8; ++k) cn[k] = corner(c, k);
  Vec3 xi = inv_jac_[c] * (x - cn[0]);  // the affine guess, then Newton
  Eigen::Matrix3d jac;
  for (int it = 0; it < 20; ++it) {
    const Vec3 r = trilinear(cn, xi, &jac) - x;
    const Vec3 step = jac.partialPivLu().solve(r);
    xi -= step;
    if (step.norm() < 1e-14) break;
  }
  return xi;
}

bool CellLocator::contains(Index c, const Vec3& x, double tol) const {
  const Vec3 r = reference(c, x);
  if (corners_ == 4) return r.minCoeff() >= -tol && r.sum() <= 1.0 + tol;
  return r.minCoeff() >= -tol && r.maxCoeff() <= 1.0 + tol;
}

Index CellLocator::search(const Vec3& x, Index start) const {
  // Walk: from the current cell to the neighbour whose centroid is nearest x, while
  // that gets closer; then scan everything (x left the mesh, or a concave detour).
  Index c = start;
  double best = (centroid_[c] - x).squaredNorm();
  for (int hop = 0; hop < 1000; ++hop) {
    if (contains(c, x)) return c;
    Index next = -1;
    for (Index k = nbr_start_[c]; k < nbr_start_[c + 1]; ++k) {
      const Index n = nbr_[k];
      if (contains(n, x)) return n;
      const double d = (centroid_[n] - x).squaredNorm();
      if (d < best) {
        best = d;
        next = n;
      }
    }
    if (next < 0) break;
    c = next;
  }
  for (Index k = 0; k < n_cells_; ++k)
    if (contains(k, x)) return k;
  return -1;
}

Index CellLocator::locate(const Vec3& x, Index guess, bool* walked) const {
  if (walked) *walked = false;
  if (guess < 0 || guess >= n_cells_) guess = 0;
  if (contains(guess, x)) return guess;
  for (Index k = nbr_start_[guess]; k < nbr_start_[guess + 1]; ++k)
    if (contains(nbr_[k], x)) return nbr_[k];
  if (walked) *walked = true;
  return search(x, guess);
}

void CellLocator::shape(Index c, const Vec3& x, double* n) const {
  const Vec3 r = reference(c, x);
  if (corners_ == 4) {
    n[0] = 1.0 - r.sum();
    for (int k = 0; k < 3; ++k) n[k + 1] = r[k];
    return;
  }
  for (int k = 0; k < 8; ++k)
    n[k] = ((k & 1) ? r[0] : 1.0 - r[0]) * ((k & 2) ? r[1] : 1.0 - r[1]) *
           ((k & 4) ? r[2] : 1.0 - r[2]);
}

void CellLocator::shape_gradients(Index c, const Vec3& x, double* dn) const {
  Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic>> g(dn, 3, corners_);
  if (corners_ == 4) {
    // reference gradients (-1,-1,-1), e1, e2, e3 mapped by J^-T
    const Eigen::Matrix3d jt = inv_jac_[c].transpose();
    g.col(0) = -jt.rowwise().sum();
    g.rightCols(3) = jt;
    return;
  }
  const Vec3 r = reference(c, x);
  std::array<Vec3, 8> cn;
  for (int k = 0; k < 8; ++k) cn[k] = corner(c, k);
  Eigen::Matrix3d jac;
  trilinear(cn, r, &jac);
  const Eigen::Matrix3d jt = jac.inverse().transpose();
  for (int k = 0; k < 8; ++k) {
    const double n0 = (k & 1) ? r[0] : 1.0 - r[0], d0 = (k & 1) ? 1.0 : -1.0;
    const double n1 = (k & 2) ? r[1] : 1.0 - r[1], d1 = (k & 2) ? 1.0 : -1.0;
    const double n2 = (k & 4) ? r[2] : 1.0 - r[2], d2 = (k & 4) ? 1.0 : -1.0;
    g.col(k) = jt * Vec3(d0 * n1 * n2, n0 * d1 * n2, n0 * n1 * d2);
  }
}

Index CellLocator::deposit(const Eigen::Ref<const Mat3X>& x,
                           const Eigen::Ref<const Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>>& cells,
                           const Eigen::Ref<const Eigen::VectorXd>& value,
                           Eigen::Ref<Eigen::VectorXd> nodal) const {
  if (cells.size() != x.cols() || value.size() != x.cols() || nodal.size() != n_vertices())
    throw std::invalid_argument("deposit: one cell and value per point, one entry per vertex");
  Index skipped = 0;
  double n[8];
  for (Index i = 0; i < x.cols(); ++i) {
    const Index c = cells[i];
    if (c < 0 || c >= n_cells_) {
      ++skipped;
      continue;
    }
    shape(c, x.col(i), n);
    for (int k = 0; k < corners_; ++k) nodal[cells_[c * corners_ + k]] += value[i] * n[k];
  }
  return skipped;
}

void CellLocator::interpolate(const Eigen::Ref<const Mat3X>& x,
                              const Eigen::Ref<const Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>>& cells,
                              const Eigen::Ref<const Eigen::MatrixXd>& nodal,
                              Eigen::Ref<Eigen::MatrixXd> out) const {
  if (cells.size() != x.cols() || nodal.cols() != n_vertices() || out.cols() != x.cols() ||
      out.rows() != nodal.rows())
    throw std::invalid_argument("interpolate: shapes of points, cells, nodal values and output differ");
  double n[8];
  for (Index i = 0; i < x.cols(); ++i) {
    const Index c = cells[i];
    if (c < 0 || c >= n_cells_) {
      out.col(i).setConstant(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    shape(c, x.col(i), n);
    out.col(i).setZero();
    for (int k = 0; k < corners_; ++k) out.col(i) += n[k] * nodal.col(cells_[c * corners_ + k]);
  }
}

void CellLocator::gradient(const Eigen::Ref<const Mat3X>& x,
                           const Eigen::Ref<const Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>>& cells,
                           const Eigen::Ref<const Eigen::VectorXd>& nodal, Eigen::Ref<Mat3X> out) const {
  if (cells.size() != x.cols() || nodal.size() != n_vertices() || out.cols() != x.cols())
    throw std::invalid_argument("gradient: shapes of points, cells, nodal values and output differ");
  double dn[24];
  for (Index i = 0; i < x.cols(); ++i) {
    const Index c = cells[i];
    if (c < 0 || c >= n_cells_) {
      out.col(i).setConstant(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    shape_gradients(c, x.col(i), dn);
    Vec3 g = Vec3::Zero();
    for (int k = 0; k < corners_; ++k)
      g += nodal[cells_[c * corners_ + k]] * Vec3(dn[3 * k], dn[3 * k + 1], dn[3 * k + 2]);
    out.col(i) = g;
  }
}

Index CellLocator::track(const Eigen::Ref<const Mat3X>& x,
                         Eigen::Ref<Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>> cells) const {
  if (cells.size() != x.cols()) throw std::invalid_argument("track: one cell per point");
  Index walks = 0;
  bool walked = false;
  for (Index i = 0; i < x.cols(); ++i) {
    cells[i] = locate(x.col(i), cells[i], &walked);
    walks += walked;
  }
  return walks;
}

}  // namespace dem
