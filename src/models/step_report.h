#pragma once
// What a model step reports about its numerics (the third error channel: no logging in the math).
#include <cstddef>
#include <cmath>
#include <limits>
#include <span>

#include "core/parallel.h"
#include "core/vec.h"

namespace molten {

struct StepReport {
  double dt = 0.0;                 ///< s
  std::size_t particles = 0;
  double meanNeighbors = 0.0;
  double maxSpeed = 0.0;           ///< m/s
  double maxDensityError = 0.0;    ///< relative, models that track density
  double meanDensityError = 0.0;
  int pressureIterations = 0;
  int viscosityIterations = 0;
  int neighborBuilds = 0;          ///< neighbour-list builds this step (0 when the lists were reused)
  // SPH (models/sph.h): sums and maxima over the step's CFL sub-steps
  int divergenceIterations = 0;
  int subSteps = 0;
  double pressureResidual = 0.0;   ///< final mean density error of the density solve (max over sub-steps)
  double viscosityResidual = 0.0;  ///< CG relative residual (max over sub-steps)
  const char* failure = nullptr;   ///< set when a solve diverged: why (the run stops)
  bool finite = true;              ///< false: a NaN/Inf appeared or the step blew up; the run must stop
};

/// max_i |v_i|^2, or +inf when any velocity or position is not finite: NaN compares false
/// everywhere, so a maximum alone would pass it over. What a step reports as maxSpeed and
/// checks against its stability limit.
template <int D>
double maxSpeedSquared(std::span<const Vec<D>> v, std::span<const Vec<D>> x) {
  return parallelMax(v.size(), 0.0, [&](std::size_t i) {
    const double s2 = squaredNorm(v[i]);
    return std::isfinite(s2) && isFinite(x[i]) ? s2 : std::numeric_limits<double>::infinity();
  });
}

}  // namespace molten
