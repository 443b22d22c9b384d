#pragma once
// What a model step reports about its numerics (the third error channel: no logging in the math).
#include <cstddef>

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
  bool finite = true;              ///< false: a NaN/Inf appeared or the step blew up; the run must stop
};

}  // namespace molten
