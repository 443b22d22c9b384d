#include "material/rheology.h"

#include <algorithm>
#include <cmath>

namespace molten {

double meltViscosity(const MaterialSettings& m, double temperature) {
  if (m.viscosityLaw == ViscosityLaw::Arrhenius)  // Dragoni 1989
    return m.referenceViscosity * std::exp(m.arrheniusSlope * (m.referenceTemperature - temperature));
  // Giordano, Russell & Dingwell 2008, EPSL 271: log10 mu = A + B / (T - C). Below C the law has
  // no meaning; the cap in viscosity() takes over.
  const double span = temperature - m.vftC;
  if (span <= 0.0) return m.maxViscosity;
  return std::pow(10.0, m.vftA + m.vftB / span);
}

double crystalFraction(const MaterialSettings& m, double temperature) {
  if (temperature >= m.liquidusTemperature) return 0.0;
  if (temperature <= m.solidusTemperature) return m.maxCrystals;
  const double s = (m.liquidusTemperature - temperature) / (m.liquidusTemperature - m.solidusTemperature);
  return s * m.maxCrystals;
}

double relativeViscosity(const MaterialSettings& m, double phi) {
  if (m.crystalLaw == CrystalLaw::None) return 1.0;
  // Einstein-Roscoe: mu_r = (1 - 1.51 phi)^-2.5 (lava_physics.md §2)
  const double base = 1.0 - 1.51 * phi;
  return base > 0.0 ? std::pow(base, -2.5) : HUGE_VAL;
}

double viscosity(const MaterialSettings& m, double temperature) {
  const double phi = m.crystalLaw == CrystalLaw::None ? 0.0 : crystalFraction(m, temperature);
  const double mu = meltViscosity(m, temperature) * relativeViscosity(m, phi);
  return std::min(mu, m.maxViscosity);
}

double yieldStress(const MaterialSettings& m, double temperature) {
  switch (m.yieldLaw) {
    case YieldLaw::None: return 0.0;
    case YieldLaw::Ryerson:  // Ryerson et al. 1988: tau0 = 6500 phi^2.85 Pa
      return 6500.0 * std::pow(crystalFraction(m, temperature), 2.85);
    case YieldLaw::Dragoni:  // Dragoni 1989: tau0 = 0.01 (exp(0.08 (T0 - T)) - 1) Pa, T0 eruption
      return 0.01 * (std::exp(0.08 * std::max(0.0, m.eruptionTemperature - temperature)) - 1.0);
  }
  return 0.0;
}

}  // namespace molten
