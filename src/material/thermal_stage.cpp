#include "material/thermal_stage.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "core/kernels.h"
#include "core/parallel.h"
#include "material/rheology.h"

namespace molten {

template <int D>
void updateMaterialState(ParticleSet<D>& p, const ThermalSettings& s, std::size_t begin, std::size_t end) {
  const MaterialSettings& m = s.material;
  const auto T = p.attribute(kTemperature);
  const auto f = p.attribute(kMeltFraction);
  const auto age = p.ages();
  auto state = p.attribute(kState);
  auto mu = p.attribute(kViscosity);
  auto tau = p.attribute(kYieldStress);
  parallelFor(begin, end, [&](std::size_t i) {
    const bool frozen = f[i] <= 0.0f || double(age[i]) >= s.solidifyAge;
    if (frozen) state[i] = 1.0f;
    else if (s.remelt) state[i] = 0.0f;
    mu[i] = float(viscosity(m, T[i]));
    tau[i] = float(yieldStress(m, T[i]));
  }, 1024);
  for (const CoefficientCurve& c : s.coefficients) {
    auto value = p.attribute(c.attribute);
    parallelFor(begin, end, [&](std::size_t i) {
      value[i] = float(c.curve(c.curve.input == CurveInput::Age ? double(age[i]) : double(T[i])));
    }, 4096);
  }
}

template <int D>
ThermalStage<D>::ThermalStage(const ThermalSettings& settings, double spacing, double kernelRadius)
    : settings_(settings), spacing_(spacing), kernelRadius_(kernelRadius) {
  if (settings_.contactConductance <= 0.0)
    settings_.contactConductance = 2.0 * settings_.material.conductivity / spacing_;
}

template <int D>
void ThermalStage<D>::attach(ParticleSet<D>& p) const {
  const MaterialSettings& m = settings_.material;
  const double T0 = m.eruptionTemperature;
  p.addAttribute(kTemperature, float(T0));
  p.addAttribute(kMeltFraction, 1.0f);
  p.addAttribute(kEnthalpyResidual, 0.0f);
  p.addAttribute(kState, 0.0f);
  p.addAttribute(kViscosity, float(viscosity(m, T0)));
  p.addAttribute(kYieldStress, float(yieldStress(m, T0)));
  for (const CoefficientCurve& c : settings_.coefficients)
    p.addAttribute(c.attribute, float(c.curve(c.curve.input == CurveInput::Age ? 0.0 : T0)));
}

template <int D>
void ThermalStage<D>::initialise(ParticleSet<D>& p, std::size_t begin, double T) const {
  auto temperature = p.attribute(kTemperature);
  auto melt = p.attribute(kMeltFraction);
  auto residual = p.attribute(kEnthalpyResidual);
  const bool molten = T >= settings_.material.solidusTemperature;
  for (std::size_t i = begin; i < p.size(); ++i) {
    temperature[i] = float(T);
    melt[i] = molten ? 1.0f : 0.0f;
    residual[i] = 0.0f;
  }
  updateMaterialState(p, settings_, begin, p.size());
}

template <int D>
void ThermalStage<D>::beforeModelStep(const ParticleSet<D>& p) {
  startPositions_.assign(p.positions().begin(), p.positions().end());
  startIds_.assign(p.ids().begin(), p.ids().end());
  startLayout_ = p.layoutVersion();
}

// Solid particles are static: whatever the model did to them this step is undone. Models that
// know "state" (Clavet) already give them no share of pair corrections (infinite mass).
template <int D>
void ThermalStage<D>::holdSolids(ParticleSet<D>& p) const {
  const auto state = p.attribute(kState);
  auto x = p.positions();
  auto v = p.velocities();
  if (p.layoutVersion() == startLayout_ && startPositions_.size() == p.size()) {
    parallelFor(0, p.size(), [&](std::size_t i) {
      if (state[i] < 0.5f) return;
      x[i] = startPositions_[i];
      v[i] = Vec<D>{};
    }, 4096);
    return;
  }
  // The model reordered, added or removed particles (the SPH model puts prescribed particles last
  // for a caller without Simulation's sort): each solid goes back to its own start by id; one
  // added during the step has none and stays.
  std::vector<std::uint32_t> byId(startIds_.size());
  for (std::uint32_t k = 0; k < byId.size(); ++k) byId[k] = k;
  std::sort(byId.begin(), byId.end(), [&](std::uint32_t a, std::uint32_t b) { return startIds_[a] < startIds_[b]; });
  const auto ids = p.ids();
  parallelFor(0, p.size(), [&](std::size_t i) {
    if (state[i] < 0.5f) return;
    const auto at = std::lower_bound(byId.begin(), byId.end(), ids[i],
                                     [&](std::uint32_t k, std::uint32_t id) { return startIds_[k] < id; });
    if (at == byId.end() || startIds_[*at] != ids[i]) return;
    x[i] = startPositions_[*at];
    v[i] = Vec<D>{};
  }, 4096);
}

template <int D>
void ThermalStage<D>::transferHeat(ParticleSet<D>& p, std::span<const Collider<D>> colliders, double dt, int steps) {
  const CubicSplineKernel<D> W{kernelRadius_};
  grid_.build(p.positions(), kernelRadius_);  // the positions, densities and exposure hold over the sub-steps
  summationDensity(p, grid_, W, rho_);
  surfaceExposure(p, rho_, spacing_, W, exposure_);
  std::vector<ThermalContact<D>> contacts;
  for (const ColliderTemperature& c : settings_.colliders)
    contacts.push_back({&colliders[c.collider], c.temperature, settings_.contactConductance, spacing_});
  for (int k = 0; k < steps; ++k) {
    heat_.assign(p.size(), 0.0);
    if (settings_.conduction)
      conductHeat(p, grid_, W, settings_.material, rho_, heat_, 1.0 / latticeConductionFactor(D, spacing_, kernelRadius_));
    surfaceHeatLoss(p, settings_.material, settings_.surface, exposure_, spacing_, heat_);
    contactHeatExchange<D>(p, contacts, spacing_, heat_);
    applyHeat(p, settings_.material, heat_, dt / steps);
  }
}

// Explicit Euler limits (per particle of side s, heat capacity rho c s^D): conduction
// dt <= s^2 / (2 D kappa) (FTCS on the lattice), taken at 0.1 s^2 / kappa for the kernel's wider
// stencil and the enthalpy steps; a face exchange of conductance g (radiation linearised,
// 4 eps sigma T^3; convection h_c; contact G) dt <= rho c s / g, taken at half of it.
template <int D>
double ThermalStage<D>::stableStep(const ParticleSet<D>& p) const {
  const MaterialSettings& m = settings_.material;
  const auto T = p.attribute(kTemperature);
  const double hottest = std::max(m.eruptionTemperature,
                                  parallelMax(T.size(), 0.0, [&](std::size_t i) { return double(T[i]); }));
  const double capacity = m.density * m.heatCapacity * spacing_;  // J/K per m^2 of face
  double limit = std::numeric_limits<double>::infinity();
  if (settings_.conduction && m.conductivity > 0.0) limit = 0.1 * spacing_ * spacing_ / diffusivity(m);
  double g = settings_.surface.convection;
  if (settings_.surface.radiation) g += 4.0 * m.emissivity * kStefanBoltzmann * std::pow(hottest, 3);
  if (!settings_.colliders.empty()) g = std::max(g, settings_.contactConductance);
  if (g > 0.0) limit = std::min(limit, 0.5 * capacity / g);
  return limit;
}

template <int D>
ThermalReport ThermalStage<D>::afterModelStep(ParticleSet<D>& p, std::span<const Collider<D>> colliders,
                                              double dt) {
  holdSolids(p);
  const auto T = p.attribute(kTemperature);
  before_.assign(T.begin(), T.end());
  const double thermalDt = dt * settings_.timeScale, limit = stableStep(p);
  const double needed = std::ceil(thermalDt / limit - 1e-9);
  if (!(needed <= kMaxThermalSubSteps)) {  // NaN-safe: refuse, transfer nothing
    ThermalReport r = report(p);
    r.failure = fmt::format(
        "the thermal step (thermal.time_scale x dt = {:.3g} s) is {:.3g} times its stability limit {:.3g} s, "
        "more than {} explicit sub-steps: lower thermal.time_scale to at most {:.3g} (or the time step)",
        thermalDt, thermalDt / limit, limit, kMaxThermalSubSteps, settings_.timeScale * kMaxThermalSubSteps * limit / thermalDt);
    return r;
  }
  const int steps = std::max(1, int(needed));
  transferHeat(p, colliders, thermalDt, steps);
  updateMaterialState(p, settings_, 0, p.size());
  ThermalReport r = report(p);
  r.subSteps = steps;
  r.maxTemperatureStep = parallelMax(p.size(), 0.0, [&](std::size_t i) { return std::abs(T[i] - before_[i]); });
  return r;
}

template <int D>
ThermalReport ThermalStage<D>::report(const ParticleSet<D>& p) const {
  ThermalReport r;
  if (p.empty()) return r;
  const auto T = p.attribute(kTemperature);
  const auto state = p.attribute(kState);
  const auto mu = p.attribute(kViscosity);
  const double n = double(p.size());
  r.meanTemperature = parallelSum<double>(p.size(), 0.0, [&](std::size_t i) { return double(T[i]); }) / n;
  r.solidFraction = parallelSum<double>(p.size(), 0.0, [&](std::size_t i) { return double(state[i]); }) / n;
  r.meanViscosity = parallelSum<double>(p.size(), 0.0, [&](std::size_t i) { return double(mu[i]); }) / n;
  return r;
}

template void updateMaterialState<2>(ParticleSet<2>&, const ThermalSettings&, std::size_t, std::size_t);
template void updateMaterialState<3>(ParticleSet<3>&, const ThermalSettings&, std::size_t, std::size_t);
template class ThermalStage<2>;
template class ThermalStage<3>;

}  // namespace molten
