#pragma once
// Signed distance of a closed triangle mesh sampled on a regular grid (negative inside the solid),
// read back by trilinear interpolation. Built from the mesh with an exact point-triangle distance
// and the sign of the generalised winding number (Jacobson et al. 2013, "Robust inside-outside
// segmentation using generalized winding numbers"), which stays right at edges and vertices where
// a nearest-face normal is ambiguous, and for small cracks in the mesh.
#include <array>
#include <cstdint>
#include <vector>

#include "core/vec.h"

namespace molten {

struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

/// Squared distance from p to the closest point of triangle (a, b, c), exact for any p.
double pointTriangleDistanceSquared(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);
/// Signed solid angle of triangle (a, b, c) seen from p (Van Oosterom & Strackee 1983), in
/// [-2 pi, 2 pi]; positive when the triangle winds counter-clockwise seen from p.
double triangleSolidAngle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

class SdfGrid {
 public:
  SdfGrid() = default;
  /// Samples the mesh's signed distance at the nodes of a grid of spacing `voxel` covering the
  /// mesh's bounding box grown by `padding` (m) on every side. Parallel over nodes.
  static SdfGrid fromMesh(const TriangleMesh& mesh, double voxel, double padding);
  /// Number of nodes fromMesh would use (to refuse oversize grids before building them).
  static std::array<long, 3> nodeCount(const TriangleMesh& mesh, double voxel, double padding);

  /// Trilinear signed distance; outside the grid, the distance to the grid box is added.
  double distance(const Vec3& x) const;
  /// Gradient of distance() (not normalised): trilinear within the grid, radial outside.
  Vec3 gradient(const Vec3& x) const;

  double node(int i, int j, int k) const {
    return value_[(std::size_t(k) * std::size_t(n_[1]) + std::size_t(j)) * std::size_t(n_[0]) + std::size_t(i)];
  }
  const Vec3& origin() const { return origin_; }
  double voxel() const { return voxel_; }
  std::array<int, 3> size() const { return n_; }
  Vec3 upper() const;

 private:
  Vec3 clampToGrid(const Vec3& x) const;
  Vec3 origin_{};
  double voxel_ = 1.0;
  std::array<int, 3> n_{0, 0, 0};
  std::vector<float> value_;
};

}  // namespace molten
