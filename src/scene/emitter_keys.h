#pragma once
// The keys of an "emitters" entry, declared once per emitter type (FieldSpec tables): the parser,
// `molten keys` and docs/scene_format.md read them. Vents: docs/colliders.md.
#include <string>
#include <vector>

#include "io/strict_json.h"
#include "scene/scene.h"

namespace molten {

/// Keys every emitter takes (type, name, spacing, jitter, ...).
const std::vector<FieldSpec<EmitterDesc>>& emitterKeys();
/// The keys of one emitter type ("box", "sphere", "cylinder", "nozzle", "vent"), for a scene of
/// `dimension` (a 3D vent's opening has a second semi-axis and its direction).
std::vector<FieldSpec<EmitterDesc>> emitterTypeKeys(EmitterKind kind, int dimension);

/// Reads emitters[index]; the scene's dimension and particle_spacing must already be known.
EmitterDesc parseEmitter(const ObjectReader& r, const Scene& scene, std::size_t index);
/// Errors (SettingsError naming file and key) for a vent "surface" that names no collider.
void checkVentSurfaces(const Scene& scene);

/// The "emitters" part of the key reference (markdown).
std::string emitterKeyReference();

}  // namespace molten
