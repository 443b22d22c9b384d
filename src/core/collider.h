#pragma once
// Analytic collider shapes as signed distance functions. Distances are positive on the fluid's side
// and the normal points into the fluid; an "inside" collider is a container (fluid kept inside).
#include <algorithm>
#include <cmath>
#include <string>

#include "core/vec.h"

namespace molten {

enum class ColliderShape { Plane, Box, Sphere, Capsule };

template <int D>
struct Collider {
  std::string name;
  ColliderShape shape = ColliderShape::Plane;
  bool inside = false;    ///< true: the fluid lives inside the shape (a container)
  Vec<D> point{};         ///< plane point, box/sphere centre, capsule end A
  Vec<D> normal{};        ///< plane normal (unit, towards the fluid)
  Vec<D> halfExtents{};   ///< box half sizes, m
  Vec<D> pointB{};        ///< capsule end B
  double radius = 0.0;    ///< sphere / capsule radius, m
  Vec<D> velocity{};      ///< rigid translation velocity, m/s (moving bodies)
  double friction = 0.0;         ///< mu in [0, 1]: 0 slip, 1 no-slip (Clavet Sec. 6)
  double stickiness = 0.0;       ///< k_stick, 1/s^2
  double stickDistance = 0.0;    ///< d_stick, m

  /// Signed distance of the solid shape (positive outside the solid, before flipping for inside).
  double solidDistance(const Vec<D>& x) const;
  /// Distance on the fluid's side: positive where particles may be.
  double distance(const Vec<D>& x) const { return inside ? -solidDistance(x) : solidDistance(x); }
  /// Unit normal pointing into the fluid at x (gradient of distance()).
  Vec<D> outwardNormal(const Vec<D>& x) const;
  /// Moves the shape rigidly by dt at its velocity.
  void advance(double dt);
};

template <int D>
double Collider<D>::solidDistance(const Vec<D>& x) const {
  switch (shape) {
    case ColliderShape::Plane: return dot(x - point, normal);
    case ColliderShape::Sphere: return norm(x - point) - radius;
    case ColliderShape::Capsule: {
      const Vec<D> ab = pointB - point;
      const double t = std::clamp(dot(x - point, ab) / std::max(squaredNorm(ab), 1e-300), 0.0, 1.0);
      return norm(x - (point + ab * t)) - radius;
    }
    case ColliderShape::Box: {
      Vec<D> q;
      double outside = 0.0, inner = -1e300;
      for (int k = 0; k < D; ++k) {
        q[k] = std::abs(x[k] - point[k]) - halfExtents[k];
        outside += std::max(q[k], 0.0) * std::max(q[k], 0.0);
        inner = std::max(inner, q[k]);
      }
      return std::sqrt(outside) + std::min(inner, 0.0);
    }
  }
  return 0.0;
}

template <int D>
Vec<D> Collider<D>::outwardNormal(const Vec<D>& x) const {
  Vec<D> g{};
  switch (shape) {
    case ColliderShape::Plane: g = normal; break;
    case ColliderShape::Sphere: g = x - point; break;
    case ColliderShape::Capsule: {
      const Vec<D> ab = pointB - point;
      const double t = std::clamp(dot(x - point, ab) / std::max(squaredNorm(ab), 1e-300), 0.0, 1.0);
      g = x - (point + ab * t);
      break;
    }
    case ColliderShape::Box: {
      Vec<D> q;
      int worst = 0;
      bool out = false;
      for (int k = 0; k < D; ++k) {
        q[k] = std::abs(x[k] - point[k]) - halfExtents[k];
        if (q[k] > q[worst]) worst = k;
        out = out || q[k] > 0.0;
      }
      for (int k = 0; k < D; ++k) {
        const double s = x[k] >= point[k] ? 1.0 : -1.0;
        g[k] = out ? s * std::max(q[k], 0.0) : (k == worst ? s : 0.0);
      }
      break;
    }
  }
  const double len = norm(g);
  if (len < 1e-300) {  // on a centre or axis: any unit direction is a valid gradient
    g = Vec<D>{};
    g[D - 1] = 1.0;
  } else {
    g = g / len;
  }
  return inside ? -g : g;
}

template <int D>
void Collider<D>::advance(double dt) {
  point += velocity * dt;
  pointB += velocity * dt;
}

}  // namespace molten
