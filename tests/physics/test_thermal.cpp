// Heat transfer against closed forms (shared/docs/lava_physics.md §4): radiative cooling of a
// parcel, conduction into a half-space (erf), Stefan crust growth, contact cooling, and exact
// energy conservation of the conduction sub-step.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "material/thermal_stage.h"
#include "thermal_fixtures.h"

namespace molten {
namespace {

using testing::stefanLambda;

using testing::Strip;
using testing::unitMaterial;

// A lone particle is a parcel of thickness d = spacing with one exposed face:
// dT/dt = -eps sigma T^4 / (rho c d), so T = T0 (1 + 3 k T0^3 t)^(-1/3), k = eps sigma / (rho c d).
TEST(ThermalClosedForm, RadiativeCoolingOfAParcel) {
  ThermalSettings s;
  s.material.density = 2700.0;
  s.material.heatCapacity = 1150.0;
  s.material.emissivity = 0.95;
  s.material.latentHeat = 0.0;
  s.material.solidusTemperature = 100.0;  // no phase change on the way
  s.surface = {.ambientTemperature = 1e-6, .radiation = true, .convection = 0.0};
  const double d = 0.01, T0 = 1400.0, dt = 0.1;
  ThermalStage<3> stage(s, d, 2.0 * d);
  ParticleSet<3> p;
  stage.attach(p);
  p.add(Vec<3>{}, Vec<3>{}, s.material.density * d * d * d);
  stage.initialise(p, 0, T0);
  const double k = s.material.emissivity * kStefanBoltzmann / (s.material.density * s.material.heatCapacity * d);
  long step = 0;
  for (double t : {50.0, 200.0, 500.0, 1000.0}) {
    for (; step * dt < t - 0.5 * dt; ++step) (void)stage.afterModelStep(p, {}, dt);
    const double exact = T0 * std::pow(1.0 + 3.0 * k * T0 * T0 * T0 * t, -1.0 / 3.0);
    const double sim = p.attribute(kTemperature)[0];
    EXPECT_LT(std::abs(sim / exact - 1.0), 0.005) << "t = " << t << " s: " << sim << " K vs " << exact << " K";
    std::printf("radiative parcel t=%.0f s: T=%.3f K, exact %.3f K, error %.4f %%\n", t, sim, exact,
                100.0 * std::abs(sim / exact - 1.0));
  }
  EXPECT_LT(p.attribute(kTemperature)[0], 0.6 * T0);  // it really cooled
}

// T = Ts + (T0 - Ts) erf(x / (2 sqrt(kappa t))), kappa = 1: NRMSE over the middle rows.
double halfSpaceError(int refine) {
  const double s = 1.0 / refine, Ts = 300.0, T0 = 1400.0, dt = 0.05 * s * s;
  Strip strip(s, 60 * refine, 30 * refine, 1.0, float(T0), 1.0f);
  const MaterialSettings m = unitMaterial(0.0, 1.0);
  const double t = 64.0;  // 2 sqrt(kappa t) = 16 (coarse spacings)
  const long steps = std::lround(t / dt);
  for (long n = 0; n < steps; ++n) strip.step(m, dt, float(Ts));
  const auto T = strip.particles.attribute(kTemperature);
  double sum2 = 0.0;
  long count = 0;
  for (int c = 1; c <= 48 * refine; ++c)
    for (int r = 10 * refine; r < 20 * refine; ++r) {
      const double x = c * s, exact = Ts + (T0 - Ts) * std::erf(x / (2.0 * std::sqrt(t)));
      const double e = T[strip.index(c, r)] - exact;
      sum2 += e * e;
      ++count;
    }
  return std::sqrt(sum2 / double(count)) / (T0 - Ts);
}

TEST(ThermalClosedForm, ConductionIntoAHalfSpaceFollowsErf) {
  const double coarse = halfSpaceError(1), fine = halfSpaceError(2);
  std::printf("half-space erf NRMSE: %.4f %% (s = 1), %.4f %% (s = 1/2)\n", 100.0 * coarse, 100.0 * fine);
  EXPECT_LT(coarse, 0.02);
  EXPECT_LT(fine, 0.02);
  EXPECT_LE(fine, coarse * 1.05);  // the error must not grow with refinement
}


TEST(ThermalClosedForm, StefanCrustGrowth) {
  const double Tm = 1253.0, Ts = 300.0, St = 1.0, L = (Tm - Ts) / St, s = 1.0, dt = 0.05;
  Strip strip(s, 60, 30, 1.0, float(Tm), 1.0f);
  const MaterialSettings m = unitMaterial(L, Tm);
  const double lambda = stefanLambda(St);
  long step = 0;
  for (double target : {8.0, 12.0, 16.0, 20.0}) {  // crust thickness in spacings
    const double t = std::pow(target / (2.0 * lambda), 2.0);
    for (; step * dt < t - 0.5 * dt; ++step) strip.step(m, dt, float(Ts));
    // Solid content of the middle rows; the held particle at x = 0 contributes its half cell x > 0.
    const auto f = strip.particles.attribute(kMeltFraction);
    double solid = 0.0;
    for (int r = 10; r < 20; ++r)
      for (int c = 1; c <= strip.columns; ++c) solid += (1.0 - f[strip.index(c, r)]) * s;
    solid = solid / 10.0 + 0.5 * s;
    const double exact = 2.0 * lambda * std::sqrt(t);
    std::printf("Stefan t=%.1f: crust %.3f, exact %.3f, error %.2f %%\n", t, solid, exact,
                100.0 * std::abs(solid / exact - 1.0));
    EXPECT_LT(std::abs(solid / exact - 1.0), 0.05) << "t = " << t;
  }
}

// Newton cooling to a plane held at Tc: T = Tc + (T0 - Tc) exp(-G A t / (m c)).
TEST(ThermalClosedForm, ContactWithAColdCollider) {
  ThermalSettings s;
  s.material.latentHeat = 0.0;
  s.material.solidusTemperature = 100.0;
  s.surface = {.ambientTemperature = 300.0, .radiation = false, .convection = 0.0};
  s.contactConductance = 150.0;
  s.colliders = {{0, 300.0}};
  const double d = 0.02, T0 = 1400.0, dt = 0.1;
  Collider<2> ground;
  ground.normal = Vec<2>{0.0, 1.0};
  ThermalStage<2> stage(s, d, 2.0 * d);
  ParticleSet<2> p;
  stage.attach(p);
  p.add(Vec<2>{0.0, 0.5 * d}, Vec<2>{}, s.material.density * d * d);
  stage.initialise(p, 0, T0);
  const double rate = s.contactConductance * d / (p.masses()[0] * s.material.heatCapacity);
  for (int n = 0; n < 2000; ++n) (void)stage.afterModelStep(p, std::span<const Collider<2>>(&ground, 1), dt);
  const double exact = 300.0 + (T0 - 300.0) * std::exp(-rate * 200.0);
  EXPECT_NEAR(p.attribute(kTemperature)[0], exact, 0.005 * (T0 - exact));
}

// With every loss off, conduction only moves energy: sum m (c T + f L) is conserved to 1e-6
// relative over 1000 steps of a jittered 3D ball with random temperatures crossing the solidus.
TEST(ThermalConservation, ConductionConservesEnergyExactly) {
  MaterialSettings m = unitMaterial(300.0, 1300.0);
  ParticleSet<3> p;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jitter(-0.15, 0.15), temperature(1000.0, 1600.0);
  for (int a = -7; a <= 7; ++a)
    for (int b = -7; b <= 7; ++b)
      for (int c = -7; c <= 7; ++c)
        if (a * a + b * b + c * c <= 49) p.add(Vec<3>{a + jitter(rng), b + jitter(rng), c + jitter(rng)}, Vec<3>{}, 1.0);
  auto T = p.addAttribute(kTemperature, 0.0f);
  auto f = p.addAttribute(kMeltFraction, 0.0f);
  p.addAttribute(kEnthalpyResidual, 0.0f);
  for (std::size_t i = 0; i < p.size(); ++i) {
    T[i] = float(temperature(rng));
    f[i] = T[i] >= m.solidusTemperature ? 1.0f : 0.0f;
  }
  const std::vector<float> start(T.begin(), T.end());
  NeighborGrid<3> grid;
  const CubicSplineKernel<3> W{2.0};
  grid.build(p.positions(), W.h);
  std::vector<double> rho, heat;
  summationDensity(p, grid, W, rho);
  const double E0 = thermalEnergy(p, m);
  for (int n = 0; n < 1000; ++n) {
    heat.assign(p.size(), 0.0);
    conductHeat(p, grid, W, m, rho, heat);
    applyHeat(p, m, heat, 0.02);
  }
  const double drift = std::abs(thermalEnergy(p, m) / E0 - 1.0);
  double moved = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) moved = std::max(moved, double(std::abs(T[i] - start[i])));
  std::printf("conduction energy drift over 1000 steps: %.3e (max |dT| %.1f K, %zu particles)\n", drift, moved,
              p.size());
  EXPECT_LT(drift, 1e-6);
  EXPECT_GT(moved, 100.0);  // heat really flowed
}

// Before a vent starts there are no particles, and so no temperatures: the conduction sub-step
// has nothing to do. Its precondition check took the empty array for a missing attribute and
// aborted volcano_lava_sph in any build with assertions (the sanitizer build, scripts/sanitize.sh).
TEST(ThermalConservation, ConductionOfNoParticlesDoesNothing) {
  const MaterialSettings m = unitMaterial(300.0, 1300.0);
  ParticleSet<3> p;
  p.addAttribute(kTemperature, 0.0f);
  NeighborGrid<3> grid;
  const CubicSplineKernel<3> W{2.0};
  grid.build(p.positions(), W.h);
  std::vector<double> rho, heat;
  summationDensity(p, grid, W, rho);
  conductHeat(p, grid, W, m, rho, heat);
  EXPECT_EQ(p.size(), 0u);
  EXPECT_TRUE(rho.empty());
  EXPECT_TRUE(heat.empty());
}

}  // namespace
}  // namespace molten
