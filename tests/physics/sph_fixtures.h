#pragma once
// Shared set-ups of the SPH physics tests: lattice blocks, periodic channels, momentum sums.
#include <cmath>
#include <vector>

#include "core/collider.h"
#include "core/lattice.h"
#include "core/particles.h"
#include "models/sph.h"

namespace molten::test {

/// Settings for a fluid of the given spacing, rest density and dynamic viscosity, support h =
/// support x spacing.
inline SphSettings sphSettings(double spacing, double density, double viscosity, double support) {
  SphSettings s;
  s.particleSpacing = spacing;
  s.radius = support * spacing;
  s.restDensity = density;
  s.viscosity = viscosity;
  s.maxTimeStep = 1e30;  // only the CFL and the caller's step bound dt
  s.viscosityTolerance = 1e-8;
  return s;
}

/// Fills [lo, hi) with a lattice at cell centres (spacing s), mass rho s^D.
template <int D>
void fillBox(ParticleSet<D>& p, const Vec<D>& lo, const Vec<D>& hi, double s, double rho) {
  int n[D];
  long total = 1;
  for (int k = 0; k < D; ++k) { n[k] = int(std::lround((hi[k] - lo[k]) / s)); total *= n[k]; }
  for (long c = 0; c < total; ++c) {
    Vec<D> x;
    long rest = c;
    for (int k = 0; k < D; ++k) { x[k] = lo[k] + (double(rest % n[k]) + 0.5) * s; rest /= n[k]; }
    p.add(x, Vec<D>{}, rho * std::pow(s, D));
  }
}

template <int D>
Collider<D> plane(const Vec<D>& point, const Vec<D>& normal, double friction) {
  Collider<D> c;
  c.shape = ColliderShape::Plane;
  c.point = point;
  c.normal = normal;
  c.friction = friction;
  return c;
}


/// Pairs, densities and per-particle viscosities of free particles (no walls), prepared as a step
/// prepares them before the viscosity solve.
template <int D>
struct PreparedViscosity {
  SphPairs<D> pairs;
  SphBoundary<D> boundary;
  SphScratch<D> scratch;
  PairBuilder<D> builder;  ///< the pairs' builder: its lists hold the viscosity CG's pair weights
};

template <int D>
PreparedViscosity<D> prepareViscosity(const ParticleSet<D>& p, const SphSettings& settings, double density,
                                      double spacing) {
  PreparedViscosity<D> v;
  const CubicSplineKernel<D> W{settings.radius};
  PairBuilder<D>& builder = v.builder;
  v.scratch.latticeSum = latticeKernelSum(W, spacing);
  for (std::size_t i = 0; i < p.size(); ++i)
    v.scratch.volume.push_back(p.masses()[i] / (density * v.scratch.latticeSum));
  builder.build(p.positions(), v.boundary.x, PeriodicBox<D>{}, W, v.pairs, v.scratch.volume, v.boundary.volume);
  computeDensities(v.pairs, v.boundary, v.scratch);
  computeViscosities<D>(p, v.pairs, v.boundary, {}, settings, p.velocities(), v.scratch);
  return v;
}

}  // namespace molten::test
