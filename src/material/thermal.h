#pragma once
// Heat transfer between particles and to their surroundings, as free sub-steps over the
// ParticleSet's "temperature" and "melt_fraction" attributes (docs/thermal.md). Each sub-step adds
// a power (W, per unit depth in 2D) to a per-particle heat scratch; applyHeat then integrates it
// explicitly with the latent heat of solidification (enthalpy method).
#include <span>
#include <vector>

#include "core/attributes.h"
#include "core/collider.h"
#include "core/kernels.h"
#include "core/neighbor_grid.h"
#include "core/particles.h"
#include "material/material.h"

namespace molten {

inline constexpr double kStefanBoltzmann = 5.670374419e-8;  ///< W/m^2/K^4 (CODATA 2018)


/// Surface losses of free-surface particles: radiation eps sigma (T^4 - Ta^4) and convection
/// h_c (T - Ta), over an estimated exposed area (exposure in [0, 1] times spacing^(D-1)).
struct SurfaceLoss {
  double ambientTemperature = 300.0;  ///< T_a, K, > 0
  bool radiation = true;
  double convection = 8.7;            ///< h_c, W/m^2/K, >= 0 (FLOWGO, 5 m/s wind)
};

/// A collider held at a fixed temperature (a heat sink or source).
template <int D>
struct ThermalContact {
  const Collider<D>* collider = nullptr;
  double temperature = 300.0;  ///< K
  double conductance = 0.0;    ///< W/m^2/K, contact heat-transfer coefficient
  double reach = 0.0;          ///< m: particles closer than this to the surface exchange heat
};

/// SPH summation density rho_i = sum_j m_j W_ij (self included), kg/m^3.
template <int D>
void summationDensity(const ParticleSet<D>& p, const NeighborGrid<D>& grid, const CubicSplineKernel<D>& W,
                      std::vector<double>& rho);

/// Cleary & Monaghan 1999 conduction, added to heat (W). calibration scales the conductivity by
/// 1 / latticeConductionFactor (1: the paper's form as printed).
template <int D>
void conductHeat(const ParticleSet<D>& p, const NeighborGrid<D>& grid, const CubicSplineKernel<D>& W,
                 const MaterialSettings& m, std::span<const double> rho, std::span<double> heat,
                 double calibration = 1.0);

/// Exposure of each particle in [0, 1]: 0 inside the bulk, 1 at a flat free surface (or alone),
/// from its summation density between the lattice values of a full and a half-space neighbourhood.
template <int D>
void surfaceExposure(const ParticleSet<D>& p, std::span<const double> rho, double spacing,
                     const CubicSplineKernel<D>& W, std::vector<double>& exposure);

/// Radiation and convection from exposed particles, added to heat (W).
template <int D>
void surfaceHeatLoss(const ParticleSet<D>& p, const MaterialSettings& m, const SurfaceLoss& loss,
                     std::span<const double> exposure, double spacing, std::span<double> heat);

/// Exchange with colliders held at a temperature, added to heat (W).
template <int D>
void contactHeatExchange(const ParticleSet<D>& p, std::span<const ThermalContact<D>> contacts,
                         double spacing, std::span<double> heat);

/// Integrates heat over dt with the enthalpy method h = c T + f L (isothermal release of the
/// latent heat at the solidus): updates temperature and melt_fraction. Temperatures are floats;
/// what rounding them loses is kept in "enthalpy_residual" (if present) and carried to the next
/// step (a compensated update), so that fluxes smaller than a float step of T are not lost.
template <int D>
void applyHeat(ParticleSet<D>& p, const MaterialSettings& m, std::span<const double> heat, double dt);

/// Total thermal energy sum_i m_i (c T_i + f_i L + residual_i), J (conserved by conductHeat).
template <int D>
double thermalEnergy(const ParticleSet<D>& p, const MaterialSettings& m);

/// What the conduction sum gives for kappa on the rest lattice, as a fraction of the true kappa
/// (evaluated for T = x^2 with summation densities). With the cubic spline at h = 2 s it is 0.979
/// in 2D: the eta^2 = 0.01 h^2 term and the kernel's second moment on a lattice. The error does not
/// shrink with s at fixed h/s, so the thermal stage divides it out (as Clavet's rest density is
/// measured on the lattice); energy conservation is unaffected (a constant factor).
double latticeConductionFactor(int dimension, double spacing, double h);

}  // namespace molten
