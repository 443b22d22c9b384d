// Properties of the Weiler 2018 implicit viscosity (lava_physics.md Sec. 4): momentum conservation
// of the solve, rigid rotation kept over 10 viscous times, Taylor-Green decay rate.
#include <gtest/gtest.h>

#include <cstdio>
#include <numbers>

#include "sph_fixtures.h"

namespace molten {
namespace {

constexpr double kPi = std::numbers::pi;

/// One viscosity solve on a block with a non-trivial velocity field, through the free functions.
void solveOnce(double tolerance, Vec2& dP, double& dL, double& scaleP, double& scaleL, double& residual) {
  const double s = 0.1, mu = 1e4;
  SphSettings settings = test::sphSettings(s, 2700.0, mu, 2.0);
  ParticleSet<2> p;
  test::fillBox<2>(p, Vec2{{0, 0}}, Vec2{{1.0, 0.8}}, s, 2700.0);
  for (std::size_t i = 0; i < p.size(); ++i) {  // shear + rotation + a bump
    const Vec2 x = p.positions()[i];
    p.velocities()[i] = Vec2{{std::sin(3.0 * x[1]) + x[0] * x[1], std::cos(2.0 * x[0]) - 0.5 * x[0]}};
  }
  p.masses()[3] *= 1.7;  // unequal masses too
  auto [pairs, boundary, scratch, builder] = test::prepareViscosity<2>(p, settings, 2700.0, s);
  const Vec2 P0 = linearMomentum(p);
  const double L0 = angularMomentum(p)[2];
  scaleP = 0.0;
  scaleL = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    scaleP += p.masses()[i] * norm(p.velocities()[i]);
    scaleL += p.masses()[i] * norm(p.positions()[i]) * norm(p.velocities()[i]);
  }
  const SolveResult solved = solveViscosity<2>(p, pairs, builder.words(), boundary, {}, ViscositySolve<2>{settings.radius, 0.05, tolerance, 2000},
                                               p.velocities(), scratch);
  const int it = solved.iterations;
  residual = solved.error;
  EXPECT_GT(it, 0);
  dP = linearMomentum(p) - P0;
  dL = angularMomentum(p)[2] - L0;
}

TEST(SphViscosity, SolveConservesMomentumToSolverTolerance) {
  for (double tol : {1e-3, 1e-6, 1e-10}) {
    Vec2 dP;
    double dL, scaleP, scaleL, residual;
    solveOnce(tol, dP, dL, scaleP, scaleL, residual);
    std::printf("tolerance %.0e: residual %.2e, |dP|/sum m|v| %.2e, |dL|/sum m|x||v| %.2e\n", tol, residual,
                norm(dP) / scaleP, std::abs(dL) / scaleL);
    EXPECT_LE(residual, tol);
    // The pair forces cancel exactly; what is left is the CG residual (|sum r| <= sqrt(n) |r|).
    EXPECT_LT(norm(dP) / scaleP, 10.0 * tol + 1e-12);
    EXPECT_LT(std::abs(dL) / scaleL, 10.0 * tol + 1e-12);
  }
}

TEST(SphViscosity, RigidRotationIsKeptOverTenViscousTimes) {
  const double s = 0.05, R = 0.5, rho = 1000.0, mu = 1000.0, nu = mu / rho, omega0 = 0.02;
  SphSettings settings = test::sphSettings(s, rho, mu, 2.0);
  SphModel<2> model(settings);
  ParticleSet<2> p;
  ParticleSet<2> block;
  test::fillBox<2>(block, Vec2{{-R, -R}}, Vec2{{R, R}}, s, rho);
  for (std::size_t i = 0; i < block.size(); ++i) {
    const Vec2 x = block.positions()[i];
    if (norm(x) < R) p.add(x, Vec2{{-omega0 * x[1], omega0 * x[0]}}, block.masses()[i]);
  }
  auto measure = [&](double& L, double& I) {
    L = angularMomentum(p)[2];
    I = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) I += p.masses()[i] * squaredNorm(p.positions()[i]);
  };
  double L0, I0;
  measure(L0, I0);
  const double tEnd = 10.0 * R * R / nu, dt = 0.025;
  for (int k = 0; k < int(std::lround(tEnd / dt)); ++k) ASSERT_TRUE(model.step(p, {}, Vec2{}, dt).finite);
  double L, I;
  measure(L, I);
  const double omega = L / I;
  std::printf("after 10 viscous times: Omega/Omega0 - 1 = %.2e, L/L0 - 1 = %.2e\n", omega / omega0 - 1.0, L / L0 - 1.0);
  EXPECT_LT(std::abs(omega / omega0 - 1.0), 0.01);
  EXPECT_LT(std::abs(L / L0 - 1.0), 1e-3);
}

TEST(SphViscosity, TaylorGreenDecayRate) {
  const int n = 40;
  const double s = 1.0 / n, k = 2.0 * kPi, nu = 1.0, U = 1e-4;
  SphSettings settings = test::sphSettings(s, 1.0, nu, 5.0);
  settings.pressureRelaxation = 0.3;  // Jacobi needs it with ~80 neighbours (docs/sph.md)
  settings.periodic = {true, true, false};
  settings.periodicMax = {1.0, 1.0, 0.0};
  SphModel<2> model(settings);
  ParticleSet<2> p;
  test::fillBox<2>(p, Vec2{{0, 0}}, Vec2{{1, 1}}, s, 1.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2 x = p.positions()[i];
    p.velocities()[i] = Vec2{{U * std::sin(k * x[0]) * std::cos(k * x[1]), -U * std::cos(k * x[0]) * std::sin(k * x[1])}};
  }
  auto energy = [&] {
    double e = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) e += 0.5 * p.masses()[i] * squaredNorm(p.velocities()[i]);
    return e;
  };
  const double rate = 4.0 * nu * k * k, dt = 1e-4, tEnd = 0.005;
  const double e0 = energy();
  for (int step = 0; step < int(std::lround(tEnd / dt)); ++step) {
    const StepReport r = model.step(p, {}, Vec2{}, dt);
    ASSERT_TRUE(r.finite) << (r.failure ? r.failure : "non-finite") << " at step " << step;
  }
  const double measured = -std::log(energy() / e0) / tEnd;
  std::printf("Taylor-Green: decay rate %.2f 1/s, exact 4 nu k^2 = %.2f (%+.2f %%)\n", measured, rate,
              100.0 * (measured / rate - 1.0));
  EXPECT_NEAR(measured / rate, 1.0, 0.03);
}

}  // namespace
}  // namespace molten
