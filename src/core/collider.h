#pragma once
// Analytic collider shapes as signed distance functions. Distances are positive on the fluid's side
// and the normal points into the fluid; an "inside" collider is a container (fluid kept inside).
// Sampled shapes (a mesh's signed distance grid, a terrain height grid) and keyframed rigid motion
// are documented in docs/colliders.md.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "core/collider_motion.h"
#include "core/height_grid.h"
#include "core/sdf_grid.h"
#include "core/vec.h"

namespace molten {

enum class ColliderShape { Plane, Box, Sphere, Capsule, Mesh, Heightfield };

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
  std::shared_ptr<const SdfGrid> mesh;        ///< Mesh (3D): the solid's signed distance, at rest
  std::shared_ptr<const HeightGrid> terrain;  ///< Heightfield (3D): ground z = h(x, y), solid below
  /// Heat-sink temperature, K (NaN: none). Stored for the thermal layer; collisions ignore it.
  double temperature = std::numeric_limits<double>::quiet_NaN();
  ColliderMotion motion;         ///< keyframed pose (collider_motion.h)
  Vec3 angularVelocity{};        ///< rad/s about motion.worldPivot() (keyframed bodies)

  /// Signed distance of the solid shape (positive outside the solid, before flipping for inside).
  double solidDistance(const Vec<D>& x) const { return localSolidDistance(toLocal(x)); }
  /// The same in the shape's rest (scene) coordinates.
  double localSolidDistance(const Vec<D>& x) const;
  /// Unnormalised gradient of localSolidDistance.
  Vec<D> localSolidGradient(const Vec<D>& x) const;
  /// Distance on the fluid's side: positive where particles may be.
  double distance(const Vec<D>& x) const { return inside ? -solidDistance(x) : solidDistance(x); }
  /// Unit normal pointing into the fluid at x (gradient of distance()).
  Vec<D> outwardNormal(const Vec<D>& x) const;
  /// Velocity of the body's material point at x (translation plus rotation about the pivot), m/s.
  Vec<D> velocityAt(const Vec<D>& x) const;
  /// The body moves during the run: a constant velocity or keyframes.
  bool movesDuringRun() const { return velocity != Vec<D>{} || !motion.keys.empty(); }
  /// The body neither moves nor turns over the present step.
  bool stillNow() const { return velocity == Vec<D>{} && (motion.keys.empty() || angularVelocity == Vec3{}); }
  /// Moves the shape by dt: to its keyframed pose at the new time (setting velocity and
  /// angularVelocity from the change over dt), else rigidly at its constant velocity.
  void advance(double dt);

 private:
  Vec<D> toLocal(const Vec<D>& x) const;
};

template <int D>
Vec<D> Collider<D>::toLocal(const Vec<D>& x) const {
  if (!motion.moved) return x;
  return fromComponents<D>(motion.localFromWorld(toVec3(x)));
}

/// Terrain distance below the surface z = h(x, y): (z - h) n_z, exact for a plane and first order
/// in the curvature; normal (-h_x, -h_y, 1) / |.|.
inline double heightfieldDistance(const HeightGrid& g, const Vec3& x) {
  const auto s = g.slope(x[0], x[1]);
  return (x[2] - g.height(x[0], x[1])) / std::sqrt(1.0 + s[0] * s[0] + s[1] * s[1]);
}

template <int D>
double Collider<D>::localSolidDistance(const Vec<D>& x) const {
  switch (shape) {
    case ColliderShape::Mesh:
      if constexpr (D == 3) return mesh->distance(x);
      return 0.0;  // 3D only (the scene parser refuses it in 2D)
    case ColliderShape::Heightfield:
      if constexpr (D == 3) return heightfieldDistance(*terrain, x);
      return 0.0;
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
Vec<D> Collider<D>::localSolidGradient(const Vec<D>& x) const {
  Vec<D> g{};
  switch (shape) {
    case ColliderShape::Mesh:
      if constexpr (D == 3) g = mesh->gradient(x);
      break;
    case ColliderShape::Heightfield:
      if constexpr (D == 3) {
        const auto s = terrain->slope(x[0], x[1]);
        g = Vec3{{-s[0], -s[1], 1.0}};
      }
      break;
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
  return g;
}

template <int D>
Vec<D> Collider<D>::outwardNormal(const Vec<D>& x) const {
  Vec<D> g = localSolidGradient(toLocal(x));
  const double len = norm(g);
  if (len < 1e-300) {  // on a centre or axis: any unit direction is a valid gradient
    g = Vec<D>{};
    g[D - 1] = 1.0;
  } else {
    g = g / len;
  }
  if (motion.moved) g = fromComponents<D>(apply(motion.pose.rotation, toVec3(g)));
  return inside ? -g : g;
}

template <int D>
Vec<D> Collider<D>::velocityAt(const Vec<D>& x) const {
  if (motion.keys.empty()) return velocity;
  return velocity + fromComponents<D>(cross(angularVelocity, toVec3(x) - motion.worldPivot()));
}

template <int D>
void Collider<D>::advance(double dt) {
  if (motion.keys.empty()) {
    point += velocity * dt;
    pointB += velocity * dt;
    if (shape == ColliderShape::Mesh || shape == ColliderShape::Heightfield) {
      motion.pose.translation += toVec3(velocity * dt);  // sampled shapes move by their pose
      motion.moved = motion.moved || squaredNorm(velocity) > 0.0;
    }
    return;
  }
  const RigidPose next = poseAt(motion.keys, motion.clock + dt);
  if (dt > 0.0) {  // the body's motion over this step, as velocities (pivot and rotation)
    velocity = fromComponents<D>((next.translation - motion.pose.translation) / dt);
    angularVelocity = rotationVector(multiply(next.rotation, transposed(motion.pose.rotation))) / dt;
  }
  motion.pose = next;
  motion.clock += dt;
  motion.moved = true;
}

/// The collision projection both solvers share (Clavet 2005 Sec. 6; SPH's leak guard): a point
/// more than `tolerance` inside the body's surface offset by `margin` is moved onto that offset
/// surface along the outward normal, which is returned; a point outside is left and nothing returned.
template <int D>
std::optional<Vec<D>> pushOut(const Collider<D>& body, Vec<D>& x, double margin, double tolerance = 0.0) {
  const double d = body.distance(x) - margin;
  if (d >= -tolerance) return std::nullopt;
  const Vec<D> N = body.outwardNormal(x);
  x -= N * d;
  return N;
}

}  // namespace molten
