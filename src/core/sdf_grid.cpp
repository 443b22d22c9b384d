#include "core/sdf_grid.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"

namespace molten {
namespace {

constexpr double kPi = 3.14159265358979323846;

void boundingBox(const TriangleMesh& mesh, Vec3& lo, Vec3& hi) {
  lo = Vec3{{1e300, 1e300, 1e300}};
  hi = Vec3{{-1e300, -1e300, -1e300}};
  for (const Vec3& v : mesh.vertices)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], v[k]);
      hi[k] = std::max(hi[k], v[k]);
    }
}

/// Trilinear weights of x in the grid: base node and fractions.
struct Trilinear {
  int i[3];
  double f[3];
};

Trilinear locate(const Vec3& c, const Vec3& origin, double voxel, const std::array<int, 3>& n) {
  Trilinear t;
  for (int k = 0; k < 3; ++k) {
    const double u = (c[k] - origin[k]) / voxel;
    t.i[k] = std::min(int(std::floor(u)), n[k] - 2);
    t.f[k] = u - t.i[k];
  }
  return t;
}

}  // namespace

// Closest point by Voronoi regions of the triangle: vertex, edge or face region, decided from the
// barycentric-like dot products of p - a, p - b, p - c with the two edge vectors.
double pointTriangleDistanceSquared(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return squaredNorm(ap);  // vertex a
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return squaredNorm(bp);  // vertex b
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return squaredNorm(ap - ab * (d1 / (d1 - d3)));  // edge ab
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return squaredNorm(cp);  // vertex c
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return squaredNorm(ap - ac * (d2 / (d2 - d6)));  // edge ac
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {  // edge bc
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return squaredNorm(bp - (c - b) * t);
  }
  const double denom = va + vb + vc;  // face: barycentric (u, v, w) = (va, vb, vc) / denom
  const Vec3 q = a + ab * (vb / denom) + ac * (vc / denom);
  return squaredNorm(p - q);
}

// tan(Omega / 2) = a.(b x c) / (|a||b||c| + (a.b)|c| + (a.c)|b| + (b.c)|a|), vectors from p.
double triangleSolidAngle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ra = a - p, rb = b - p, rc = c - p;
  const double la = norm(ra), lb = norm(rb), lc = norm(rc);
  const double num = dot(ra, cross(rb, rc));
  const double den = la * lb * lc + dot(ra, rb) * lc + dot(ra, rc) * lb + dot(rb, rc) * la;
  return 2.0 * std::atan2(num, den);
}

std::array<long, 3> SdfGrid::nodeCount(const TriangleMesh& mesh, double voxel, double padding) {
  Vec3 lo, hi;
  boundingBox(mesh, lo, hi);
  std::array<long, 3> n{};
  for (int k = 0; k < 3; ++k) n[k] = long(std::ceil((hi[k] - lo[k] + 2.0 * padding) / voxel)) + 1;
  return n;
}

SdfGrid SdfGrid::fromMesh(const TriangleMesh& mesh, double voxel, double padding) {
  SdfGrid g;
  Vec3 lo, hi;
  boundingBox(mesh, lo, hi);
  const auto count = nodeCount(mesh, voxel, padding);
  g.voxel_ = voxel;
  for (int k = 0; k < 3; ++k) {
    g.n_[k] = int(count[k]);
    // Centre the grid on the box so the padding is the same on both sides.
    g.origin_[k] = 0.5 * (lo[k] + hi[k]) - 0.5 * voxel * double(count[k] - 1);
  }
  const std::size_t nodes = std::size_t(count[0]) * std::size_t(count[1]) * std::size_t(count[2]);
  g.value_.assign(nodes, 0.0f);
  parallelFor(0, nodes, [&](std::size_t idx) {
    const int i = int(idx % std::size_t(g.n_[0]));
    const int j = int(idx / std::size_t(g.n_[0]) % std::size_t(g.n_[1]));
    const int k = int(idx / (std::size_t(g.n_[0]) * std::size_t(g.n_[1])));
    const Vec3 p = g.origin_ + Vec3{{double(i), double(j), double(k)}} * voxel;
    double best = 1e300, winding = 0.0;
    for (const auto& t : mesh.triangles) {
      const Vec3& a = mesh.vertices[t[0]];
      const Vec3& b = mesh.vertices[t[1]];
      const Vec3& c = mesh.vertices[t[2]];
      best = std::min(best, pointTriangleDistanceSquared(p, a, b, c));
      winding += triangleSolidAngle(p, a, b, c);
    }
    const bool inside = std::abs(winding / (4.0 * kPi)) > 0.5;
    g.value_[idx] = float(inside ? -std::sqrt(best) : std::sqrt(best));
  }, 64);
  return g;
}

Vec3 SdfGrid::upper() const {
  return origin_ + Vec3{{double(n_[0] - 1), double(n_[1] - 1), double(n_[2] - 1)}} * voxel_;
}

Vec3 SdfGrid::clampToGrid(const Vec3& x) const {
  const Vec3 hi = upper();
  Vec3 c;
  // NaN (a diverged particle) to a node, as HeightGrid::locate does: the distance stays NaN.
  for (int k = 0; k < 3; ++k) c[k] = std::isnan(x[k]) ? origin_[k] : std::clamp(x[k], origin_[k], hi[k]);
  return c;
}

double SdfGrid::distance(const Vec3& x) const {
  const Vec3 c = clampToGrid(x);
  const Trilinear t = locate(c, origin_, voxel_, n_);
  double d = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    const int a = corner & 1, b = (corner >> 1) & 1, e = (corner >> 2) & 1;
    const double w = (a ? t.f[0] : 1 - t.f[0]) * (b ? t.f[1] : 1 - t.f[1]) * (e ? t.f[2] : 1 - t.f[2]);
    d += w * node(t.i[0] + a, t.i[1] + b, t.i[2] + e);
  }
  return d + norm(x - c);
}

Vec3 SdfGrid::gradient(const Vec3& x) const {
  const Vec3 c = clampToGrid(x);
  if (!(squaredNorm(x - c) <= 0.0)) return x - c;  // outside the box: away from it (NaN: NaN)
  const Trilinear t = locate(c, origin_, voxel_, n_);
  Vec3 g{};
  for (int corner = 0; corner < 8; ++corner) {
    const int s[3] = {corner & 1, (corner >> 1) & 1, (corner >> 2) & 1};
    const double v = node(t.i[0] + s[0], t.i[1] + s[1], t.i[2] + s[2]);
    for (int k = 0; k < 3; ++k) {
      double w = (s[k] ? 1.0 : -1.0) / voxel_;  // d/dx_k of this corner's weight
      for (int m = 0; m < 3; ++m)
        if (m != k) w *= s[m] ? t.f[m] : 1 - t.f[m];
      g[k] += w * v;
    }
  }
  return g;
}

}  // namespace molten
