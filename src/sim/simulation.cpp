#include "sim/simulation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include <fmt/format.h>

#include "core/parallel.h"
#include "scene/vent.h"

namespace molten {
namespace {
constexpr long kSortInterval = 25;  // steps between spatial re-sorts of all particle arrays

template <int D>
Collider<D> makeCollider(const ColliderDesc& d) {
  Collider<D> c;
  c.name = d.name;
  c.shape = d.shape;
  c.inside = d.inside;
  c.point = fromComponents<D>(d.point);
  c.normal = fromComponents<D>(d.normal);
  c.halfExtents = fromComponents<D>(d.halfExtents);
  c.pointB = fromComponents<D>(d.pointB);
  c.velocity = fromComponents<D>(d.velocity);
  c.radius = d.radius;
  c.friction = d.friction;
  c.stickiness = d.stickiness;
  c.stickDistance = d.stickDistance;
  c.mesh = d.mesh;
  c.terrain = d.terrain;
  c.temperature = d.temperature.value_or(std::numeric_limits<double>::quiet_NaN());
  c.motion.keys = d.keys;
  c.motion.pivot = Vec3{{d.pivot[0], d.pivot[1], d.pivot[2]}};
  if (!c.motion.keys.empty()) c.advance(0.0);  // the pose at t = 0
  return c;
}

template <int D>
std::optional<ThermalStage<D>> makeThermal(const Scene& scene) {
  if (!scene.thermal) return std::nullopt;
  ThermalSettings settings = *scene.thermal;
  for (std::size_t c = 0; c < scene.colliders.size(); ++c)
    if (scene.colliders[c].temperature) settings.colliders.push_back({c, *scene.colliders[c].temperature});
  // Conduction spans the model's own neighbourhood (the SPH support, Clavet's h, the seed's 2 r).
  return ThermalStage<D>(settings, scene.particleSpacing, interactionRadius(scene.model));
}

template <int D>
using Model = std::variant<ClavetModel<D>, SeedFieldHost<D>, SphModel<D>>;

template <int D>
Model<D> makeModel(const Scene& scene) {
  return std::visit([](const auto& settings) -> Model<D> {
    using S = std::decay_t<decltype(settings)>;
    if constexpr (std::is_same_v<S, SeedFieldSettings>) return SeedFieldHost<D>(settings);
    else if constexpr (std::is_same_v<S, SphSettings>) return SphModel<D>(settings);
    else return ClavetModel<D>(settings);
  }, scene.model);
}
}  // namespace

template <int D>
Simulation<D>::Simulation(const Scene& scene)
    : scene_(scene), model_(makeModel<D>(scene)), thermal_(makeThermal<D>(scene)),
      gravity_(fromComponents<D>(scene.gravity)) {
  particles_.keepPreviousPositions(modelUsesPreviousPositions());
  if (thermal_) thermal_->attach(particles_);
  for (const ColliderDesc& c : scene_.colliders) colliders_.push_back(makeCollider<D>(c));
  for (EmitterDesc& e : scene_.emitters) placeVentOnSurface<D>(e, colliders_);  // scene/vent.h
  for (const EmitterDesc& e : scene_.emitters) emitters_.emplace_back(e, scene_.density, float(emitters_.size() + 1));
}

template <int D>
std::vector<std::string> Simulation<D>::sceneWarnings() const {
  std::vector<std::string> out;
  for (std::size_t e = 0; e < emitters_.size(); ++e) {
    const std::vector<std::size_t> inside = emitters_[e].pointsInsideSolids(colliders_);
    for (std::size_t c = 0; c < inside.size(); ++c)
      if (inside[c] > 0)
        out.push_back(fmt::format("{}: emitters[{}] ('{}'): {} fill points lie inside collider '{}' and are left out",
                                  scene_.file, e, emitters_[e].desc().name, inside[c], scene_.colliders[c].name));
    // A nozzle asked for more than its opening passes falls behind all run (the shortfall the
    // progress line names); said before the run, with the figures to change.
    const Emitter<D>& em = emitters_[e];
    const double capacity = em.nozzleCapacity(), cell = std::pow(em.desc().spacing, D);
    if (em.desc().kind == EmitterKind::Nozzle && em.particleRate() > capacity * (1.0 + 1e-9))
      out.push_back(fmt::format("{}: emitters[{}] ('{}'): asks {:.4g} m^{}/s, more than the nozzle passes at speed {:.4g} m/s "
                                "({:.4g} m^{}/s: {} particles a layer, a layer each spacing / speed): its jet leaves packed "
                                "denser than the fluid, or falls behind; raise speed or radius, or lower the rate",
                                scene_.file, e, em.desc().name, em.particleRate() * cell, D, em.desc().speed,
                                capacity * cell, D, em.layerSize()));
  }
  // Clavet's steps are fixed: a relaxation that overshoots is said before the run, with the
  // sub-steps that bring its gain down (it goes as dt^2).
  if (const auto* clavet = std::get_if<ClavetSettings>(&scene_.model)) {
    const double dt = 1.0 / (scene_.time.fps * scene_.time.substeps);
    const double gain = relaxationGain(*clavet, latticeNearDensity(D, scene_.particleSpacing, clavet->radius), dt);
    if (gain > kClavetGainLimit)
      out.push_back(fmt::format("{}: model.stiffness, model.near_stiffness: the density relaxation's gain dt^2 (2 k rho0 + "
                                "3 k_near rho_near0) / h is {:.3g} at dt = {:.4g} s (time.fps x time.substeps), above "
                                "{}: it overshoots where the flow compresses, and the run may diverge; use time.substeps >= {} "
                                "or lower the stiffness",
                                scene_.file, gain, dt, kClavetGainLimit,
                                int(std::ceil(scene_.time.substeps * std::sqrt(gain / kClavetGainLimit)))));
  }
  return out;
}

template <int D>
std::size_t Simulation<D>::removeOutsideDomain() {
  if (!scene_.domain) return 0;
  const Vec<D> lo = fromComponents<D>(scene_.domain->min), hi = fromComponents<D>(scene_.domain->max);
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
  // neighbours are close in memory; solid and inlet particles last for models that treat them as walls.
  const double h = std::visit([](const auto& m) { return m.settings().radius; }, model_);
  sortGrid_.build(particles_.positions(), h, 0);
  std::vector<std::uint32_t> order(sortGrid_.sortedOrder().begin(), sortGrid_.sortedOrder().end());
  std::visit([&](const auto& model) {
    if constexpr (requires { model.prescribedLast(); })
      if (model.prescribedLast()) movePrescribedLast(particles_, order);
  }, model_);
  const std::uint64_t before = particles_.layoutVersion();
  particles_.permute(order);
  std::visit([&](auto& model) {
    if constexpr (requires { model.permuted(order, before, before); })
      model.permuted(order, before, particles_.layoutVersion());
  }, model_);
}

template <int D>
StepReport Simulation<D>::step(double dt) {
  for (Emitter<D>& e : emitters_) {
    const std::size_t before = particles_.size();
    emittedThisFrame_ += e.emit(particles_, time_, dt, colliders_);
    if (thermal_)  // thermal: emission temperature (default: the material's eruption temperature)
      thermal_->initialise(particles_, before,
                           e.desc().temperature.value_or(thermal_->settings().material.eruptionTemperature));
  }
  const long sortInterval = std::visit([](const auto& model) {
    if constexpr (requires { model.sortInterval(); }) return model.sortInterval();
    else return kSortInterval;
  }, model_);
  if (steps_ % sortInterval == 0) spatialSort();
  // Bodies move first: the step's collisions are resolved against their pose at time + dt, so no
  // particle is left inside a body that moved onto it during the step.
  for (Collider<D>& c : colliders_) c.advance(dt);
  if (thermal_) thermal_->beforeModelStep(particles_);
  StepReport report = std::visit(
      [&](auto& model) { return model.step(particles_, colliders_, gravity_, dt); }, model_);
  if (thermal_) {
    thermalReport_ = thermal_->afterModelStep(particles_, colliders_, dt);
    if (!thermalReport_.failure.empty() && report.finite) {  // refused: stop as a divergence does
      failure_ = thermalReport_.failure;
      report.failure = failure_.c_str();
      report.finite = false;
    }
  }
  for (float& a : particles_.ages()) a += float(dt);
  removedThisFrame_ += removeOutsideDomain();
  time_ += dt;
  ++steps_;
  report.particles = particles_.size();
  checkFinite(report);
  return report;
}

// Nothing non-finite may reach a cache: a NaN in any particle array (temperature, viscosity, ...)
// stops the run as a divergence does, naming the array.
template <int D>
void Simulation<D>::checkFinite(StepReport& report) {
  if (!report.finite) return;
  const NonFiniteReport bad = findNonFinite(particles_);
  if (!bad) return;
  failure_ = fmt::format("non-finite {} in {} of {} particles", bad.attribute, bad.count, particles_.size());
  report.failure = failure_.c_str();
  report.finite = false;
}

void FrameReport::add(const StepReport& step) {
  last = step;
  ++steps;
  maxSpeed = std::max(maxSpeed, step.maxSpeed);
  maxDensityError = std::max(maxDensityError, step.maxDensityError);
  neighborBuilds += step.neighborBuilds;
  meanDensityError = std::max(meanDensityError, step.meanDensityError);
  pressureIterations += step.pressureIterations + step.divergenceIterations;
  divergenceIterations += step.divergenceIterations;
  viscosityIterations += step.viscosityIterations;
  subSteps += step.subSteps;
  minDt = steps == 1 ? step.dt : std::min(minDt, step.dt);
  viscosityResidual = std::max(viscosityResidual, step.viscosityResidual);
  densityResidual = std::max(densityResidual, step.pressureResidual);
  if (!step.finite) {
    failure = step.failure;
    finite = false;
  }
}

nlohmann::json frameReportJson(const FrameReport& f) {
  return {{"frame", f.frame}, {"steps", f.steps}, {"particles", f.particles}, {"emitted", f.emitted},
          {"removed", f.removed}, {"max_speed", f.maxSpeed}, {"mean_neighbors", f.last.meanNeighbors},
          {"max_density_error", f.maxDensityError}, {"mean_density_error", f.meanDensityError},
          {"pressure_iterations", f.pressureIterations}, {"divergence_iterations", f.divergenceIterations},
          {"viscosity_iterations", f.viscosityIterations}, {"sub_steps", f.subSteps}, {"min_dt", f.minDt},
          {"viscosity_residual", f.viscosityResidual}, {"density_residual", f.densityResidual},
          {"neighbor_builds", f.neighborBuilds}, {"finite", f.finite}};
}

template <int D>
FrameReport Simulation<D>::advanceFrame() {
  FrameReport f;
  emittedThisFrame_ = removedThisFrame_ = 0;
  std::visit([](auto& model) {
    if constexpr (requires { model.invalidateNeighbors(); }) model.invalidateNeighbors();
  }, model_);
  const double dt = 1.0 / (scene_.time.fps * scene_.time.substeps);
  for (int s = 0; s < scene_.time.substeps; ++s) {
    f.add(step(dt));
    if (!f.finite) break;
  }
  ++frame_;
  f.frame = frame_;
  f.particles = particles_.size();
  f.emitted = emittedThisFrame_;
  f.removed = removedThisFrame_;
  return f;
}

namespace {
/// Where a flow starts: a vent's or nozzle's centre, a box's middle, a sphere's centre, a cylinder's base.
Vec3d emitterAnchor(const EmitterDesc& e) {
  if (e.kind != EmitterKind::Box) return e.center;
  Vec3d mid;
  for (int k = 0; k < 3; ++k) mid[k] = 0.5 * (e.min[k] + e.max[k]);
  return mid;
}
}  // namespace

template <int D>
FlowReport Simulation<D>::flowReport() const {
  FlowReport r;
  if (!emitters_.empty() && !particles_.empty()) {
    const Vec<D> anchor = fromComponents<D>(emitterAnchor(emitters_.front().desc()));
    const double g = norm(gravity_);
    const Vec<D> down = g > 0.0 ? gravity_ / g : Vec<D>{};
    const auto x = particles_.positions();
    r.front = std::sqrt(parallelMax(x.size(), 0.0, [&](std::size_t i) {
      const Vec<D> d = x[i] - anchor;
      return squaredNorm(d - down * dot(d, down));
    }));
  }
  if (thermal_) {
    r.solidFraction = thermalReport_.solidFraction;
    r.meanTemperature = thermalReport_.meanTemperature;
  }
  for (const Emitter<D>& e : emitters_) {
    r.emittedVolume += e.emittedVolume();
    r.requestedVolume += e.requestedVolume();
    if (const double missing = e.shortfallVolume(); missing > 0.0)
      r.shortfall += fmt::format("{}emitter '{}' is {:.4g} m^{} ({:.1f} %) behind what it was asked",
                                 r.shortfall.empty() ? "" : "; ", e.desc().name, missing, D,
                                 100.0 * missing / std::max(e.requestedVolume(), 1e-300));
  }
  return r;
}

template class Simulation<2>;
template class Simulation<3>;

}  // namespace molten
