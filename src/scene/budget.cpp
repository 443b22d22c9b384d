#include "scene/budget.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "scene/emitters.h"

namespace molten {

double bytesPerParticle(const Scene& scene) {
  // Measured peak resident memory per particle, rounded up (docs/reliability.md): SPH keeps its
  // pair lists and solver fields, Clavet and the seed field a neighbour grid and springs.
  return std::holds_alternative<SphSettings>(scene.model) ? 3500.0 : 650.0;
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
