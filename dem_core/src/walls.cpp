#include "dem_core/walls.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace dem {

ClosestPoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                       const Vec3& c) {
  // Voronoi-region walk (Ericson, Real-Time Collision Detection, 5.1.5).
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {a, Feature::vertex, 0};
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return {b, Feature::vertex, 1};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
    return {a + (d1 / (d1 - d3)) * ab, Feature::edge, 0};
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return {c, Feature::vertex, 2};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
    return {a + (d2 / (d2 - d6)) * ac, Feature::edge, 2};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return {b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b), Feature::edge, 1};
  const double denom = 1.0 / (va + vb + vc);
  return {a + ab * (vb * denom) + ac * (vc * denom), Feature::face, 0};
}

TriangleMesh::TriangleMesh(std::vector<Vec3> vertices,
                           std::vector<std::array<int, 3>> triangles)
    : verts_(std::move(vertices)), tris_(std::move(triangles)) {
  std::map<std::pair<int, int>, int> edge_ids;
  for (const auto& t : tris_) {
    std::array<int, 3> e{};
    for (int k = 0; k < 3; ++k) {
      if (t[k] < 0 || t[k] >= static_cast<int>(verts_.size()))
        throw std::invalid_argument("triangle mesh: vertex index out of range");
      const auto key = std::minmax(t[k], t[(k + 1) % 3]);
      e[k] = edge_ids.emplace(key, static_cast<int>(edge_ids.size())).first->second;
    }
    tri_edges_.push_back(e);
    const Vec3 nrm = (verts_[t[1]] - verts_[t[0]]).cross(verts_[t[2]] - verts_[t[0]]);
    if (nrm.norm() == 0.0) throw std::invalid_argument("triangle mesh: degenerate triangle");
    tri_normal_.push_back(nrm.normalized());
  }
}

void TriangleMesh::prepare(double reach) {
  if (tris_.empty()) return;
  Vec3 lo = verts_[0], hi = verts_[0];
  double longest = 0.0;
  for (const auto& t : tris_)
    for (int k = 0; k < 3; ++k) {
      lo = lo.cwiseMin(verts_[t[k]]);
      hi = hi.cwiseMax(verts_[t[k]]);
      longest = std::max(longest, (verts_[t[k]] - verts_[t[(k + 1) % 3]]).norm());
    }
  lo.array() -= reach;
  hi.array() += reach;
  // Bins about as large as a triangle plus the reach keep each list short.
  bin_ = std::max(2.0 * reach, 0.5 * longest);
  const double max_bins = std::max<double>(64.0, 64.0 * static_cast<double>(tris_.size()));
  while (((hi - lo) / bin_).array().ceil().prod() > max_bins) bin_ *= 1.5;
  lo_ = lo;
  for (int d = 0; d < 3; ++d)
    nbin_[d] = static_cast<Index>(std::ceil((hi[d] - lo[d]) / bin_)) + 1;
  std::vector<std::vector<Index>> bins(nbin_[0] * nbin_[1] * nbin_[2]);
  for (Index t = 0; t < n_triangles(); ++t) {
    Vec3 tlo = verts_[tris_[t][0]], thi = tlo;
    for (int k = 1; k < 3; ++k) {
      tlo = tlo.cwiseMin(verts_[tris_[t][k]]);
      thi = thi.cwiseMax(verts_[tris_[t][k]]);
    }
    std::array<Index, 3> a, b;
    for (int d = 0; d < 3; ++d) {
      a[d] = std::max<Index>(0, static_cast<Index>((tlo[d] - reach - lo_[d]) / bin_));
      b[d] = std::min<Index>(nbin_[d] - 1,
                             static_cast<Index>((thi[d] + reach - lo_[d]) / bin_));
    }
    for (Index z = a[2]; z <= b[2]; ++z)
      for (Index y = a[1]; y <= b[1]; ++y)
        for (Index x = a[0]; x <= b[0]; ++x)
          bins[(z * nbin_[1] + y) * nbin_[0] + x].push_back(t);
  }
  bin_start_.assign(1, 0);
  bin_items_.clear();
  for (const auto& b : bins) {
    bin_items_.insert(bin_items_.end(), b.begin(), b.end());
    bin_start_.push_back(static_cast<Index>(bin_items_.size()));
  }
}

