#pragma once
// What the preview needs from a scene beyond its particles: the colliders at rest (drawn at each
// frame's time, render/world.h), the time of a cached frame, and a run's fixed colour ranges.
#include "io/ply.h"
#include "render/world.h"
#include "scene/scene.h"

namespace molten {

/// The scene's colliders as the simulation builds them at t = 0.
World sceneWorld(const Scene& scene);

/// Time of a frame (s): the "time" comment the run wrote into it, else frame / fps.
double frameTime(const ParticleFrame& frame, int number, double fps);

/// A run's colour range in physical units, the same for every frame (a live preview cannot know
/// the data's range ahead): temperature [ambient, hottest emission] (K), age [0, the scene's
/// duration] (s), speed [0, the larger of the fastest emitter and free fall through the scene's
/// height] (m/s).
ValueRange physicalRange(const Scene& scene, ColorAttribute attribute);

/// The thermal material's solidus (K), where the temperature map's glow starts to fade; 0 without
/// a thermal section.
double sceneSolidus(const Scene& scene);

}  // namespace molten
