#pragma once
// Scene-file reading of the seed field model ("model": {"type": "seed_field", ...}) through its
// key table (seedFieldKeys(), models/seed_field.h).
#include <vector>

#include "io/strict_json.h"
#include "models/seed_field.h"
#include "scene/scene.h"

namespace molten {

/// Reads the keys of a seed_field model section into s, with the scene-derived defaults: fps from
/// time.fps, max_frames (MAXFRAMES) from time.frames, collision_margin half the particle spacing.
/// Errors are thrown as SettingsError naming the file and key path (converted by parseScene).
void readSeedFieldModel(const ObjectReader& r, const TimeSettings& time, double particleSpacing,
                        SeedFieldSettings& s);

}  // namespace molten