int TriangleMesh::feature_id(const Candidate& c) const {
  if (c.cp.feature == Feature::edge) return tri_edges_[c.tri][c.cp.local];
  return tris_[c.tri][c.cp.local];  // vertex
}

bool TriangleMesh::covered(const Candidate& c, const std::vector<Candidate>& kept) const {
  const int fid = feature_id(c);
  for (const Candidate& k : kept) {
    if (k.cp.feature == Feature::face) {
      const auto& t = tris_[k.tri];
      const auto& e = tri_edges_[k.tri];
      if (c.cp.feature == Feature::edge ? (e[0] == fid || e[1] == fid || e[2] == fid)
                                        : (t[0] == fid || t[1] == fid || t[2] == fid))
        return true;
      // A seam point lying in the plane of a touched face adds nothing new.
      const double off = tri_normal_[k.tri].dot(c.cp.point - verts_[t[0]]);
      if (std::abs(off) <= 1e-9 * bin_) return true;
    } else if (k.cp.feature == c.cp.feature && feature_id(k) == fid) {
      return true;  // the same edge or vertex reached through another triangle
    } else if (c.cp.feature == Feature::vertex && k.cp.feature == Feature::edge) {
      const auto& t = tris_[k.tri];
      const int l = k.cp.local;
      if (t[l] == fid || t[(l + 1) % 3] == fid) return true;
    }
  }
  return false;
}

Index TriangleMesh::bin_of(const Vec3& x) const {
  if (bin_start_.empty()) return -1;
  std::array<Index, 3> b;
  for (int d = 0; d < 3; ++d) {
    const double s = (x[d] - lo_[d]) / bin_;
    if (s < 0.0 || s >= static_cast<double>(nbin_[d])) return -1;
    b[d] = static_cast<Index>(s);
  }
  return (b[2] * nbin_[1] + b[1]) * nbin_[0] + b[0];
}

bool TriangleMesh::near(const Vec3& x) const {
  const Index bin = bin_of(x);
  return bin >= 0 && bin_start_[bin + 1] > bin_start_[bin];
}

void TriangleMesh::contacts(const Vec3& x, double r, std::int64_t base_key,
                            std::vector<WallContact>& out) const {
  const Index bin = bin_of(x);
  if (bin < 0) return;
  scratch_.clear();
  for (Index k = bin_start_[bin]; k < bin_start_[bin + 1]; ++k) {
    const int t = static_cast<int>(bin_items_[k]);
    const auto& v = tris_[t];
    const ClosestPoint cp = closest_point_on_triangle(x, verts_[v[0]], verts_[v[1]], verts_[v[2]]);
    const double d2 = (x - cp.point).squaredNorm();
    if (d2 < r * r) scratch_.push_back({t, cp, d2});
  }
  if (scratch_.empty()) return;
  // Faces first, then edges, then vertices; nearest first within each kind.
  std::sort(scratch_.begin(), scratch_.end(), [](const Candidate& a, const Candidate& b) {
    return a.cp.feature != b.cp.feature ? a.cp.feature < b.cp.feature : a.dist2 < b.dist2;
  });
  kept_.clear();
  for (const Candidate& c : scratch_)
    if (c.cp.feature == Feature::face || !covered(c, kept_)) kept_.push_back(c);
  for (const Candidate& c : kept_) {
    const double dist = std::sqrt(c.dist2);
    // A centre exactly on the surface has no direction of its own: use the face normal.
    Vec3 n = dist > 1e-12 * r ? Vec3((x - c.cp.point) / dist) : tri_normal_[c.tri];
    out.push_back({n, r - dist, base_key + c.tri});
  }
}

}  // namespace dem
