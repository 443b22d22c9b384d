#pragma once
// Shared set-ups for the thermal physics tests: a 2D strip of particles on a square lattice whose
// left layers are held at a surface temperature (a Dirichlet boundary at x = 0).
#include <cmath>
#include <numbers>
#include <vector>

#include "core/kernels.h"
#include "core/neighbor_grid.h"
#include "core/particles.h"
#include "material/thermal.h"

namespace molten::testing {

struct Strip {
  ParticleSet<2> particles;
  NeighborGrid<2> grid;
  double spacing = 1.0, h = 2.0;
  int columns = 0, rows = 0, heldColumns = 4;  ///< held columns sit at x = -3s ... 0
  std::vector<double> rho, heat;

  /// columns free particles at x = s ... columns s, rows rows; all at T0 and melt fraction f0.
  Strip(double s, int freeColumns, int rowCount, double rhoMaterial, float T0, float f0)
      : spacing(s), h(2.0 * s), columns(freeColumns), rows(rowCount) {
    for (int c = 1 - heldColumns; c <= columns; ++c)
      for (int r = 0; r < rows; ++r) particles.add(Vec<2>{c * s, r * s}, Vec<2>{}, rhoMaterial * s * s);
    particles.addAttribute(kTemperature, T0);
    particles.addAttribute(kMeltFraction, f0);
    particles.addAttribute(kEnthalpyResidual, 0.0f);
    grid.build(particles.positions(), h);
    summationDensity(particles, grid, CubicSplineKernel<2>{h}, rho);
  }
  bool held(std::size_t i) const { return particles.positions()[i][0] <= 0.5 * spacing; }
  /// Row r's particle in free column c (1-based), by construction order.
  std::size_t index(int c, int r) const { return std::size_t(c - 1 + heldColumns) * rows + r; }

  /// One explicit conduction step; the held particles are reset to Ts, frozen (f = 0).
  void step(const MaterialSettings& m, double dt, float Ts) {
    heat.assign(particles.size(), 0.0);
    conductHeat(particles, grid, CubicSplineKernel<2>{h}, m, rho, heat, 1.0 / latticeConductionFactor(2, spacing, h));
    applyHeat(particles, m, heat, dt);
    auto T = particles.attribute(kTemperature);
    auto f = particles.attribute(kMeltFraction);
    auto residual = particles.attribute(kEnthalpyResidual);
    for (std::size_t i = 0; i < particles.size(); ++i)
      if (held(i)) {
        T[i] = Ts;
        f[i] = 0.0f;
        residual[i] = 0.0f;
      }
  }
};

/// One-phase Stefan problem (liquid at Tm, surface held at Ts): the crust is s = 2 lambda sqrt(kappa t)
/// with lambda e^(lambda^2) erf(lambda) = St / sqrt(pi), St = c (Tm - Ts) / L; lambda by bisection.
inline double stefanLambda(double St) {
  double lo = 1e-6, hi = 5.0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (mid * std::exp(mid * mid) * std::erf(mid) < St / std::sqrt(std::numbers::pi) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// A material with rho = c = k = 1 (kappa = 1 in lattice units), latent heat L, solidus Tm.
inline MaterialSettings unitMaterial(double L, double Tm) {
  MaterialSettings m;
  m.density = m.heatCapacity = m.conductivity = 1.0;
  m.latentHeat = L;
  m.solidusTemperature = Tm;
  m.eruptionTemperature = Tm + 1000.0;
  return m;
}

}  // namespace molten::testing
