#pragma once
// Shared set-ups for the Clavet physics tests.
#include <random>

#include "core/particles.h"
#include "models/clavet.h"

namespace molten::testing {

/// A jittered lattice ball of radius R (spacing s) centred at c with velocity field v(x).
template <int D, class V>
ParticleSet<D> latticeBall(double R, double s, Vec<D> c, V&& velocity, unsigned seed = 7) {
  ParticleSet<D> p;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> j(-0.1 * s, 0.1 * s);
  const int n = int(R / s) + 1;
  for (int a = -n; a <= n; ++a)
    for (int b = -n; b <= n; ++b)
      for (int e = (D == 3 ? -n : 0); e <= (D == 3 ? n : 0); ++e) {
        Vec<D> x;
        x[0] = a * s + j(rng);
        x[1] = b * s + j(rng);
        if constexpr (D == 3) x[2] = e * s + j(rng);
        if (squaredNorm(x) > R * R) continue;
        p.add(c + x, velocity(x), 1.0);
      }
  return p;
}

inline ClavetSettings gooSettings(double spacing) {
  ClavetSettings s;
  s.radius = 2.0 * spacing;
  s.restDensity = latticeRestDensity(3, spacing, s.radius);
  s.collisionMargin = 0.5 * spacing;
  s.linearViscosity = 2.0;
  s.quadraticViscosity = 1.0;
  return s;
}

}  // namespace molten::testing
