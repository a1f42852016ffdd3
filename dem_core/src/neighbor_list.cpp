#include "dem_core/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace dem {

bool NeighborList::stale(const Mat3X& x, Index n) const {
  if (!built_for(n)) return true;
  const double limit2 = 0.25 * skin_ * skin_;
  for (Index i = 0; i < n; ++i)
    if ((x.col(i) - x_at_build_.col(i)).squaredNorm() > limit2) return true;
  return false;
}

void NeighborList::build(const Particles& p) {
  const Index n = p.size();
  if (n > std::numeric_limits<std::int32_t>::max())
    throw std::length_error("neighbour list: more than 2^31 particles on one rank");
  start_.assign(n + 1, 0);
  j_.clear();
  x_at_build_ = p.x;
  if (n == 0) return;

  // Cells no smaller than the largest cut-off, so every partner is in the 27 around.
  double rmax = 0.0;
  Vec3 lo = p.x.col(0), hi = lo;
  for (Index i = 0; i < n; ++i) {  // plain loops: GCC 12 warns inside Eigen's AVX-512 min/max
    if (!p.x.col(i).allFinite())  // would make the grid's extent NaN
      throw Unstable("neighbour list: particle id " + std::to_string(p.id[i]) +
                              " has a NaN or inf position; the run went unstable");
    rmax = std::max(rmax, p.radius[i]);
    lo = lo.cwiseMin(p.x.col(i));
    hi = hi.cwiseMax(p.x.col(i));
  }
  double cell = 2.0 * rmax + skin_;
  const Vec3 extent = (hi - lo).cwiseMax(cell);
  // A stray particle far away must not blow up the grid: cap cells at ~4 per particle.
  const double max_cells = std::max<double>(64.0, 4.0 * n);
  while ((extent / cell).array().ceil().prod() > max_cells) cell *= 1.5;
  std::array<Index, 3> nc;
  for (int d = 0; d < 3; ++d) nc[d] = static_cast<Index>(std::ceil(extent[d] / cell)) + 1;
  const double inv = 1.0 / cell;
  auto coord = [&](const Vec3& xi, int d) {
    return std::min<Index>(nc[d] - 1, static_cast<Index>((xi[d] - lo[d]) * inv));
  };

  // counting sort of particles into cells
  const Index ncell = nc[0] * nc[1] * nc[2];
  cell_of_.resize(n);
  cell_start_.assign(ncell + 1, 0);
  cell_items_.resize(n);
  for (Index i = 0; i < n; ++i) {
    const Vec3 xi = p.x.col(i);
    cell_of_[i] = (coord(xi, 2) * nc[1] + coord(xi, 1)) * nc[0] + coord(xi, 0);
    ++cell_start_[cell_of_[i] + 1];
  }
  for (Index c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  {
    std::vector<Index> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (Index i = 0; i < n; ++i) cell_items_[fill[cell_of_[i]]++] = i;
  }

  j_.reserve(static_cast<std::size_t>(8 * n));
  // Ghost rows (after the owned ones) get no row of their own: a ghost-ghost pair is
  // its owners' business, an owned-ghost pair lives in the owned row.
  // raw pointers: the compiler cannot hoist loads through Eigen members and vectors
  const double* X = p.x.data();
  const double* R = p.radius.data();
  const Index* items = cell_items_.data();
  const Index* first = cell_start_.data();
  for (Index i = 0; i < p.n_owned; ++i) {
    const Vec3 xi = p.x.col(i);
    const double ri = R[i] + skin_;
    const Index cx = coord(xi, 0), cy = coord(xi, 1), cz = coord(xi, 2);
    const Index x_lo = std::max<Index>(cx - 1, 0), x_hi = std::min(cx + 1, nc[0] - 1);
    const std::size_t row = j_.size();
    for (Index z = std::max<Index>(cz - 1, 0); z <= std::min(cz + 1, nc[2] - 1); ++z)
      for (Index y = std::max<Index>(cy - 1, 0); y <= std::min(cy + 1, nc[1] - 1); ++y) {
        // the three cells along x are consecutive: one run of items
        const Index c = (z * nc[1] + y) * nc[0];
        for (Index k = first[c + x_lo], end = first[c + x_hi + 1]; k < end; ++k) {
          const Index j = items[k];
          if (j <= i) continue;
          const double dx = xi[0] - X[3 * j], dy = xi[1] - X[3 * j + 1], dz = xi[2] - X[3 * j + 2];
          const double cut = ri + R[j];
          if (dx * dx + dy * dy + dz * dz < cut * cut) j_.push_back(static_cast<std::int32_t>(j));
        }
      }
    // Sorted rows give forward memory access and let carry_over merge rows linearly.
    std::sort(j_.begin() + static_cast<std::ptrdiff_t>(row), j_.end());
    start_[i + 1] = static_cast<Index>(j_.size());
  }
  for (Index i = p.n_owned; i < n; ++i) start_[i + 1] = start_[i];
}

void NeighborList::release() { *this = NeighborList(skin_); }

std::size_t NeighborList::memory_bytes() const {
  return sizeof(Index) * (start_.capacity() + cell_of_.capacity() + cell_start_.capacity() +
                          cell_items_.capacity()) +
         sizeof(std::int32_t) * j_.capacity() +
         sizeof(double) * static_cast<std::size_t>(x_at_build_.size());
}

void NeighborList::carry_over(const NeighborList& old, const Eigen::MatrixXd& old_data,
                              Eigen::MatrixXd& data) const {
  data.setZero(old_data.rows(), n_pairs());
  const Index rows = std::min<Index>(static_cast<Index>(start_.size()) - 1,
                                     static_cast<Index>(old.start_.size()) - 1);
  for (Index i = 0; i < rows; ++i) {
    Index a = old.start_[i];
    const Index a_end = old.start_[i + 1];
    for (Index k = start_[i]; k < start_[i + 1] && a < a_end; ++k) {
      while (a < a_end && old.j_[a] < j_[k]) ++a;
      if (a < a_end && old.j_[a] == j_[k]) data.col(k) = old_data.col(a);
    }
  }
}

std::vector<char> points_near(const Mat3X& a, const Mat3X& b, double cut) {
  std::vector<char> near(static_cast<std::size_t>(a.cols()), 0);
  if (b.cols() == 0 || a.cols() == 0) return near;
  if (!(cut > 0.0)) throw std::invalid_argument("points_near: cut must be > 0");
  const Vec3 lo = b.rowwise().minCoeff().array() - cut, hi = b.rowwise().maxCoeff().array() + cut;
  std::array<Index, 3> nc;
  double cell = cut;
  while (((hi - lo) / cell).array().ceil().prod() > 4.0 * static_cast<double>(b.cols()) + 64.0)
    cell *= 1.5;
  for (int d = 0; d < 3; ++d) nc[d] = static_cast<Index>(std::ceil((hi[d] - lo[d]) / cell)) + 1;
  const auto coord = [&](double x, int d) {
    return std::clamp<Index>(static_cast<Index>((x - lo[d]) / cell), 0, nc[d] - 1);
  };
  std::vector<Index> start(static_cast<std::size_t>(nc[0] * nc[1] * nc[2] + 1), 0), item(b.cols());
  std::vector<Index> key(b.cols());
  for (Index j = 0; j < b.cols(); ++j) {
    key[j] = (coord(b(2, j), 2) * nc[1] + coord(b(1, j), 1)) * nc[0] + coord(b(0, j), 0);
    ++start[static_cast<std::size_t>(key[j] + 1)];
  }
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  std::vector<Index> fill(start.begin(), start.end() - 1);
  for (Index j = 0; j < b.cols(); ++j) item[fill[static_cast<std::size_t>(key[j])]++] = j;
  const double cut2 = cut * cut;
  for (Index i = 0; i < a.cols(); ++i) {
    const Vec3 x = a.col(i);
    if ((x.array() < lo.array()).any() || (x.array() > hi.array()).any()) continue;
    const Index cx = coord(x[0], 0), cy = coord(x[1], 1), cz = coord(x[2], 2);
    bool found = false;
    for (Index z = std::max<Index>(cz - 1, 0); z <= std::min(cz + 1, nc[2] - 1) && !found; ++z)
      for (Index y = std::max<Index>(cy - 1, 0); y <= std::min(cy + 1, nc[1] - 1) && !found; ++y)
        for (Index xx = std::max<Index>(cx - 1, 0); xx <= std::min(cx + 1, nc[0] - 1) && !found; ++xx) {
          const std::size_t c = static_cast<std::size_t>((z * nc[1] + y) * nc[0] + xx);
          for (Index k = start[c]; k < start[c + 1] && !found; ++k)
            found = (x - b.col(item[k])).squaredNorm() < cut2;
        }
    near[static_cast<std::size_t>(i)] = found;
  }
  return near;
}

}  // namespace dem
