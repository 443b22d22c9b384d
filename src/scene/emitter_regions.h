#pragma once
// The regions of fill emitters (box, sphere, cylinder) as geometry of their description: the
// runtime fill (sim/emitters.cpp) and the particle budget (scene/budget.cpp) read the same shapes.
#include <algorithm>
#include <cmath>

#include "core/vec.h"
#include "scene/scene.h"

namespace molten {

/// Axis-aligned bounds of a fill region (box, sphere or cylinder).
template <int D>
void fillBounds(const EmitterDesc& e, Vec<D>& lo, Vec<D>& hi) {
  for (int k = 0; k < D; ++k) {
    if (e.kind == EmitterKind::Box) {
      lo[k] = e.min[k];
      hi[k] = e.max[k];
    } else if (e.kind == EmitterKind::Sphere) {
      lo[k] = e.center[k] - e.radius;
      hi[k] = e.center[k] + e.radius;
    } else {  // cylinder: both end discs, each reaching r sqrt(1 - a_k^2) across axis k
      const double top = e.center[k] + e.height * e.axis[k];
      const double across = e.radius * std::sqrt(std::max(0.0, 1.0 - e.axis[k] * e.axis[k]));
      lo[k] = std::min(e.center[k], top) - across;
      hi[k] = std::max(e.center[k], top) + across;
    }
  }
}

/// Whether a lattice point lies in the fill region (bounds already hold for a box).
template <int D>
bool insideFill(const EmitterDesc& e, const Vec<D>& y) {
  const Vec<D> rel = y - fromComponents<D>(e.center);
  if (e.kind == EmitterKind::Sphere) return squaredNorm(rel) <= e.radius * e.radius;
  if (e.kind != EmitterKind::Cylinder) return true;
  const Vec<D> axis = fromComponents<D>(e.axis);
  const double along = dot(rel, axis);
  return along >= 0.0 && along <= e.height && squaredNorm(rel - axis * along) <= e.radius * e.radius;
}

}  // namespace molten
