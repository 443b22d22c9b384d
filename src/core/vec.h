#pragma once
// Small fixed-size vector used for 2D and 3D from the same code (dimension template parameter).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <type_traits>

namespace molten {

template <int D>
struct Vec {
  static_assert(D == 2 || D == 3, "molten supports 2D and 3D");
  double c[D] = {};

  constexpr double& operator[](int k) { return c[k]; }
  constexpr double operator[](int k) const { return c[k]; }

  constexpr Vec& operator+=(const Vec& o) { for (int k = 0; k < D; ++k) c[k] += o.c[k]; return *this; }
  constexpr Vec& operator-=(const Vec& o) { for (int k = 0; k < D; ++k) c[k] -= o.c[k]; return *this; }
  constexpr Vec& operator*=(double s) { for (int k = 0; k < D; ++k) c[k] *= s; return *this; }
  friend constexpr Vec operator+(Vec a, const Vec& b) { return a += b; }
  friend constexpr Vec operator-(Vec a, const Vec& b) { return a -= b; }
  friend constexpr Vec operator*(Vec a, double s) { return a *= s; }
  friend constexpr Vec operator*(double s, Vec a) { return a *= s; }
  friend constexpr Vec operator/(Vec a, double s) { return a *= (1.0 / s); }
  friend constexpr Vec operator-(Vec a) { for (int k = 0; k < D; ++k) a.c[k] = -a.c[k]; return a; }
  friend constexpr bool operator==(const Vec& a, const Vec& b) {
    for (int k = 0; k < D; ++k) if (a.c[k] != b.c[k]) return false;
    return true;
  }
};

using Vec2 = Vec<2>;
using Vec3 = Vec<3>;

template <int D>
constexpr double dot(const Vec<D>& a, const Vec<D>& b) {
  double s = 0.0;
  for (int k = 0; k < D; ++k) s += a.c[k] * b.c[k];
  return s;
}
template <int D> constexpr double squaredNorm(const Vec<D>& a) { return dot(a, a); }
template <int D> inline double norm(const Vec<D>& a) { return std::sqrt(dot(a, a)); }

template <int D>
inline bool isFinite(const Vec<D>& a) {
  for (int k = 0; k < D; ++k) if (!std::isfinite(a.c[k])) return false;
  return true;
}

/// Embeds a 2D or 3D vector in 3D (z = 0 for 2D), used for angular momentum and output.
template <int D>
constexpr Vec3 toVec3(const Vec<D>& a) {
  Vec3 r{};
  for (int k = 0; k < D; ++k) r.c[k] = a.c[k];
  return r;
}
/// The first D components of any indexable triple (a Vec3, a scene file's std::array): the
/// inverse of toVec3 for 2D.
template <int D, class Triple>
constexpr Vec<D> fromComponents(const Triple& a) {
  Vec<D> v{};
  for (int k = 0; k < D; ++k) v.c[k] = a[k];
  return v;
}

constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return Vec3{{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}

/// The bounding box of the points x (empty, lo > hi, without points; NaN coordinates are passed over).
template <int D>
void boundingBox(std::span<const Vec<D>> x, Vec<D>& lo, Vec<D>& hi) {
  for (int k = 0; k < D; ++k) { lo[k] = 1e300; hi[k] = -1e300; }
  for (const Vec<D>& p : x)
    for (int k = 0; k < D; ++k) { lo[k] = std::min(lo[k], p[k]); hi[k] = std::max(hi[k], p[k]); }
}

/// Whether every value (a float, a double or a Vec, every component) is finite.
template <class Range>
bool allFinite(const Range& values) {
  return std::all_of(std::begin(values), std::end(values), [](const auto& a) {
    if constexpr (std::is_floating_point_v<std::decay_t<decltype(a)>>) return std::isfinite(a);
    else return std::all_of(std::begin(a.c), std::end(a.c), [](double c) { return std::isfinite(c); });
  });
}

}  // namespace molten
