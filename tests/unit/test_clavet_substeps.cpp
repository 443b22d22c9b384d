// Clavet 2005 sub-steps against their formulas (issue 2, must-show 3).
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "models/clavet.h"

namespace molten {
namespace {

TEST(ClavetViscosity, ImpulseFollowsAlgorithm5BelowTheClamp) {
  // I = dt (1-q)(sigma u + beta u^2): dt = 0.01, q = 0.5, sigma = 2, beta = 1, u = 0.3.
  EXPECT_DOUBLE_EQ(viscosityImpulse(0.3, 0.5, 2.0, 1.0, 0.01), 0.01 * 0.5 * (2.0 * 0.3 + 0.09));
  EXPECT_EQ(viscosityImpulse(-0.3, 0.5, 2.0, 1.0, 0.01), 0.0);  // separating pairs are left alone
}

TEST(ClavetViscosity, ImpulseNeverReversesAnApproach) {
  // Two particles rushing together with an absurd viscosity: after the impulse they may at most
  // stop approaching along their line of centres, never bounce apart.
  for (double sigma : {1.0, 1e3, 1e8}) {
    ParticleSet<3> p;
    p.add(Vec3{{0, 0, 0}}, Vec3{{5, 1, 0}}, 1.0);
    p.add(Vec3{{0.05, 0, 0}}, Vec3{{-5, 0, 2}}, 3.0);
    NeighborGrid<3> grid;
    grid.build(p.positions(), 0.1);
    ClavetSettings s;
    s.radius = 0.1;
    s.linearViscosity = sigma;
    s.quadraticViscosity = sigma;
    const double before = p.velocities()[0][0] - p.velocities()[1][0];
    applyViscosity(p, grid, s, 1.0 / 60.0);
    const double after = p.velocities()[0][0] - p.velocities()[1][0];  // u along n = +x
    EXPECT_GE(after, -1e-12) << "sigma " << sigma;
    EXPECT_LT(after, before);
    // Momentum along x unchanged by the pair impulse (masses 1 and 3).
    EXPECT_NEAR(p.velocities()[0][0] * 1.0 + p.velocities()[1][0] * 3.0, 5.0 - 15.0, 1e-12);
    // Tangential components untouched (the impulse is radial).
    EXPECT_DOUBLE_EQ(p.velocities()[0][1], 1.0);
    EXPECT_DOUBLE_EQ(p.velocities()[1][2], 2.0);
  }
}

TEST(ClavetPlasticity, StretchedSpringRestLengthMovesByTheFormula) {
  // Alg. 4: L += dt alpha (r - L - gamma L) when r > L + gamma L.
  const double h = 0.1, dt = 0.01, alpha = 0.3, gamma = 0.1;
  ParticleSet<3> p;
  p.add(Vec3{{0, 0, 0}}, Vec3{}, 1.0);
  p.add(Vec3{{0.09, 0, 0}}, Vec3{}, 1.0);
  p.springs().key = {SpringStore::makeKey(0, 1)};
  p.springs().restLength = {0.07};
  NeighborGrid<3> grid;
  grid.build(p.positions(), h);
  ClavetSettings s;
  s.radius = h;
  s.plasticity = alpha;
  s.yieldRatio = gamma;
  adjustSprings(p, grid, s, dt);
  ASSERT_EQ(p.springs().size(), 1u);
  EXPECT_NEAR(p.springs().restLength[0], 0.07 + dt * alpha * (0.09 - 0.07 - gamma * 0.07), 1e-15);
  // Compressed: L -= dt alpha (L - gamma L - r).
  p.positions()[1] = Vec3{{0.05, 0, 0}};
  const double L = p.springs().restLength[0];
  adjustSprings(p, grid, s, dt);
  EXPECT_NEAR(p.springs().restLength[0], L - dt * alpha * (L - gamma * L - 0.05), 1e-15);
  // Within the tolerable deformation nothing changes.
  EXPECT_DOUBLE_EQ(plasticRestLength(0.08, 0.083, gamma, alpha, dt), 0.08);
}

TEST(ClavetPlasticity, NewSpringsStartAtRadiusAndLongOnesAreRemoved) {
  ParticleSet<2> p;
  p.add(Vec2{{0, 0}}, Vec2{}, 1.0);
  p.add(Vec2{{0.06, 0}}, Vec2{}, 1.0);
  p.add(Vec2{{0.5, 0}}, Vec2{}, 1.0);  // far from both: no spring
  NeighborGrid<2> grid;
  grid.build(p.positions(), 0.1);
  ClavetSettings s;
  s.radius = 0.1;
  adjustSprings(p, grid, s, 0.01);
  ASSERT_EQ(p.springs().size(), 1u);
  EXPECT_EQ(p.springs().key[0], SpringStore::makeKey(0, 1));
  // Added with L = h, then compressed beyond gamma h: relaxed towards r in the same step.
  EXPECT_NEAR(p.springs().restLength[0], 0.1 - 0.01 * s.plasticity * (0.1 - s.yieldRatio * 0.1 - 0.06), 1e-15);
  p.springs().restLength[0] = 0.1000001;  // longer than h: removed at the end of Alg. 4
  adjustSprings(p, grid, s, 0.0);
  EXPECT_EQ(p.springs().size(), 0u);
}

TEST(ClavetRelaxation, PairDisplacementsAreEqualAndOpposite) {
  // Alg. 2 on two particles closer than rest: they move apart symmetrically.
  ParticleSet<2> p;
  p.add(Vec2{{0, 0}}, Vec2{}, 1.0);
  p.add(Vec2{{0.03, 0.01}}, Vec2{}, 1.0);
  NeighborGrid<2> grid;
  grid.build(p.positions(), 0.1);
  ClavetSettings s;
  s.radius = 0.1;
  s.restDensity = 0.1;
  const Vec2 c0 = (p.positions()[0] + p.positions()[1]) * 0.5;
  doubleDensityRelaxation(p, grid, s, 0.01);
  const Vec2 c1 = (p.positions()[0] + p.positions()[1]) * 0.5;
  EXPECT_NEAR(norm(c1 - c0), 0.0, 1e-16);
  EXPECT_GT(norm(p.positions()[1] - p.positions()[0]), norm(Vec2{{0.03, 0.01}}));
}

TEST(ClavetCollision, ParticlesEndOutsideWithFriction) {
  // Sec. 6 with mu = 1: an approaching particle loses its whole relative velocity.
  ParticleSet<3> p;
  p.add(Vec3{{0, 0, 0.01}}, Vec3{}, 1.0);
  p.previousPositions()[0] = Vec3{{-0.02, 0, 0.03}};
  p.positions()[0] = Vec3{{0.0, 0, -0.01}};  // moved into the floor
  Collider<3> floor;
  floor.normal = Vec3{{0, 0, 1}};
  floor.friction = 1.0;
  const double dt = 0.01;
  resolveCollisions<3>(p, std::span<const Collider<3>>(&floor, 1), 0.0, dt);
  EXPECT_NEAR(p.positions()[0][2], 0.0, 1e-15);
  EXPECT_NEAR(p.positions()[0][0], -0.02, 1e-15);  // no tangential motion left
  floor.friction = 0.0;
  p.positions()[0] = Vec3{{0.0, 0, -0.01}};
  resolveCollisions<3>(p, std::span<const Collider<3>>(&floor, 1), 0.0, dt);
  EXPECT_NEAR(p.positions()[0][0], 0.0, 1e-15);  // slip keeps the tangential motion
}

TEST(ClavetRestDensity, LatticeSumsAndTheirContinuumLimits) {
  // Exact lattice sums over the lattice points 0 < |x| < h at h = 2 s: rho0 of (1 - |x|/h)^2,
  // rho_near0 of (1 - |x|/h)^3; beyond the switch, 2 pi/15 and pi/15 (h/s)^3 less 1 (3D).
  struct Sum {
    double (*of)(int, double, double);
    double exact3, exact2, continuum3, agreement3;
  };
  const Sum sums[] = {{latticeRestDensity, 2.673030790971841, 1.3431457505076196, 2.0 * std::numbers::pi / 15.0, 1e-7},
                      {latticeNearDensity, 1.0707530766318443, 0.6005050633883346, std::numbers::pi / 15.0, 1e-6}};
  for (const Sum& s : sums) {
    EXPECT_NEAR(s.of(3, 0.05, 0.1), s.exact3, 1e-12);
    EXPECT_NEAR(s.of(2, 0.05, 0.1), s.exact2, 1e-12);
    // Either side of the switch to the continuum limit the two agree to 1e-7 or 1e-6 (3D), 1e-8 (2D).
    const double below3 = s.of(3, 1.0, 64.0), above3 = s.of(3, 1.0, 64.0 + 1e-9);
    EXPECT_NEAR(above3 / below3, 1.0, s.agreement3) << below3 << " " << above3;
    const double below2 = s.of(2, 1.0, 1024.0), above2 = s.of(2, 1.0, 1024.0 + 1e-9);
    EXPECT_NEAR(above2 / below2, 1.0, 1e-8) << below2 << " " << above2;
    EXPECT_NEAR(above3, s.continuum3 * 64.0 * 64.0 * 64.0 - 1.0, 1e-9 * above3);
  }
}

TEST(ClavetRestDensity, RelaxationGainIsTheLinearisedDisplacementPerDisplacement) {
  // goo_dam_break (k 40, k_near 100, h = 2 s = 0.1 m) at dt = 1/240 s: 1/240^2 (2 40 2.67303 +
  // 3 100 1.07075) / 0.1 = 0.09292; it goes as dt^2.
  ClavetSettings s;
  s.radius = 0.1;
  s.stiffness = 40.0;
  s.nearStiffness = 100.0;
  s.restDensity = latticeRestDensity(3, 0.05, 0.1);
  const double nearRest = latticeNearDensity(3, 0.05, 0.1);
  EXPECT_NEAR(relaxationGain(s, nearRest, 1.0 / 240.0), (80.0 * 2.673030790971841 + 300.0 * 1.0707530766318443) / 5760.0,
              1e-15);
  EXPECT_NEAR(relaxationGain(s, nearRest, 1.0 / 480.0) / relaxationGain(s, nearRest, 1.0 / 240.0), 0.25, 1e-15);
}

TEST(ClavetRestDensity, RadiusFarAboveTheSpacingIsBoundedAndDefined) {
  // A scene with model.radius 1e5 at particle_spacing 0.02 (a fuzzer's find): the lattice sum
  // overflowed int (a * a, UB) and would have run (5e6)^3 terms. Now the continuum limit.
  const double ratio = 100001.0 / 0.02;
  EXPECT_NEAR(latticeRestDensity(3, 0.02, 100001.0) / (2.0 * std::numbers::pi / 15.0 * ratio * ratio * ratio - 1.0),
              1.0, 1e-12);
  EXPECT_NEAR(latticeRestDensity(2, 0.02, 100001.0) / (std::numbers::pi / 6.0 * ratio * ratio - 1.0), 1.0, 1e-12);
}

}  // namespace
}  // namespace molten
