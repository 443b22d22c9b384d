/*
 * molten seed field: a plain C ABI (C99) for hosts that own their particle solver and only ask for
 * forces, as a Maya MPxFieldNode does. The field reproduces Camarda & Johnson 2015, Algorithm 1,
 * literally (MOLTEN_FIELD_MODE_LITERAL) or in its corrected reading (the default); see
 * docs/seed_field.md. Everything is 3D, double precision, SI units, arrays of n xyz triples.
 *
 * Thread safety: no global state. Different fields may be created, evaluated and destroyed from
 * different threads at once; one field must not be evaluated from two threads at once (it keeps
 * scratch memory). No function throws or aborts: failures come back as a molten_field_status.
 */
#ifndef MOLTEN_FIELD_H
#define MOLTEN_FIELD_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum molten_field_status {
  MOLTEN_FIELD_OK = 0,
  MOLTEN_FIELD_ERROR_NULL_ARGUMENT = 1,      /* a required pointer is NULL (arrays only when n > 0) */
  MOLTEN_FIELD_ERROR_NEGATIVE_COUNT = 2,     /* n < 0 */
  MOLTEN_FIELD_ERROR_TOO_MANY_PARTICLES = 3, /* n >= 2^32 - 1 */
  MOLTEN_FIELD_ERROR_INVALID_RADIUS = 4,     /* params.radius not finite and > 0 */
  MOLTEN_FIELD_ERROR_INVALID_PARAMETER = 5,  /* another parameter out of its documented range */
  MOLTEN_FIELD_ERROR_NON_FINITE_INPUT = 6,   /* NaN or Inf in positions, velocities, masses or ages */
  MOLTEN_FIELD_ERROR_INVALID_MASS = 7,       /* a mass <= 0 */
  MOLTEN_FIELD_ERROR_INVALID_AGE = 8,        /* an age < 0 */
  MOLTEN_FIELD_ERROR_INVALID_TIME_STEP = 9,  /* dt not finite and > 0 */
  MOLTEN_FIELD_ERROR_INVALID_FRAME = 10,     /* frame < 0 */
  MOLTEN_FIELD_ERROR_OUT_OF_MEMORY = 11,
  MOLTEN_FIELD_ERROR_INTERNAL = 12           /* a bug: please report */
} molten_field_status;

typedef enum molten_field_mode {
  MOLTEN_FIELD_MODE_CORRECTED = 0, /* default: the sane reading (clavet2005.md section 9) */
  MOLTEN_FIELD_MODE_LITERAL = 1    /* the printed pseudocode, quirks included, O(n^2) */
} molten_field_mode;

/* Parameters; seed names in brackets. Fill with molten_field_default_params, then change fields. */
typedef struct molten_field_params {
  double radius;                /* [r] m, > 0: interaction radius h = 2 r */
  double viscosity;             /* [visc] 1/s, >= 0 (default 2.5) */
  double beta;                  /* [beta] 1/m, >= 0 (default 0.5) */
  double impulse_scale;         /* [S] > 0 (default 1) */
  int32_t max_frames;           /* [MAXFRAMES] frames, >= 0; 0: use frame + 1 (default 120) */
  double age_threshold;         /* [50] frames, >= 0: cohesion acts on older particles */
  double cohesion_radius_ratio; /* [2.5] R / r, > 0 */
  double cohesion;              /* [0.5] literal: gain on summed positions; corrected: 1/s^2, >= 0 */
  double cooling;               /* corrected: drag rate at age MAXFRAMES, 1/s, >= 0 (default 2) */
  double thickening;            /* corrected: viscosity growth at age MAXFRAMES, >= 0 (default 4) */
  double gravity_scale;         /* [0.1] share of gravity added by the field */
  double gravity[3];            /* m/s^2 (default 0, 0, -9.81; a Y-up host such as Maya: 0, -9.81, 0) */
  double fps;                   /* frames per second, > 0: ages in s are converted to frames */
  int32_t mode;                 /* a molten_field_mode (default MOLTEN_FIELD_MODE_CORRECTED) */
} molten_field_params;

typedef struct molten_field molten_field;

/* Fills *params with the defaults (does nothing if params is NULL). */
void molten_field_default_params(molten_field_params* params);

/* Validates params and creates a field in *out (set to NULL on failure). */
molten_field_status molten_field_create(const molten_field_params* params, molten_field** out);

/* Writes the field's force (N) on each of n particles into forces_out (3n doubles), overwriting it.
 * positions (m), velocities (m/s): 3n doubles; masses (kg, > 0), ages (s since birth, >= 0): n.
 * dt: the host's step, s (the impulse's dt); frame: the current frame number, >= 0.
 * Arrays may be NULL only when n == 0. On error forces_out is left unchanged. */
molten_field_status molten_field_evaluate(molten_field* field, int64_t n, const double* positions,
                                          const double* velocities, const double* masses,
                                          const double* ages, double dt, int frame, double* forces_out);

/* Destroys a field created by molten_field_create; NULL is ignored. */
void molten_field_destroy(molten_field* field);

/* A static, human-readable description of a status code (never NULL). */
const char* molten_field_error_string(molten_field_status code);

#ifdef __cplusplus
}
#endif

#endif /* MOLTEN_FIELD_H */
