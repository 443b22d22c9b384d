#include "core/collider_motion.h"

#include <algorithm>

namespace molten {

RigidPose poseAt(std::span<const ColliderKey> keys, double t) {
  RigidPose pose;
  if (keys.empty()) return pose;
  Vec3 translate = keys.front().translate, degrees = keys.front().rotateDegrees;
  if (t >= keys.back().time) {
    translate = keys.back().translate;
    degrees = keys.back().rotateDegrees;
  } else if (t > keys.front().time) {
    const auto next = std::upper_bound(keys.begin(), keys.end(), t,
                                       [](double time, const ColliderKey& k) { return time < k.time; });
    const ColliderKey& b = *next;
    const ColliderKey& a = *(next - 1);
    const double s = (t - a.time) / (b.time - a.time);
    translate = a.translate + (b.translate - a.translate) * s;
    degrees = a.rotateDegrees + (b.rotateDegrees - a.rotateDegrees) * s;
  }
  pose.rotation = rotationFromEulerDegrees(degrees);
  pose.translation = translate;
  return pose;
}

}  // namespace molten
