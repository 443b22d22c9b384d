/* The C ABI of include/molten/field.h, compiled as C99: two fields with different parameters on
 * the same particles, then invalid arguments. Prints "N passed, M failed"; exit code 1 on failure. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "molten/field.h"

static int passed = 0, failed = 0;

static void check(int ok, const char* what) {
  if (ok) {
    ++passed;
  } else {
    ++failed;
    printf("FAILED: %s\n", what);
  }
}

static double norm3(const double* a) { return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

/* Two particles 0.06 m apart on x (h = 0.1), approaching at 1 m/s, plus a third far away. */
enum { kCount = 3 };
static const double kPositions[3 * kCount] = {0.0, 0.0, 0.0, 0.06, 0.0, 0.0, 5.0, 5.0, 5.0};
static const double kVelocities[3 * kCount] = {0.5, 0.0, 0.0, -0.5, 0.0, 0.0, 0.0, 0.0, 0.0};
static const double kMasses[kCount] = {1.0, 1.0, 1.0};
static const double kAges[kCount] = {0.0, 0.0, 0.0};

static molten_field_params pairParams(double viscosity) {
  molten_field_params p;
  molten_field_default_params(&p);
  p.radius = 0.05;
  p.viscosity = viscosity;
  p.gravity_scale = 0.0; /* only the viscosity force remains on young particles */
  return p;
}

static void twoFields(void) {
  molten_field_params thin = pairParams(2.5), thick = pairParams(10.0);
  molten_field *a = NULL, *b = NULL;
  double fa[3 * kCount], fb[3 * kCount];
  check(molten_field_create(&thin, &a) == MOLTEN_FIELD_OK && a != NULL, "create thin field");
  check(molten_field_create(&thick, &b) == MOLTEN_FIELD_OK && b != NULL, "create thick field");
  if (!a || !b) return;
  check(molten_field_evaluate(a, kCount, kPositions, kVelocities, kMasses, kAges, 0.01, 0, fa) == MOLTEN_FIELD_OK,
        "evaluate thin");
  check(molten_field_evaluate(b, kCount, kPositions, kVelocities, kMasses, kAges, 0.01, 0, fb) == MOLTEN_FIELD_OK,
        "evaluate thick");
  /* Approaching pair: the force opposes the approach (particle 0 moving +x is pushed -x). */
  check(fa[0] < 0.0 && fa[3] > 0.0, "damping opposes the approach");
  check(fabs(fa[0] + fa[3]) < 1e-12 && fa[1] == 0.0 && fa[2] == 0.0, "equal and opposite along the pair");
  check(norm3(fb) > norm3(fa), "higher viscosity, larger damping force");
  /* Exact value: u = 1, q = 0.6, F = mu (1 - q)(visc u + beta u^2) = 0.5 * 0.4 * (visc + 0.5). */
  check(fabs(fa[0] + 0.5 * 0.4 * (2.5 + 0.5)) < 1e-12, "thin force = 0.6 N");
  check(fabs(fb[0] + 0.5 * 0.4 * (10.0 + 0.5)) < 1e-12, "thick force = 2.1 N");
  check(norm3(fa + 6) == 0.0 && norm3(fb + 6) == 0.0, "isolated particle feels nothing");
  molten_field_destroy(a);
  molten_field_destroy(b);
}

static void invalidArguments(void) {
  molten_field_params p;
  molten_field* f = NULL;
  double out[3 * kCount];
  molten_field_default_params(&p);
  p.radius = 0.0;
  check(molten_field_create(&p, &f) == MOLTEN_FIELD_ERROR_INVALID_RADIUS && f == NULL, "radius 0");
  p.radius = -1.0;
  check(molten_field_create(&p, &f) == MOLTEN_FIELD_ERROR_INVALID_RADIUS, "radius < 0");
  p.radius = 0.05;
  p.viscosity = -1.0;
  check(molten_field_create(&p, &f) == MOLTEN_FIELD_ERROR_INVALID_PARAMETER, "viscosity < 0");
  p.viscosity = 2.5;
  p.mode = 7;
  check(molten_field_create(&p, &f) == MOLTEN_FIELD_ERROR_INVALID_PARAMETER, "unknown mode");
  p.mode = MOLTEN_FIELD_MODE_LITERAL;
  check(molten_field_create(NULL, &f) == MOLTEN_FIELD_ERROR_NULL_ARGUMENT, "null params");
  check(molten_field_create(&p, NULL) == MOLTEN_FIELD_ERROR_NULL_ARGUMENT, "null out");
  check(molten_field_create(&p, &f) == MOLTEN_FIELD_OK, "literal field");
  if (!f) return;
  check(molten_field_evaluate(f, -1, kPositions, kVelocities, kMasses, kAges, 0.01, 0, out) ==
            MOLTEN_FIELD_ERROR_NEGATIVE_COUNT, "n < 0");
  check(molten_field_evaluate(f, kCount, NULL, kVelocities, kMasses, kAges, 0.01, 0, out) ==
            MOLTEN_FIELD_ERROR_NULL_ARGUMENT, "null positions");
  check(molten_field_evaluate(f, kCount, kPositions, kVelocities, kMasses, kAges, 0.01, 0, NULL) ==
            MOLTEN_FIELD_ERROR_NULL_ARGUMENT, "null forces");
  check(molten_field_evaluate(NULL, kCount, kPositions, kVelocities, kMasses, kAges, 0.01, 0, out) ==
            MOLTEN_FIELD_ERROR_NULL_ARGUMENT, "null field");
  check(molten_field_evaluate(f, 0, NULL, NULL, NULL, NULL, 0.01, 0, NULL) == MOLTEN_FIELD_OK, "n = 0, no arrays");
  check(molten_field_evaluate(f, kCount, kPositions, kVelocities, kMasses, kAges, 0.0, 0, out) ==
            MOLTEN_FIELD_ERROR_INVALID_TIME_STEP, "dt = 0");
  check(molten_field_evaluate(f, kCount, kPositions, kVelocities, kMasses, kAges, 0.01, -1, out) ==
            MOLTEN_FIELD_ERROR_INVALID_FRAME, "frame < 0");
  {
    double x[3 * kCount], m[kCount];
    memcpy(x, kPositions, sizeof x);
    memcpy(m, kMasses, sizeof m);
    x[4] = NAN;
    check(molten_field_evaluate(f, kCount, x, kVelocities, kMasses, kAges, 0.01, 0, out) ==
              MOLTEN_FIELD_ERROR_NON_FINITE_INPUT, "NaN position");
    m[1] = 0.0;
    check(molten_field_evaluate(f, kCount, kPositions, kVelocities, m, kAges, 0.01, 0, out) ==
              MOLTEN_FIELD_ERROR_INVALID_MASS, "zero mass");
  }
  check(strcmp(molten_field_error_string(MOLTEN_FIELD_ERROR_INVALID_RADIUS), "radius must be finite and > 0") == 0,
        "error string");
  check(molten_field_error_string((molten_field_status)99) != NULL, "unknown code has a string");
  molten_field_destroy(f);
  molten_field_destroy(NULL);
}

int main(void) {
  twoFields();
  invalidArguments();
  printf("%d passed, %d failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
