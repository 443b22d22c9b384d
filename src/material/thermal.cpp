#include "material/thermal.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "core/lattice.h"
#include "core/parallel.h"

namespace molten {

template <int D>
void summationDensity(const ParticleSet<D>& p, const NeighborGrid<D>& grid, const CubicSplineKernel<D>& W,
                      std::vector<double>& rho) {
  const auto x = p.positions();
  const auto m = p.masses();
  rho.assign(p.size(), 0.0);
  const double w0 = W.W(0.0);
  parallelFor(0, p.size(), [&](std::size_t i) {
    double sum = m[i] * w0;
    for (std::uint32_t j : grid.neighbors(std::uint32_t(i))) sum += m[j] * W.W(norm(x[i] - x[j]));
    rho[i] = sum;
  }, 256);
}

// Cleary & Monaghan 1999 (J. Comput. Phys. 148), per unit mass:
//   c dT_i/dt = sum_j 4 m_j/(rho_i rho_j) k_i k_j/(k_i + k_j) (T_i - T_j) (x_ij . gradW_ij)/(|x_ij|^2 + eta^2)
// with eta^2 = 0.01 h^2. (lava_physics.md §3 writes rho_i c_i on the left; that is not
// dimensionally consistent with m_j/(rho_i rho_j) and the erf test fails with it.) The power
// m_i c dT_i/dt has a pair term symmetric in (i, j) times (T_i - T_j): Q_ij = -Q_ji bit for bit,
// so total energy is conserved up to the final summation. Gathered per particle (no races).
template <int D>
void conductHeat(const ParticleSet<D>& p, const NeighborGrid<D>& grid, const CubicSplineKernel<D>& W,
                 const MaterialSettings& m, std::span<const double> rho, std::span<double> heat,
                 double calibration) {
  if (m.conductivity <= 0.0) return;
  const auto x = p.positions();
  const auto mass = p.masses();
  const auto T = p.attribute(kTemperature);
  // An empty set (a vent that has not started) has an empty temperature array too.
  assert(T.size() == p.size() && rho.size() == p.size() && heat.size() == p.size());
  const double k = m.conductivity * calibration;
  const double kPair = 4.0 * (k * k) / (k + k);  // one material: 4 k_i k_j / (k_i + k_j) = 2 k
  const double eta2 = 0.01 * W.h * W.h;
  parallelFor(0, p.size(), [&](std::size_t i) {
    double q = 0.0;
    for (std::uint32_t j : grid.neighbors(std::uint32_t(i))) {
      const Vec<D> xij = x[i] - x[j];
      const double r2 = squaredNorm(xij);
      if (r2 >= W.h * W.h) continue;
      const double F = dot(xij, W.gradW(xij)) / (r2 + eta2);
      const double pair = kPair * (mass[i] * mass[j]) / (rho[i] * rho[j]);
      q += pair * (double(T[i]) - double(T[j])) * F;
    }
    heat[i] += q;
  }, 256);
}

template <int D>
void surfaceExposure(const ParticleSet<D>& p, std::span<const double> rho, double spacing,
                     const CubicSplineKernel<D>& W, std::vector<double>& exposure) {
  const double full = latticeKernelSum(W, spacing);
  const double half = latticeKernelSum(W, spacing, true);
  const double volume = std::pow(spacing, D);
  const auto m = p.masses();
  exposure.assign(p.size(), 0.0);
  parallelFor(0, p.size(), [&](std::size_t i) {
    const double s = rho[i] * volume / m[i];  // the particle's own lattice-normalised kernel sum
    exposure[i] = std::clamp((full - s) / (full - half), 0.0, 1.0);
  }, 4096);
}

// Surface loss: q = eps sigma (T^4 - Ta^4) + h_c (T - Ta) per unit exposed area (lava_physics.md §3).
template <int D>
void surfaceHeatLoss(const ParticleSet<D>& p, const MaterialSettings& m, const SurfaceLoss& loss,
                     std::span<const double> exposure, double spacing, std::span<double> heat) {
  const auto T = p.attribute(kTemperature);
  const double face = std::pow(spacing, D - 1);
  const double Ta = loss.ambientTemperature, Ta4 = Ta * Ta * Ta * Ta;
  const double epsSigma = loss.radiation ? m.emissivity * kStefanBoltzmann : 0.0;
  parallelFor(0, p.size(), [&](std::size_t i) {
    if (exposure[i] <= 0.0) return;
    const double t = T[i], t4 = t * t * t * t;
    heat[i] -= exposure[i] * face * (epsSigma * (t4 - Ta4) + loss.convection * (t - Ta));
  }, 4096);
}

// Newton cooling to a body at a set temperature, q = G (T - T_c) over one particle face.
template <int D>
void contactHeatExchange(const ParticleSet<D>& p, std::span<const ThermalContact<D>> contacts,
                         double spacing, std::span<double> heat) {
  if (contacts.empty()) return;
  const auto x = p.positions();
  const auto T = p.attribute(kTemperature);
  const double face = std::pow(spacing, D - 1);
  parallelFor(0, p.size(), [&](std::size_t i) {
    for (const ThermalContact<D>& c : contacts)
      if (c.collider->distance(x[i]) < c.reach) heat[i] -= c.conductance * face * (double(T[i]) - c.temperature);
  }, 1024);
}

// Enthalpy method: h = c T + f L per unit mass, f the melt fraction; the latent heat L is released
// at T = solidus while f falls from 1 to 0 (the idealisation of the Stefan problem, §4).
template <int D>
void applyHeat(ParticleSet<D>& p, const MaterialSettings& m, std::span<const double> heat, double dt) {
  auto T = p.attribute(kTemperature);
  auto f = p.attribute(kMeltFraction);
  auto residual = p.attribute(kEnthalpyResidual);
  const auto mass = p.masses();
  const double c = m.heatCapacity, L = m.latentHeat, Ts = m.solidusTemperature;
  parallelFor(0, p.size(), [&](std::size_t i) {
    const double carried = residual.empty() ? 0.0 : double(residual[i]);
    const double h = c * double(T[i]) + double(f[i]) * L + carried + heat[i] * dt / mass[i];
    if (h >= c * Ts + L) {
      T[i] = float((h - L) / c);
      f[i] = 1.0f;
    } else if (L > 0.0 && h > c * Ts) {
      T[i] = float(Ts);
      f[i] = float((h - c * Ts) / L);
    } else {
      T[i] = float(h / c);
      f[i] = 0.0f;
    }
    if (!residual.empty()) residual[i] = float(h - (c * double(T[i]) + double(f[i]) * L));
  }, 4096);
}

template <int D>
double thermalEnergy(const ParticleSet<D>& p, const MaterialSettings& m) {
  const auto T = p.attribute(kTemperature);
  const auto f = p.attribute(kMeltFraction);
  const auto residual = p.attribute(kEnthalpyResidual);
  const auto mass = p.masses();
  return parallelSum<double>(p.size(), 0.0, [&](std::size_t i) {
    const double carried = residual.empty() ? 0.0 : double(residual[i]);
    return mass[i] * (m.heatCapacity * double(T[i]) + double(f[i]) * m.latentHeat + carried);
  });
}

namespace {
template <int D>
double latticeConductionFactorD(double spacing, double h) {
  const CubicSplineKernel<D> W{h};
  const double S = latticeKernelSum(W, spacing), eta2 = 0.01 * h * h;
  double sum = 0.0;  // sum_j s^D 2 (T_i - T_j) F_ij for T = x^2 at x_i = 0; exact Laplacian 2
  forEachLatticeNode<D>(latticeReach(h, spacing), [&](int a, int b, int c) {
    const Vec<D> x = latticeNode<D>(a, b, c, spacing);
    const double r2 = squaredNorm(x);
    if (r2 == 0.0) return;
    sum += 2.0 * (-x[0] * x[0]) * dot(-x, W.gradW(-x)) / (r2 + eta2);
  });
  return sum * std::pow(spacing, D) / (2.0 * S * S);
}
}  // namespace

double latticeConductionFactor(int dimension, double spacing, double h) {
  return dimension == 2 ? latticeConductionFactorD<2>(spacing, h) : latticeConductionFactorD<3>(spacing, h);
}

#define MOLTEN_INSTANTIATE_THERMAL(D)                                                                    \
  template void summationDensity<D>(const ParticleSet<D>&, const NeighborGrid<D>&,                       \
                                    const CubicSplineKernel<D>&, std::vector<double>&);                  \
  template void conductHeat<D>(const ParticleSet<D>&, const NeighborGrid<D>&, const CubicSplineKernel<D>&, \
                               const MaterialSettings&, std::span<const double>, std::span<double>,      \
                               double);                                                                  \
  template void surfaceExposure<D>(const ParticleSet<D>&, std::span<const double>, double,               \
                                   const CubicSplineKernel<D>&, std::vector<double>&);                   \
  template void surfaceHeatLoss<D>(const ParticleSet<D>&, const MaterialSettings&, const SurfaceLoss&,   \
                                   std::span<const double>, double, std::span<double>);                  \
  template void contactHeatExchange<D>(const ParticleSet<D>&, std::span<const ThermalContact<D>>, double, \
                                       std::span<double>);                                               \
  template void applyHeat<D>(ParticleSet<D>&, const MaterialSettings&, std::span<const double>, double); \
  template double thermalEnergy<D>(const ParticleSet<D>&, const MaterialSettings&);

MOLTEN_INSTANTIATE_THERMAL(2)
MOLTEN_INSTANTIATE_THERMAL(3)

}  // namespace molten
