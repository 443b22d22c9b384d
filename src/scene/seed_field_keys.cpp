#include "scene/seed_field_keys.h"

#include <cassert>

#include <fmt/format.h>

namespace molten {
void readSeedFieldModel(const ObjectReader& r, const TimeSettings& time, double particleSpacing,
                        SeedFieldSettings& s) {
  s.fps = time.fps;
  s.maxFrames = time.frames;
  s.collisionMargin = 0.5 * particleSpacing;
  readFields<SeedFieldSettings>(r, s, seedFieldKeys());
  if (s.mode == SeedFieldMode::Corrected && 2.0 * s.radius < particleSpacing)
    r.fail("radius", fmt::format("2 radius (h) must be at least particle_spacing ({}) or particles have no "
                                 "neighbours", particleSpacing));
  assert(validateSeedField(s).ok());  // validateSeedField checks the same table
}

}  // namespace molten
