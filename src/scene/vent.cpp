#include "scene/vent.h"

#include <algorithm>

namespace molten {

double ventRate(const EmitterDesc& e, double t) {
  if (t < e.start || t >= e.stop || e.rateKeys.empty()) return 0.0;
  const auto& k = e.rateKeys;
  if (t <= k.front()[0]) return k.front()[1];
  if (t >= k.back()[0]) return k.back()[1];
  const auto next = std::upper_bound(k.begin(), k.end(), t, [](double x, const auto& key) { return x < key[0]; });
  const auto& a = *(next - 1);
  const auto& b = *next;
  return a[1] + (b[1] - a[1]) * (t - a[0]) / (b[0] - a[0]);
}

double ventArea(const EmitterDesc& e, int dim) {
  return dim == 3 ? 3.14159265358979323846 * e.radius * e.radiusB : 2.0 * e.radius;
}

double ventSpeed(const EmitterDesc& e, int dim, double t) {
  return e.speedFromRate ? ventRate(e, t) / ventArea(e, dim) : e.speed;
}

bool insideVentOutline(const EmitterDesc& e, double s, double w) {
  const double a = s / e.radius, b = w / e.radiusB;
  return a * a + b * b <= 1.0 + 1e-12;
}

}  // namespace molten
