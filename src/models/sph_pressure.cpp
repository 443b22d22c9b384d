// DFSPH pressure solves (Bender & Koschier 2017, "Divergence-free SPH for incompressible and
// viscous fluids", IEEE TVCG 23(3)), in densities normalised by rho0 and lattice-corrected rest
// volumes V_j = m_j / (rho0 c). Boundary particles (Akinci 2012) add V_b W_ib to the density and
// take the pressure of the fluid particle they meet (kappa_b = kappa_i, BK17 Sec. 5).
#include <algorithm>
#include <cmath>

#include "core/parallel.h"
#include "models/sph.h"

namespace molten {
namespace {

template <int D>
double neighbourVolume(const SphPairs<D>& pairs, const SphBoundary<D>& boundary, const SphScratch<D>& s,
                       std::uint32_t k) {
  const std::uint32_t j = pairs.j[k];
  return pairs.isBoundary(k) ? boundary.volume[j - pairs.fluidCount] : s.volume[j];
}

/// Drho_i/Dt / rho0 = sum_j V_j (v_i - v_j) . gradW_ij (BK17 eq. 9), boundary v_j = the collider's.
template <int D>
double densityRate(const SphPairs<D>& pairs, const SphBoundary<D>& boundary, const SphScratch<D>& s,
                   std::span<const Vec<D>> v, std::uint32_t i) {
  double rate = 0.0;
  for (std::uint32_t k = pairs.begin(i); k < pairs.end(i); ++k) {
    const std::uint32_t j = pairs.j[k];
    const Vec<D> vj = pairs.isBoundary(k) ? s.boundaryVelocity[j - pairs.fluidCount] : v[j];
    rate += neighbourVolume(pairs, boundary, s, k) * pairs.dWr[k] * dot(v[i] - vj, pairs.xij[k]);
  }
  return rate;
}

}  // namespace

// BK17 eq. 6 and the factor alpha_i (eq. 11) in volume form: denominator
// |sum_j V_j gradW_ij|^2 + sum_{fluid j} V_i V_j |gradW_ij|^2.
template <int D>
void computeDensities(const SphPairs<D>& pairs, const SphBoundary<D>& boundary,
                      const CubicSplineKernel<D>& W, SphScratch<D>& s) {
  const std::size_t n = pairs.fluidCount;
  s.density.resize(n);
  s.pressureDenominator.resize(n);
  parallelFor(0, n, [&](std::size_t i) {
    double rho = s.volume[i] * W.W(0.0), self = 0.0;
    Vec<D> sum{};
    for (std::uint32_t k = pairs.begin(std::uint32_t(i)); k < pairs.end(std::uint32_t(i)); ++k) {
      const double V = neighbourVolume(pairs, boundary, s, k);
      rho += V * pairs.W[k];
      const Vec<D> g = pairs.xij[k] * (V * pairs.dWr[k]);
      sum += g;
      if (!pairs.isBoundary(k)) self += s.volume[i] * V * pairs.dWr[k] * pairs.dWr[k] * squaredNorm(pairs.xij[k]);
    }
    s.density[i] = rho;
    s.pressureDenominator[i] = squaredNorm(sum) + self;
  }, 512);
}

// Jacobi iterations of BK17 Alg. 3 (constant density: e_i = rho*_i - 1 with rho*_i = rho_i + dt
// Drho/Dt) or Alg. 2 (divergence: e_i = dt Drho/Dt). Only compression is corrected (free surface).
// kappa_i = e_i / (dt^2 denominator_i); v_i -= dt sum_j V_j (kappa_i + kappa_j) gradW_ij.
template <int D>
int solvePressure(bool divergence, const SphPairs<D>& pairs, const SphBoundary<D>& boundary,
                  std::span<Vec<D>> v, double dt, double tolerance, int maxIterations, double relaxation,
                  SphScratch<D>& s, double& error) {
  const std::size_t n = pairs.fluidCount;
  s.kappa.assign(n, 0.0);
  const int minIterations = divergence ? 1 : 2;
  int it = 0;
  error = 0.0;
  for (; it < maxIterations; ++it) {
    const double sumError = parallelSum<double>(n, 0.0, [&](std::size_t i) {
      const double rate = densityRate<D>(pairs, boundary, s, std::span<const Vec<D>>(v), std::uint32_t(i));
      const double predicted = s.density[i] + dt * rate;
      // Divergence: only particles that would end compressed (not the thin free surface).
      const double e = divergence ? (predicted > 1.0 ? dt * std::max(rate, 0.0) : 0.0)
                                  : std::max(predicted - 1.0, 0.0);
      const double denom = s.pressureDenominator[i];
      s.kappa[i] = denom > 1e-300 ? relaxation * e / (dt * dt * denom) : 0.0;
      return e;
    });
    error = n ? sumError / double(n) : 0.0;
    if (!std::isfinite(error)) return it;
    if (it >= minIterations && error <= tolerance) break;
    parallelFor(0, n, [&](std::size_t i) {
      Vec<D> dv{};
      for (std::uint32_t k = pairs.begin(std::uint32_t(i)); k < pairs.end(std::uint32_t(i)); ++k) {
        const std::uint32_t j = pairs.j[k];
        const double kj = pairs.isBoundary(k) ? 0.0 : s.kappa[j];
        dv += pairs.xij[k] * (neighbourVolume(pairs, boundary, s, k) * (s.kappa[i] + kj) * pairs.dWr[k]);
      }
      v[i] -= dv * dt;
    }, 512);
  }
  return it;
}

#define MOLTEN_INSTANTIATE_SPH_PRESSURE(D)                                                              \
  template void computeDensities<D>(const SphPairs<D>&, const SphBoundary<D>&,                          \
                                    const CubicSplineKernel<D>&, SphScratch<D>&);                       \
  template int solvePressure<D>(bool, const SphPairs<D>&, const SphBoundary<D>&, std::span<Vec<D>>,     \
                                double, double, int, double, SphScratch<D>&, double&);

MOLTEN_INSTANTIATE_SPH_PRESSURE(2)
MOLTEN_INSTANTIATE_SPH_PRESSURE(3)

}  // namespace molten
