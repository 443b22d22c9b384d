#pragma once
// The particle budget of a scene, estimated from its emitters before anything is allocated: a
// fill box of 1e6 m or a nozzle at 1e12 particles/s is refused with the emitter and the estimate,
// instead of growing until the machine swaps.
#include "core/result.h"
#include "scene/scene.h"

namespace molten {

/// What an emitter will place over [0, duration] s, from its description alone (nothing is
/// allocated): particles in all, and its largest single batch (a nozzle's or vent's disc layer).
struct EmissionEstimate {
  double particles = 0.0;
  double layer = 0.0;
  bool empty = false;  ///< a fill whose region holds no lattice point at its spacing
};
EmissionEstimate estimateEmission(const EmitterDesc& e, int dimension, double duration);

/// The count limit when the scene gives no max_particles.
inline constexpr double kDefaultMaxParticles = 5e7;
/// Share of the physical memory a run may plan for when the scene gives no max_particles.
inline constexpr double kMemoryShare = 0.8;

/// Peak resident bytes per particle of the scene's model (measured, docs/reliability.md).
double bytesPerParticle(const Scene& scene);
/// Errors when the emitters would place more particles over `frames` frames than the limit:
/// max_particles if given, else kDefaultMaxParticles or what kMemoryShare of the RAM holds.
Status checkParticleBudget(const Scene& scene, int frames);

}  // namespace molten
