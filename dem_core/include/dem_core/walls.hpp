#pragma once
// Particle walls: infinite planes and triangle surfaces (any mesh gmsh can make).
// Walls are static; each contact uses the particle-particle law with m_eff = m.
#include "dem_core/particles.hpp"
#include <array>
#include <cstdint>
#include <vector>

namespace dem {

/// One wall contact of one sphere: unit normal from the wall to the centre, overlap,
/// and a key that names the contact for its tangential history.
struct WallContact {
  Vec3 normal;
  double overlap;
  std::int64_t key;
};

struct PlaneWall {
  Vec3 point;
  Vec3 normal;  ///< unit, pointing into the region the particles occupy
};

/// Closest feature of a triangle to a point.
enum class Feature : std::uint8_t { face, edge, vertex };

struct ClosestPoint {
  Vec3 point;
  Feature feature;
  int local;  ///< edge k joins corners k and (k+1)%3; vertex k is corner k
};

/// Closest point on triangle (a, b, c) to p, with the feature it lies on.
ClosestPoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                       const Vec3& c);

/// A triangulated surface with a bin grid for lookup. A sphere touching several
/// triangles gets one contact per touched *surface patch*: a contact on an edge or a
/// vertex is dropped when a face contact of the same sphere already covers it (shares
/// the feature or lies in the face's plane), so flat and convex seams add no force.
class TriangleMesh {
 public:
  TriangleMesh(std::vector<Vec3> vertices, std::vector<std::array<int, 3>> triangles);

  /// Prepare the bin grid for spheres of radius up to `reach`.
  void prepare(double reach);
  /// Appends the contacts of sphere (x, r) to `out`; keys are base_key + triangle.
  void contacts(const Vec3& x, double r, std::int64_t base_key,
                std::vector<WallContact>& out) const;
  Index n_triangles() const { return static_cast<Index>(tris_.size()); }
  /// False when no triangle can be within the prepared reach of x.
  bool near(const Vec3& x) const;

 private:
  struct Candidate {
    int tri;
    ClosestPoint cp;
    double dist2;
  };
  bool covered(const Candidate& c, const std::vector<Candidate>& kept) const;
  Index bin_of(const Vec3& x) const;  // -1 outside the grid
  int feature_id(const Candidate& c) const;

  std::vector<Vec3> verts_;
  std::vector<std::array<int, 3>> tris_;
  std::vector<std::array<int, 3>> tri_edges_;  // global edge ids, edge k = (k, k+1)
  std::vector<Vec3> tri_normal_;
  // bins
  Vec3 lo_ = Vec3::Zero();
  double bin_ = 0.0;
  std::array<Index, 3> nbin_{0, 0, 0};
  std::vector<Index> bin_start_, bin_items_;
  mutable std::vector<Candidate> scratch_, kept_;
};

}  // namespace dem
