#pragma once
// Temperature- and crystal-dependent rheology mu(T, phi) and yield strength tau0 (lava_physics.md
// §2). Pure functions of a MaterialSettings; temperatures in K, viscosities in Pa s.
#include "material/material.h"

namespace molten {

/// Viscosity of the crystal-free melt at T (VFT or Arrhenius), uncapped.
double meltViscosity(const MaterialSettings& m, double temperature);
/// Crystal volume fraction: 0 above the liquidus, linear to maxCrystals at the solidus, constant below.
double crystalFraction(const MaterialSettings& m, double temperature);
/// Relative viscosity of the suspension (1 without a crystal law).
double relativeViscosity(const MaterialSettings& m, double phi);
/// Dynamic viscosity mu(T, phi(T)), capped at maxViscosity.
double viscosity(const MaterialSettings& m, double temperature);
/// Yield strength tau0 at T, Pa (0 without a yield law).
double yieldStress(const MaterialSettings& m, double temperature);

}  // namespace molten
