#include "scene/vent_keys.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace molten {
namespace {

void readRate(const ObjectReader& r, EmitterDesc& e) {
  const bool constant = r.has("rate"), keyed = r.has("rate_keys");
  if (constant == keyed) r.fail("rate", "give exactly one of rate (m^3/s) or rate_keys ([{\"time\": s, \"rate\": m^3/s}, ...])");
  if (constant) {
    e.rateKeys = {{0.0, r.number("rate", kPositive)}};
    return;
  }
  for (const ObjectReader& k : r.objects("rate_keys")) {
    const double t = k.number("time", kNonNegative), q = k.number("rate", kNonNegative);
    if (!e.rateKeys.empty() && !(t > e.rateKeys.back()[0])) k.fail("time", "key times must increase");
    k.finish();
    e.rateKeys.push_back({t, q});
  }
  if (e.rateKeys.empty()) r.fail("rate_keys", "needs at least one {\"time\", \"rate\"} key");
}

}  // namespace

void readVent(const ObjectReader& r, int dim, EmitterDesc& e) {
  e.kind = EmitterKind::Vent;
  e.center = r.vector("center", dim);
  e.radius = r.number("radius", kPositive);
  e.radiusB = dim == 3 ? r.number("radius_b", e.radius, kPositive) : e.radius;
  e.surface = r.string("surface", "");
  e.directionFromSurface = !e.surface.empty() && !r.has("direction");
  const Vec3d dir = e.directionFromSurface ? Vec3d{0, 0, 1} : r.vector("direction", dim);
  double len = 0.0;
  for (double v : dir) len += v * v;
  if (!(len > 1e-24)) r.fail("direction", "must not be the zero vector");
  for (int k = 0; k < 3; ++k) e.direction[k] = dir[k] / std::sqrt(len);
  if (dim == 3) e.majorAxis = r.vector("major_axis", 3, Vec3d{1, 0, 0});
  readRate(r, e);
  e.speedFromRate = !r.has("speed");
  if (!e.speedFromRate) e.speed = r.number("speed", kPositive);
  e.start = r.number("start", 0.0, kNonNegative);
  e.stop = r.number("stop", 1e30, kNonNegative);
  if (e.stop <= e.start) r.fail("stop", "must be later than start");
}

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

void checkVentSurfaces(const Scene& scene) {
  for (std::size_t i = 0; i < scene.emitters.size(); ++i) {
    const std::string& name = scene.emitters[i].surface;
    if (name.empty()) continue;
    bool found = false;
    for (const ColliderDesc& c : scene.colliders) found = found || c.name == name;
    if (!found) throw SettingsError(fmt::format("{}: emitters[{}].surface: no collider named \"{}\"", scene.file, i, name));
  }
}


}  // namespace molten
