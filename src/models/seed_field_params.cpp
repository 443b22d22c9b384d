#include "models/seed_field.h"

// The seed field's keys, declared once: scene files (scene/seed_field_keys.cpp), `molten keys`,
// the Python SeedField keywords and validateSeedField (the C ABI's check) read this table.
namespace molten {
namespace {
constexpr Range kFrameRange{0.0, 1e7};
}

const std::vector<FieldSpec<SeedFieldSettings>>& seedFieldKeys() {
  using S = SeedFieldSettings;
  static const std::vector<FieldSpec<S>> table = {
      {"mode",
       ChoiceField<S>{{"literal", "corrected"},
                      [](S& s, int v) { s.mode = SeedFieldMode(v); },
                      [](const S& s) { return int(s.mode); }},
       "", kAny, "literal: the seed's pseudocode as printed; corrected: the sane reading (clavet2005.md §9)"},
      {"radius", &S::radius, "m", kPositive, "seed r: interaction radius h = 2 r, cohesion radius R = ratio r"},
      {"viscosity", &S::viscosity, "1/s", kNonNegative, "seed visc: linear impulse coefficient (Clavet Alg. 5 sigma)"},
      {"beta", &S::beta, "1/m", kNonNegative, "seed beta: quadratic impulse coefficient (Clavet Alg. 5)"},
      {"impulse_scale", &S::impulseScale, "1", kPositive, "seed S: impulse gain (cancels for viscosity in literal)"},
      {"max_frames", &S::maxFrames, "frames", kFrameRange,
       "seed MAXFRAMES: age of full cooling; 0: the current frame + 1", "time.frames"},
      {"age_threshold", &S::ageThreshold, "frames", kNonNegative, "seed 50.0f: cohesion acts on older particles"},
      {"cohesion_radius_ratio", &S::cohesionRadiusRatio, "1", kPositive, "seed R = 2.5 r: cohesion radius over r"},
      {"cohesion", &S::cohesion, "1/s^2", kNonNegative,
       "seed center*0.5: corrected k_c, pull to the neighbour centroid; literal: gain on summed positions"},
      {"cooling", &S::cooling, "1/s", kNonNegative, "corrected: drag rate -c m v at age max_frames (seed's cooling)"},
      {"thickening", &S::thickening, "1", kNonNegative,
       "corrected: viscosity and beta grow by 1 + thickening * age/max_frames"},
      {"gravity_scale", &S::gravityScale, "1", kAny, "seed gravity*0.1: the only gravity the particles get"},
      {"collision_margin", &S::collisionMargin, "m", kNonNegative, "distance kept from collider surfaces",
       "0.5 x particle_spacing"},
  };
  return table;
}

}  // namespace molten
