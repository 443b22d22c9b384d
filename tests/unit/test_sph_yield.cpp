// Papanastasiou-regularised Bingham viscosity of the SPH model (computeViscosities).
#include <gtest/gtest.h>

#include <cmath>

#include "../physics/sph_fixtures.h"
#include "models/sph.h"

namespace molten {
namespace {

/// Effective viscosity at the centre of a lattice block in simple shear v = (a y, 0): gamma = a.
double centreViscosity(double a, double tau0, double mu, double m) {
  const double s = 0.05;
  SphSettings settings;
  settings.particleSpacing = s;
  settings.radius = 2.0 * s;
  settings.restDensity = 1000.0;
  settings.viscosity = mu;
  settings.yieldStress = tau0;
  settings.regularisation = m;
  ParticleSet<2> p;
  std::uint32_t centre = 0;
  for (int i = 0; i < 21; ++i)
    for (int j = 0; j < 21; ++j) {
      const std::uint32_t k = p.add(Vec2{{i * s, j * s}}, Vec2{{a * j * s, 0.0}}, 1000.0 * s * s);
      if (i == 10 && j == 10) centre = k;
    }
  return test::prepareViscosity<2>(p, settings, 1000.0, s).scratch.viscosity[centre];
}

TEST(SphYield, ShearGivesPapanastasiouViscosity) {
  const double mu = 10.0, tau0 = 100.0, m = 100.0;
  for (double a : {0.5, 2.0, 20.0}) {
    const double expected = mu + tau0 * (1.0 - std::exp(-m * a)) / a;
    EXPECT_NEAR(centreViscosity(a, tau0, mu, m) / expected, 1.0, 0.02) << "shear rate " << a;
  }
}

TEST(SphYield, RestingMaterialIsCappedAndNewtonianWithoutYieldStress) {
  EXPECT_DOUBLE_EQ(centreViscosity(0.0, 100.0, 10.0, 1e9), 1e7);  // tau0 m = 1e11 > the 1e7 cap
  EXPECT_DOUBLE_EQ(centreViscosity(3.0, 0.0, 10.0, 100.0), 10.0);
}

}  // namespace
}  // namespace molten
