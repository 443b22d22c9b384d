// Papanastasiou-regularised Bingham viscosity of the SPH model (computeViscosities).
#include <gtest/gtest.h>

#include <cmath>

#include "../physics/sph_fixtures.h"
#include "core/attributes.h"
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

// The thermal stage's per-particle "viscosity" and "yield_stress" (mu(T), tau0(T)) win over the
// model's constants, particle by particle.
TEST(SphYield, PerParticleViscosityAndYieldStressDriveTheEffectiveViscosity) {
  const double s = 0.05, a = 2.0, m = 100.0;
  SphSettings settings;
  settings.particleSpacing = s;
  settings.radius = 2.0 * s;
  settings.viscosity = 1.0;  // unused: every particle carries its own
  settings.regularisation = m;
  ParticleSet<2> p;
  for (int i = 0; i < 21; ++i)
    for (int j = 0; j < 21; ++j) p.add(Vec2{{i * s, j * s}}, Vec2{{a * j * s, 0.0}}, 1000.0 * s * s);
  auto mu = p.addAttribute(kViscosity, 0.0f);
  auto tau = p.addAttribute(kYieldStress, 0.0f);
  const std::uint32_t hot = 10 * 21 + 10, cold = 11 * 21 + 10;  // neighbours at the block's centre
  for (std::size_t i = 0; i < p.size(); ++i) {
    mu[i] = i == cold ? 5e3f : 50.0f;
    tau[i] = i == cold ? 400.0f : 0.0f;
  }
  const auto v = test::prepareViscosity<2>(p, settings, 1000.0, s);
  EXPECT_NEAR(v.scratch.viscosity[hot], 50.0, 1e-9);
  const double expected = 5e3 + 400.0 * (1.0 - std::exp(-m * a)) / a;
  EXPECT_NEAR(v.scratch.viscosity[cold] / expected, 1.0, 0.02);
}

}  // namespace
}  // namespace molten
