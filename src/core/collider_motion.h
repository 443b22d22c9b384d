#pragma once
// Keyframed rigid motion of a collider: translation and rotation (Euler degrees, see rotation.h)
// at key times, linearly interpolated, held constant before the first and after the last key.
// The collider's shape is given in scene coordinates at rest; the pose maps it to the world:
// x_world = R (x_local - pivot) + pivot + translation.
#include <span>
#include <vector>

#include "core/rotation.h"
#include "core/vec.h"

namespace molten {

struct ColliderKey {
  double time = 0.0;        ///< s, keys strictly increasing
  Vec3 translate{};         ///< m
  Vec3 rotateDegrees{};     ///< Euler angles about x, y, z (fixed axes), degrees
};

struct RigidPose {
  Rot3 rotation{};
  Vec3 translation{};
};

/// Pose at time t (linear in translation and Euler angles between keys).
RigidPose poseAt(std::span<const ColliderKey> keys, double t);

struct ColliderMotion {
  std::vector<ColliderKey> keys;  ///< empty: the collider moves only at its constant velocity
  Vec3 pivot{};                   ///< rotation centre in scene coordinates, m
  RigidPose pose{};               ///< worldFromLocal now
  bool moved = false;             ///< pose differs from the identity (worldFromLocal is not a no-op)
  double clock = 0.0;             ///< s, time of the current pose

  Vec3 worldFromLocal(const Vec3& x) const {
    return apply(pose.rotation, x - pivot) + pivot + pose.translation;
  }
  Vec3 localFromWorld(const Vec3& x) const {
    return applyTransposed(pose.rotation, x - pivot - pose.translation) + pivot;
  }
  /// World position of the pivot (the centre that the angular velocity turns about).
  Vec3 worldPivot() const { return pivot + pose.translation; }
};

}  // namespace molten
