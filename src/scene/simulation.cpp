#include "scene/simulation.h"

#include <algorithm>

namespace molten {
namespace {
constexpr long kSortInterval = 25;  // steps between spatial re-sorts of all particle arrays

template <int D>
Collider<D> makeCollider(const ColliderDesc& d) {
  Collider<D> c;
  c.name = d.name;
  c.shape = d.shape;
  c.inside = d.inside;
  c.point = sceneVector<D>(d.point);
  c.normal = sceneVector<D>(d.normal);
  c.halfExtents = sceneVector<D>(d.halfExtents);
  c.pointB = sceneVector<D>(d.pointB);
  c.velocity = sceneVector<D>(d.velocity);
  c.radius = d.radius;
  c.friction = d.friction;
  c.stickiness = d.stickiness;
  c.stickDistance = d.stickDistance;
  return c;
}

template <int D>
std::variant<ClavetModel<D>, SeedFieldHost<D>, SphModel<D>> makeModel(const Scene& scene) {
  if (scene.model == "seed_field") return SeedFieldHost<D>(scene.seedField);
  if (scene.model == "sph") return SphModel<D>(scene.sph);
  return ClavetModel<D>(scene.clavet);
}
}  // namespace

template <int D>
Simulation<D>::Simulation(const Scene& scene)
    : scene_(scene), model_(makeModel<D>(scene)), gravity_(sceneVector<D>(scene.gravity)) {
  for (const ColliderDesc& c : scene_.colliders) colliders_.push_back(makeCollider<D>(c));
  for (const EmitterDesc& e : scene_.emitters) emitters_.emplace_back(e, scene_.density);
}

template <int D>
std::size_t Simulation<D>::removeOutsideDomain() {
  if (!scene_.domain) return 0;
  const Vec<D> lo = sceneVector<D>(scene_.domain->min), hi = sceneVector<D>(scene_.domain->max);
  const auto x = particles_.positions();
  std::vector<std::uint8_t> out(x.size(), 0);
  std::size_t count = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (int k = 0; k < D; ++k)
      if (!(x[i][k] >= lo[k] && x[i][k] <= hi[k])) out[i] = 1;
    count += out[i];
  }
  if (count) particles_.removeIf(out);
  return count;
}

template <int D>
void Simulation<D>::spatialSort() {
  // All particle arrays are reordered in one place (ParticleSet::permute) by grid cell, so that
  // neighbours are close in memory.
  const double h = std::visit([](const auto& m) { return m.settings().radius; }, model_);
  sortGrid_.build(particles_.positions(), h, false);
  const auto order = sortGrid_.sortedOrder();
  particles_.permute(std::vector<std::uint32_t>(order.begin(), order.end()));
}

template <int D>
StepReport Simulation<D>::step(double dt) {
  for (Emitter<D>& e : emitters_) emittedThisFrame_ += e.emit(particles_, time_, dt);
  if (steps_ % kSortInterval == 0) spatialSort();
  StepReport report = std::visit(
      [&](auto& model) { return model.step(particles_, colliders_, gravity_, dt); }, model_);
  for (float& a : particles_.ages()) a += float(dt);
  for (Collider<D>& c : colliders_) c.advance(dt);
  removedThisFrame_ += removeOutsideDomain();
  time_ += dt;
  ++steps_;
  report.particles = particles_.size();
  return report;
}

template <int D>
FrameReport Simulation<D>::advanceFrame() {
  FrameReport f;
  emittedThisFrame_ = removedThisFrame_ = 0;
  const double dt = 1.0 / (scene_.time.fps * scene_.time.substeps);
  for (int s = 0; s < scene_.time.substeps; ++s) {
    f.last = step(dt);
    ++f.steps;
    f.maxSpeed = std::max(f.maxSpeed, f.last.maxSpeed);
    f.maxDensityError = std::max(f.maxDensityError, f.last.maxDensityError);
    f.meanDensityError = std::max(f.meanDensityError, f.last.meanDensityError);
    f.pressureIterations += f.last.pressureIterations + f.last.divergenceIterations;
    f.viscosityIterations += f.last.viscosityIterations;
    f.subSteps += f.last.subSteps;
    if (!f.last.finite) {
      f.failure = f.last.failure;
      f.finite = false;
      break;
    }
  }
  ++frame_;
  f.frame = frame_;
  f.particles = particles_.size();
  f.emitted = emittedThisFrame_;
  f.removed = removedThisFrame_;
  return f;
}

template class Simulation<2>;
template class Simulation<3>;

}  // namespace molten
