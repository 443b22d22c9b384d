#include "pipeline/preview_world.h"

#include <charconv>
#include <string_view>

#include "scene/simulation.h"

namespace molten {
namespace {

template <int D>
std::vector<Collider<D>> restColliders(const Scene& scene) {
  // The simulation is the one place that turns collider descriptions into posed bodies; before
  // its first step it holds them at t = 0. Building it emits nothing.
  const Simulation<D> sim(scene);
  return {sim.colliders().begin(), sim.colliders().end()};
}

}  // namespace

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
