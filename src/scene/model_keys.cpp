#include "scene/model_keys.h"

#include <fmt/format.h>

namespace molten {

const std::vector<FieldSpec<ClavetSettings>>& clavetKeys() {
  using S = ClavetSettings;
  static const std::vector<FieldSpec<S>> table = {
      {"radius", &S::radius, "m", kPositive, "interaction radius h (2-4 particle spacings)"},
      {"rest_density", &S::restDensity, "1", kPositive, "rho0, dimensionless sum of (1-q)^2",
       "the sum on the lattice of particle_spacing"},
      {"stiffness", &S::stiffness, "m/s^2", kNonNegative, "k, pressure stiffness (Alg. 2)"},
      {"near_stiffness", &S::nearStiffness, "m/s^2", kNonNegative, "k_near, near-pressure stiffness (Alg. 2)"},
      {"linear_viscosity", &S::linearViscosity, "1/s", kNonNegative, "sigma: the knob for thick fluids (Alg. 5)"},
      {"quadratic_viscosity", &S::quadraticViscosity, "1/m", kNonNegative, "beta: stops interpenetration (Alg. 5)"},
      {"springs", &S::springs, "", kAny, "viscoelastic springs on (Alg. 3 and 4)"},
      {"spring_stiffness", &S::springStiffness, "1/s^2", kNonNegative, "k_spring (Alg. 3)"},
      {"yield_ratio", &S::yieldRatio, "1", kUnit, "gamma: tolerable deformation as a fraction of L (Alg. 4)"},
      {"plasticity", &S::plasticity, "1/s", kNonNegative, "alpha: rest-length relaxation rate (Alg. 4)"},
      {"spring_rest_length",
       ChoiceField<S>{{"radius", "current"},
                      [](S& s, int v) { s.springRestLength = SpringRestLength(v); },
                      [](const S& s) { return int(s.springRestLength); }},
       "", kAny, "rest length of a new spring: h (the paper) or the current distance"},
      {"collision_margin", &S::collisionMargin, "m", kNonNegative, "distance kept from collider surfaces",
       "0.5 x particle_spacing"},
      {"neighbor_skin", &S::neighborSkin, "1", kUnit,
       "Verlet margin of the neighbour lists as a fraction of h (performance only, results exact)"},
      {"execution",
       ChoiceField<S>{{"parallel", "serial"},
                      [](S& s, int v) { s.execution = ClavetExecution(v); },
                      [](const S& s) { return int(s.execution); }},
       "", kAny, "parallel: coloured in-place sweeps (deterministic); serial: the paper's order"},
  };
  return table;
}

void readClavetModel(const ObjectReader& r, int dimension, double particleSpacing, ClavetSettings& s) {
  readFields<ClavetSettings>(r, s, clavetKeys());
  if (s.radius < particleSpacing)
    r.fail("radius", fmt::format("must be at least particle_spacing ({}) or particles have no neighbours",
                                 particleSpacing));
  if (!r.has("rest_density")) s.restDensity = latticeRestDensity(dimension, particleSpacing, s.radius);
  if (!r.has("collision_margin")) s.collisionMargin = 0.5 * particleSpacing;
}

}  // namespace molten
