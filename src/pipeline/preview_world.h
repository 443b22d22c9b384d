#pragma once
// What the preview needs from a scene beyond its particles: the colliders at rest (drawn at each
// frame's time, render/world.h) and the time of a cached frame.
#include "io/ply.h"
#include "render/world.h"
#include "scene/scene.h"

namespace molten {

/// The scene's colliders as the simulation builds them at t = 0.
World sceneWorld(const Scene& scene);

/// Time of a frame (s): the "time" comment the run wrote into it, else frame / fps.
double frameTime(const ParticleFrame& frame, int number, double fps);

}  // namespace molten
