#pragma once
// The thermal stage of a simulation step, composed of the sub-steps of thermal.h and the state
// updates of solidification and rheology. Runs after the model step; reads and writes only
// ParticleSet attributes (plus per-step scratch), so any model can be combined with it.
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "core/collider.h"
#include "core/neighbor_grid.h"
#include "core/particles.h"
#include "material/curves.h"
#include "material/material.h"
#include "material/thermal.h"

namespace molten {

/// A model coefficient that follows temperature or age, stored per particle under `attribute`
/// (e.g. "clavet_linear_viscosity", read by the Clavet sub-steps as a pair average).
struct CoefficientCurve {
  std::string attribute;
  Curve curve;
};

/// A collider index (into the simulation's colliders) held at a temperature.
struct ColliderTemperature {
  std::size_t collider = 0;
  double temperature = 300.0;  ///< K
};

struct ThermalSettings {
  MaterialSettings material;
  SurfaceLoss surface;
  bool conduction = true;
  double timeScale = 1.0;          ///< 1, > 0: thermal dt = timeScale * dt (accelerated cooling)
  bool remelt = false;             ///< solid particles melt again above the solidus
  double solidifyAge = std::numeric_limits<double>::infinity();  ///< s: freeze at this age (seed mode)
  double contactConductance = 0.0; ///< W/m^2/K to colliders; 0: 2 k / spacing (wall at half a spacing)
  std::vector<ColliderTemperature> colliders;
  std::vector<CoefficientCurve> coefficients;
};

/// What a thermal step saw (for the frame report; no logging in the math).
struct ThermalReport {
  double meanTemperature = 0.0;    ///< K
  double solidFraction = 0.0;      ///< share of particles in state 1
  double meanViscosity = 0.0;      ///< Pa s
  double maxTemperatureStep = 0.0; ///< K, the largest |dT| of the step (explicit stability)
  int subSteps = 0;                ///< explicit heat steps the step took (stableStep)
  std::string failure;             ///< non-empty: the step was refused (nothing was transferred)
};

/// At most this many explicit heat sub-steps per simulation step; beyond it the stage refuses.
inline constexpr int kMaxThermalSubSteps = 1000;

template <int D>
class ThermalStage {
 public:
  /// spacing: particle spacing (areas, exposure); kernelRadius: support h of the conduction kernel.
  ThermalStage(const ThermalSettings& settings, double spacing, double kernelRadius);

  /// Adds the attributes (temperature at the eruption temperature, molten, mu of that temperature).
  void attach(ParticleSet<D>& p) const;
  /// Sets the particles [begin, size) to temperature T (emission) and their derived state.
  void initialise(ParticleSet<D>& p, std::size_t begin, double T) const;
  /// Remembers positions before the model step, so that solid particles can be held in place
  /// (by id where the model step reordered, added or removed particles).
  void beforeModelStep(const ParticleSet<D>& p);
  /// Holds solids, transfers heat over dt (times timeScale), updates state, mu and coefficients.
  ThermalReport afterModelStep(ParticleSet<D>& p, std::span<const Collider<D>> colliders, double dt);

  const ThermalSettings& settings() const { return settings_; }
  /// The longest stable explicit heat step for the particles' hottest temperature, s (thermal time).
  double stableStep(const ParticleSet<D>& p) const;

 private:
  void holdSolids(ParticleSet<D>& p) const;
  /// Transfers heat over the thermal time dt in `steps` equal explicit sub-steps.
  void transferHeat(ParticleSet<D>& p, std::span<const Collider<D>> colliders, double dt, int steps);
  ThermalReport report(const ParticleSet<D>& p) const;

  ThermalSettings settings_;
  double spacing_, kernelRadius_;
  NeighborGrid<D> grid_;
  std::vector<Vec<D>> startPositions_;  // per-step scratch
  std::vector<std::uint32_t> startIds_;  // and the particles' ids, for a model that reorders them
  std::uint64_t startLayout_ = 0;
  std::vector<double> rho_, exposure_, heat_, before_;
};

/// Solidification and rheology of the particles [begin, end): state (freeze below the solidus or
/// past solidifyAge; re-melt only if enabled), viscosity and yield stress, coefficient curves.
template <int D>
void updateMaterialState(ParticleSet<D>& p, const ThermalSettings& s, std::size_t begin, std::size_t end);

extern template class ThermalStage<2>;
extern template class ThermalStage<3>;

}  // namespace molten
