// The C ABI of include/molten/field.h over SeedField<3>. Every entry point validates its input
// (the library never aborts on user input) and catches every exception (none may cross a C frame).
#include "molten/field.h"

#include <cmath>
#include <cstdint>
#include <exception>
#include <new>
#include <vector>

#include "models/seed_field.h"

struct molten_field {
  molten::SeedField<3> field;
  molten::Vec3 gravity;
  std::vector<molten::Vec3> positions, velocities, forces;  // per-call copies (no aliasing casts)
  std::vector<double> masses, ages;
};

namespace {

using molten::SeedFieldSettings;
using molten::Vec3;

SeedFieldSettings settingsFrom(const molten_field_params& p) {
  SeedFieldSettings s;
  s.radius = p.radius;
  s.viscosity = p.viscosity;
  s.beta = p.beta;
  s.impulseScale = p.impulse_scale;
  s.maxFrames = p.max_frames;
  s.ageThreshold = p.age_threshold;
  s.cohesionRadiusRatio = p.cohesion_radius_ratio;
  s.cohesion = p.cohesion;
  s.cooling = p.cooling;
  s.thickening = p.thickening;
  s.gravityScale = p.gravity_scale;
  s.fps = p.fps;
  s.mode = p.mode == MOLTEN_FIELD_MODE_LITERAL ? molten::SeedFieldMode::Literal : molten::SeedFieldMode::Corrected;
  return s;
}

molten_field_status checkParams(const molten_field_params& p) {
  if (!(std::isfinite(p.radius) && p.radius > 0.0)) return MOLTEN_FIELD_ERROR_INVALID_RADIUS;
  if (p.mode != MOLTEN_FIELD_MODE_CORRECTED && p.mode != MOLTEN_FIELD_MODE_LITERAL)
    return MOLTEN_FIELD_ERROR_INVALID_PARAMETER;
  for (double g : p.gravity)
    if (!std::isfinite(g)) return MOLTEN_FIELD_ERROR_INVALID_PARAMETER;
  return molten::validateSeedField(settingsFrom(p)).ok() ? MOLTEN_FIELD_OK : MOLTEN_FIELD_ERROR_INVALID_PARAMETER;
}

/// Copies xyz triples into Vec3s; false if any entry is not finite.
bool copyTriples(const double* in, std::size_t n, std::vector<Vec3>& out) {
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) out[i][k] = in[3 * i + k];
    if (!molten::isFinite(out[i])) return false;
  }
  return true;
}

/// Copies a scalar array and checks it: finite, and above (or at) a lower bound.
molten_field_status copyScalars(const double* in, std::size_t n, double lo, bool strict,
                                molten_field_status rangeError, std::vector<double>& out) {
  out.assign(in, in + n);
  for (double v : out) {
    if (!std::isfinite(v)) return MOLTEN_FIELD_ERROR_NON_FINITE_INPUT;
    if (strict ? !(v > lo) : !(v >= lo)) return rangeError;
  }
  return MOLTEN_FIELD_OK;
}

molten_field_status checkCall(int64_t n, const void* x, const void* v, const void* m, const void* a,
                              double dt, int frame, const void* out) {
  if (n < 0) return MOLTEN_FIELD_ERROR_NEGATIVE_COUNT;
  if (n >= int64_t(UINT32_MAX)) return MOLTEN_FIELD_ERROR_TOO_MANY_PARTICLES;
  if (n > 0 && (!x || !v || !m || !a || !out)) return MOLTEN_FIELD_ERROR_NULL_ARGUMENT;
  if (!(std::isfinite(dt) && dt > 0.0)) return MOLTEN_FIELD_ERROR_INVALID_TIME_STEP;
  if (frame < 0) return MOLTEN_FIELD_ERROR_INVALID_FRAME;
  return MOLTEN_FIELD_OK;
}

molten_field_status evaluate(molten_field& f, std::size_t n, const double* x, const double* v, const double* m,
                             const double* a, double dt, int frame, double* out) {
  if (!copyTriples(x, n, f.positions) || !copyTriples(v, n, f.velocities)) return MOLTEN_FIELD_ERROR_NON_FINITE_INPUT;
  if (auto s = copyScalars(m, n, 0.0, true, MOLTEN_FIELD_ERROR_INVALID_MASS, f.masses); s != MOLTEN_FIELD_OK) return s;
  if (auto s = copyScalars(a, n, 0.0, false, MOLTEN_FIELD_ERROR_INVALID_AGE, f.ages); s != MOLTEN_FIELD_OK) return s;
  f.forces.resize(n);
  const molten::FieldParticles<3> view{f.positions, f.velocities, f.masses, f.ages, {}};
  f.field.evaluate(view, f.gravity, dt, frame, f.forces);
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) out[3 * i + k] = f.forces[i][k];
  return MOLTEN_FIELD_OK;
}

}  // namespace

