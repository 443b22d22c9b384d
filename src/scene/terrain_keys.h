#pragma once
// Scene keys of the sampled collider shapes ("mesh", "heightfield") and of every collider's
// keyframed motion and heat-sink temperature. Reference: docs/colliders.md.
#include <string>

#include "io/strict_json.h"
#include "scene/scene.h"

namespace molten {

/// Largest signed distance grid a mesh collider may ask for (nodes).
inline constexpr long kMaxSdfNodes = 8'000'000;

/// Reads the keys of a "mesh" or "heightfield" collider and loads its file (a path relative to the
/// scene file's directory). Errors name the scene file and key, and the data file.
void readSampledCollider(const ObjectReader& r, const std::string& type, int dim, ColliderDesc& c);
/// Reads "keys", "pivot" and "temperature" (any collider shape).
void readColliderMotion(const ObjectReader& r, int dim, ColliderDesc& c);
/// A data file's path as given in the scene file: relative paths start at the scene's directory.
std::string sceneRelativePath(const std::string& sceneFile, const std::string& path);

}  // namespace molten
