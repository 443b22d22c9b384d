#pragma once
// Material properties of a cooling lava (or an analogue fluid), in SI units. Laws and constants:
// docs/thermal.md and shared/docs/lava_physics.md §2. A preset (materials/*.json) fills this
// struct; a scene may override any field. Plain data with defaults; validateMaterial checks it.
#include <string>

#include "core/result.h"

namespace molten {

enum class ViscosityLaw {
  Vft,        ///< Giordano, Russell & Dingwell 2008: log10 mu = A + B / (T - C)
  Arrhenius,  ///< Dragoni 1989: mu = mu_ref exp(b (T_ref - T))
};
enum class CrystalLaw {
  None,
  EinsteinRoscoe,  ///< mu_r = (1 - phi / phi_m)^-2.5 with phi_m = 1 / 1.51 (lava_physics.md §2)
};
enum class YieldLaw {
  None,
  Ryerson,  ///< Ryerson et al. 1988: tau0 = 6500 phi^2.85 Pa
  Dragoni,  ///< Dragoni 1989: tau0 = 0.01 (exp(0.08 (T_erupt - T)) - 1) Pa
};

struct MaterialSettings {
  std::string name = "custom";
  double density = 2600.0;               ///< kg/m^3, > 0
  double heatCapacity = 1150.0;          ///< J/kg/K, > 0
  double conductivity = 1.5;             ///< W/m/K, >= 0
  double emissivity = 0.95;              ///< 1, [0, 1]
  double eruptionTemperature = 1423.0;   ///< K, > solidus: default emission temperature
  double solidusTemperature = 1253.0;    ///< K, > 0: particles freeze below it
  double latentHeat = 3.5e5;             ///< J/kg, >= 0: released at the solidus
  ViscosityLaw viscosityLaw = ViscosityLaw::Vft;
  double vftA = -4.55;                   ///< log10(Pa s)
  double vftB = 5405.0;                  ///< K
  double vftC = 616.0;                   ///< K, < solidus (the law diverges at T = C)
  double referenceViscosity = 100.0;     ///< Pa s, > 0: Arrhenius mu at referenceTemperature
  double referenceTemperature = 1423.0;  ///< K, > 0
  double arrheniusSlope = 0.04;          ///< 1/K, >= 0: Arrhenius b
  CrystalLaw crystalLaw = CrystalLaw::None;
  double liquidusTemperature = 1423.0;   ///< K: phi = 0 above it, rising linearly to maxCrystals
  double maxCrystals = 0.5;              ///< 1, [0, 0.66): phi at the solidus
  YieldLaw yieldLaw = YieldLaw::None;
  double maxViscosity = 1e12;            ///< Pa s, > 0: cap (the laws diverge near C / phi_m)
};

/// Checks ranges and consistency. The message starts with the offending key (scene spelling), so
/// the scene layer can prefix the file and path: "solidus_temperature: must be below ...".
Status validateMaterial(const MaterialSettings& m);

/// Thermal diffusivity kappa = k / (rho c), m^2/s.
inline double diffusivity(const MaterialSettings& m) {
  return m.conductivity / (m.density * m.heatCapacity);
}

}  // namespace molten