extern "C" {

void molten_field_default_params(molten_field_params* params) {
  if (!params) return;
  const SeedFieldSettings s;
  *params = molten_field_params{};
  params->radius = s.radius;
  params->viscosity = s.viscosity;
  params->beta = s.beta;
  params->impulse_scale = s.impulseScale;
  params->max_frames = s.maxFrames;
  params->age_threshold = s.ageThreshold;
  params->cohesion_radius_ratio = s.cohesionRadiusRatio;
  params->cohesion = s.cohesion;
  params->cooling = s.cooling;
  params->thickening = s.thickening;
  params->gravity_scale = s.gravityScale;
  params->gravity[2] = -9.81;
  params->fps = s.fps;
  params->mode = MOLTEN_FIELD_MODE_CORRECTED;
}

molten_field_status molten_field_create(const molten_field_params* params, molten_field** out) {
  if (!out) return MOLTEN_FIELD_ERROR_NULL_ARGUMENT;
  *out = nullptr;
  if (!params) return MOLTEN_FIELD_ERROR_NULL_ARGUMENT;
  try {
    if (const molten_field_status s = checkParams(*params); s != MOLTEN_FIELD_OK) return s;
    const Vec3 g{{params->gravity[0], params->gravity[1], params->gravity[2]}};
    *out = new molten_field{molten::SeedField<3>(settingsFrom(*params)), g, {}, {}, {}, {}, {}};
    return MOLTEN_FIELD_OK;
  } catch (const std::bad_alloc&) {
    return MOLTEN_FIELD_ERROR_OUT_OF_MEMORY;
  } catch (...) {
    return MOLTEN_FIELD_ERROR_INTERNAL;
  }
}

molten_field_status molten_field_evaluate(molten_field* field, int64_t n, const double* positions,
                                          const double* velocities, const double* masses, const double* ages,
                                          double dt, int frame, double* forces_out) {
  if (!field) return MOLTEN_FIELD_ERROR_NULL_ARGUMENT;
  const molten_field_status s = checkCall(n, positions, velocities, masses, ages, dt, frame, forces_out);
  if (s != MOLTEN_FIELD_OK || n == 0) return s;
  try {
    return evaluate(*field, std::size_t(n), positions, velocities, masses, ages, dt, frame, forces_out);
  } catch (const std::bad_alloc&) {
    return MOLTEN_FIELD_ERROR_OUT_OF_MEMORY;
  } catch (...) {
    return MOLTEN_FIELD_ERROR_INTERNAL;
  }
}

void molten_field_destroy(molten_field* field) { delete field; }

const char* molten_field_error_string(molten_field_status code) {
  switch (code) {
    case MOLTEN_FIELD_OK: return "ok";
    case MOLTEN_FIELD_ERROR_NULL_ARGUMENT: return "a required pointer is NULL";
    case MOLTEN_FIELD_ERROR_NEGATIVE_COUNT: return "particle count n is negative";
    case MOLTEN_FIELD_ERROR_TOO_MANY_PARTICLES: return "particle count n is 2^32 - 1 or more";
    case MOLTEN_FIELD_ERROR_INVALID_RADIUS: return "radius must be finite and > 0";
    case MOLTEN_FIELD_ERROR_INVALID_PARAMETER: return "a parameter is out of its documented range";
    case MOLTEN_FIELD_ERROR_NON_FINITE_INPUT: return "an input array holds NaN or Inf";
    case MOLTEN_FIELD_ERROR_INVALID_MASS: return "every mass must be > 0";
    case MOLTEN_FIELD_ERROR_INVALID_AGE: return "every age must be >= 0";
    case MOLTEN_FIELD_ERROR_INVALID_TIME_STEP: return "dt must be finite and > 0";
    case MOLTEN_FIELD_ERROR_INVALID_FRAME: return "frame must be >= 0";
    case MOLTEN_FIELD_ERROR_OUT_OF_MEMORY: return "out of memory";
    case MOLTEN_FIELD_ERROR_INTERNAL: return "internal error";
  }
  return "unknown status code";
}

}  // extern "C"
