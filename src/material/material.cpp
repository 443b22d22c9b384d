#include "material/material.h"

#include <cmath>
#include <cstdio>
#include <string>

namespace molten {
namespace {

Status fail(const std::string& key, const std::string& problem) { return Error{key + ": " + problem}; }

std::string kelvin(double T) {
  char text[32];
  std::snprintf(text, sizeof text, "%g K", T);
  return text;
}

Status checkThermal(const MaterialSettings& m) {
  if (!(m.density > 0.0)) return fail("density", "must be > 0 kg/m^3");
  if (!(m.heatCapacity > 0.0)) return fail("heat_capacity", "must be > 0 J/kg/K");
  if (!(m.conductivity >= 0.0)) return fail("conductivity", "must be >= 0 W/m/K");
  if (!(m.emissivity >= 0.0 && m.emissivity <= 1.0)) return fail("emissivity", "must be in [0, 1]");
  if (!(m.latentHeat >= 0.0)) return fail("latent_heat", "must be >= 0 J/kg");
  if (!(m.solidusTemperature > 0.0)) return fail("solidus_temperature", "must be > 0 K");
  if (!(m.solidusTemperature < m.eruptionTemperature))
    return fail("solidus_temperature", "must be below eruption_temperature (" + kelvin(m.eruptionTemperature) + ")");
  return okStatus();
}

Status checkRheology(const MaterialSettings& m) {
  if (m.viscosityLaw == ViscosityLaw::Vft && !(m.vftC < m.solidusTemperature))
    return fail("vft_c", "must be below solidus_temperature (VFT diverges at T = C)");
  if (m.viscosityLaw == ViscosityLaw::Arrhenius) {
    if (!(m.referenceViscosity > 0.0)) return fail("reference_viscosity", "must be > 0 Pa s");
    if (!(m.referenceTemperature > 0.0)) return fail("reference_temperature", "must be > 0 K");
    if (!(m.arrheniusSlope >= 0.0)) return fail("arrhenius_slope", "must be >= 0 1/K");
  }
  if (m.crystalLaw != CrystalLaw::None || m.yieldLaw == YieldLaw::Ryerson) {
    if (!(m.maxCrystals >= 0.0 && m.maxCrystals < 1.0 / 1.51))
      return fail("max_crystals", "must be in [0, 0.662) (Einstein-Roscoe packing limit 1/1.51)");
    if (!(m.liquidusTemperature > m.solidusTemperature))
      return fail("liquidus_temperature", "must be above solidus_temperature");
  }
  if (!(m.maxViscosity > 0.0)) return fail("max_viscosity", "must be > 0 Pa s");
  return okStatus();
}

}  // namespace

Status validateMaterial(const MaterialSettings& m) {
  if (Status s = checkThermal(m); !s) return s;
  return checkRheology(m);
}

}  // namespace molten
