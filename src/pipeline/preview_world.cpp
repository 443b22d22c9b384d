#include "pipeline/preview_world.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string_view>

#include "render/camera.h"

#include "sim/simulation.h"

namespace molten {
namespace {

template <int D>
std::vector<Collider<D>> restColliders(const Scene& scene) {
  // The simulation is the one place that turns collider descriptions into posed bodies; before
  // its first step it holds them at t = 0. Building it emits nothing.
  const Simulation<D> sim(scene);
  return {sim.colliders().begin(), sim.colliders().end()};
}

/// Where material can be: emitters, tanks and the kill box (m).
std::optional<Bounds> materialBounds(const Scene& scene) {
  std::optional<Bounds> all;
  const auto add = [&all](const Vec3d& lo, const Vec3d& hi) {
    const Bounds b{Vec3{{lo[0], lo[1], lo[2]}}, Vec3{{hi[0], hi[1], hi[2]}}};
    all = all ? unite(*all, b) : b;
  };
  const auto around = [&add](const Vec3d& c, double r) { add({c[0] - r, c[1] - r, c[2] - r}, {c[0] + r, c[1] + r, c[2] + r}); };
  for (const EmitterDesc& e : scene.emitters) {
    if (e.kind == EmitterKind::Box) add(e.min, e.max);
    else around(e.center, e.radius);
    if (e.kind == EmitterKind::Cylinder)
      around({e.center[0] + e.height * e.axis[0], e.center[1] + e.height * e.axis[1], e.center[2] + e.height * e.axis[2]},
             e.radius);
  }
  for (const ColliderDesc& c : scene.colliders)
    if (c.shape == ColliderShape::Box && c.inside)
      add({c.point[0] - c.halfExtents[0], c.point[1] - c.halfExtents[1], c.point[2] - c.halfExtents[2]},
          {c.point[0] + c.halfExtents[0], c.point[1] + c.halfExtents[1], c.point[2] + c.halfExtents[2]});
  if (scene.domain) add(scene.domain->min, scene.domain->max);
  return all;
}

double speedScale(const Scene& scene) {
  double fastest = 0.0;
  for (const EmitterDesc& e : scene.emitters)
    fastest = std::max({fastest, e.speed, std::hypot(e.velocity[0], e.velocity[1], e.velocity[2])});
  const double g = std::hypot(scene.gravity[0], scene.gravity[1], scene.gravity[2]);
  const auto box = materialBounds(scene);
  if (g > 0.0 && box) {
    // Free fall through the material's extent along gravity: v = sqrt(2 g H).
    const Vec3 e = box->extent();
    const double height =
        (std::abs(e[0] * scene.gravity[0]) + std::abs(e[1] * scene.gravity[1]) + std::abs(e[2] * scene.gravity[2])) / g;
    fastest = std::max(fastest, std::sqrt(2.0 * g * height));
  }
  return fastest > 0.0 ? fastest : 1.0;  // m/s: a still scene with nothing to scale by
}

}  // namespace

ValueRange physicalRange(const Scene& scene, ColorAttribute attribute) {
  switch (attribute) {
    case ColorAttribute::Age: return {0.0, scene.time.frames / scene.time.fps};
    case ColorAttribute::Speed: return {0.0, speedScale(scene)};
    case ColorAttribute::Temperature: {
      if (!scene.thermal) return kIncandescenceSpan;
      double hottest = scene.thermal->material.eruptionTemperature;
      for (const EmitterDesc& e : scene.emitters) hottest = std::max(hottest, e.temperature.value_or(0.0));
      return {scene.thermal->surface.ambientTemperature, hottest};
    }
  }
  return {};
}

double sceneSolidus(const Scene& scene) { return scene.thermal ? scene.thermal->material.solidusTemperature : 0.0; }

World sceneWorld(const Scene& scene) {
  if (scene.dimension == 2) return World({}, restColliders<2>(scene));
  return World(restColliders<3>(scene), {});
}

double frameTime(const ParticleFrame& frame, int number, double fps) {
  constexpr std::string_view kPrefix = "time ";
  for (const std::string& c : frame.comments) {
    if (c.rfind(kPrefix, 0) != 0) continue;
    double t = 0.0;
    const char* begin = c.data() + kPrefix.size();
    const auto [end, ec] = std::from_chars(begin, c.data() + c.size(), t);
    if (ec == std::errc() && end == c.data() + c.size()) return t;
  }
  return number / fps;
}

}  // namespace molten
