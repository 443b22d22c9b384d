#include "scene/budget.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <fmt/format.h>

#include "scene/emitter_regions.h"
#include "scene/vent.h"

namespace molten {

EmissionEstimate estimateEmission(const EmitterDesc& e, int dim, double duration) {
  constexpr double pi = 3.14159265358979323846;
  const double s = e.spacing, cell = std::pow(s, dim);
  EmissionEstimate out;
  if (e.kind == EmitterKind::Nozzle || e.kind == EmitterKind::Vent) {
    const double semiB = e.kind == EmitterKind::Vent && dim == 3 ? e.radiusB : e.radius;
    out.layer = dim == 3 ? pi * (e.radius / s + 0.5) * (semiB / s + 0.5) : 2.0 * e.radius / s + 1.0;
    const double end = std::min(duration, e.stop), begin = std::max(0.0, e.start);
    if (end <= begin) return out;
    if (e.kind == EmitterKind::Nozzle) {
      out.particles = (e.particleRate > 0.0 ? e.particleRate : e.flowRate / cell) * (end - begin);
      return out;
    }
    // The vent's rate is linear between its keys: the trapezoid rule over the breakpoints is exact.
    std::vector<double> t{begin, end};
    for (const auto& key : e.rateKeys)
      if (key[0] > begin && key[0] < end) t.push_back(key[0]);
    std::sort(t.begin(), t.end());
    double volume = 0.0;
    for (std::size_t k = 1; k < t.size(); ++k) {
      const double a = t[k - 1], b = t[k], eps = 1e-12 * std::max(1.0, b - a);
      volume += 0.5 * (ventRate(e, a) + ventRate(e, std::max(a, b - eps))) * (b - a);
    }
    out.particles = volume / cell;
    return out;
  }
  double count = 1.0, boxVolume = 1.0;
  if (dim == 2) {
    Vec<2> lo, hi;
    fillBounds<2>(e, lo, hi);
    for (int k = 0; k < 2; ++k) { count *= std::floor((hi[k] - lo[k]) / s + 1e-9); boxVolume *= hi[k] - lo[k]; }
  } else {
    Vec<3> lo, hi;
    fillBounds<3>(e, lo, hi);
    for (int k = 0; k < 3; ++k) { count *= std::floor((hi[k] - lo[k]) / s + 1e-9); boxVolume *= hi[k] - lo[k]; }
  }
  out.empty = !(count >= 1.0);
  if (e.kind == EmitterKind::Box) out.particles = count;
  else {  // the region's share of its bounding box, at the lattice's count
    const double volume = e.kind == EmitterKind::Sphere ? (dim == 3 ? 4.0 / 3.0 * pi * std::pow(e.radius, 3) : pi * e.radius * e.radius)
                                                        : (dim == 3 ? pi * e.radius * e.radius : 2.0 * e.radius) * e.height;
    out.particles = count * std::min(1.0, volume / boxVolume);
  }
  if (!std::isfinite(out.particles)) out.particles = std::numeric_limits<double>::infinity();
  return out;
}

double bytesPerParticle(const Scene& scene) {
  // Measured peak resident memory per particle, rounded up (docs/reliability.md): SPH keeps its
  // pair lists and solver fields, Clavet and the seed field a neighbour grid and springs.
  return std::holds_alternative<SphSettings>(scene.model) ? 1500.0 : 650.0;
}

namespace {

double physicalMemory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? double(pages) * double(size) : 0.0;
}

std::string count(double n) { return n < 1e6 ? fmt::format("{:.0f}", n) : fmt::format("{:.3g}", n); }

}  // namespace

Status checkParticleBudget(const Scene& scene, int frames) {
  const double duration = frames / scene.time.fps, perParticle = bytesPerParticle(scene);
  double limit = kDefaultMaxParticles;
  std::string why = fmt::format("the default limit of {} particles", count(kDefaultMaxParticles));
  if (scene.maxParticles) {
    limit = *scene.maxParticles;
    why = fmt::format("max_particles = {}", count(limit));
  } else if (const double ram = physicalMemory(); ram > 0.0 && kMemoryShare * ram / perParticle < limit) {
    limit = kMemoryShare * ram / perParticle;
    why = fmt::format("the {} particles that {:.0f} % of this machine's {:.1f} GiB hold at about {:.0f} bytes per {} "
                      "particle", count(limit), 100.0 * kMemoryShare, ram / 1073741824.0, perParticle,
                      modelName(scene.model));
  }
  const std::string raise = "set max_particles in the scene (or --max-particles) to allow more";
  double total = 0.0, largest = -1.0;
  std::size_t which = 0;
  for (std::size_t k = 0; k < scene.emitters.size(); ++k) {
    const EmitterDesc& e = scene.emitters[k];
    const EmissionEstimate est = estimateEmission(e, scene.dimension, duration);
    if (est.empty)
      return Error{fmt::format("{}: emitters[{}] ('{}'): the region holds no lattice point at spacing {} m", scene.file,
                               k, e.name, e.spacing)};
    if (!(est.layer <= limit))
      return Error{fmt::format("{}: emitters[{}] ('{}'): one layer of the opening holds about {} particles at spacing {} "
                               "m, beyond {}; {}", scene.file, k, e.name, count(est.layer), e.spacing, why, raise)};
    total += est.particles;
    if (est.particles > largest) { largest = est.particles; which = k; }
  }
  if (!(total <= limit))
    return Error{fmt::format("{}: the emitters would place about {} particles over {} frames ({} of them from "
                             "emitters[{}] '{}'), beyond {}; coarsen particle_spacing, shrink the emitter, or {}",
                             scene.file, count(total), frames, count(largest), which, scene.emitters[which].name, why,
                             raise)};
  if (!(total >= 1.0))
    return Error{fmt::format("{}: the emitters place no particle over the {} frames (fills smaller than the spacing, "
                             "or vents that never open)", scene.file, frames)};
  return okStatus();
}

}  // namespace molten
