// The seed field (models/seed_field.h): the corrected grid evaluation against an O(N^2) evaluation
// of the same formulas, conservation, translation invariance, determinism, and the literal
// pseudocode against a hand-computed case.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "core/parallel.h"
#include "models/seed_field.h"

namespace molten {
namespace {

struct Cloud {
  std::vector<Vec3> x, v;
  std::vector<double> m, age;
  std::vector<std::uint32_t> id;
  FieldParticles<3> view() const { return {x, v, m, age, id}; }
};

/// n particles in a cube of side `side`, velocities in [-1, 1] m/s, masses in [0.5, 1.5] kg,
/// ages in [0, 5] s (0–120 frames at 24 fps: both sides of the 50-frame threshold).
Cloud randomCloud(std::size_t n, double side, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Cloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.x.push_back(Vec3{{side * unit(rng), side * unit(rng), side * unit(rng)}});
    c.v.push_back(Vec3{{2 * unit(rng) - 1, 2 * unit(rng) - 1, 2 * unit(rng) - 1}});
    c.m.push_back(0.5 + unit(rng));
    c.age.push_back(5.0 * unit(rng));
  }
  return c;
}

std::vector<Vec3> evaluate(const SeedFieldSettings& s, const Cloud& c, const Vec3& g, double dt, int frame) {
  SeedField<3> field(s);
  std::vector<Vec3> f(c.x.size());
  field.evaluate(c.view(), g, dt, frame, f);
  return f;
}

/// The corrected formulas of docs/seed_field.md evaluated over all ordered pairs, written
/// independently of the library's sub-steps (no grid, no shared helpers).
std::vector<Vec3> bruteForceCorrected(const SeedFieldSettings& s, const Cloud& c, const Vec3& g, double dt,
                                      int frame) {
  const std::size_t n = c.x.size();
  const double h = 2.0 * s.radius, R = s.cohesionRadiusRatio * s.radius;
  const double maxFrames = s.maxFrames > 0 ? s.maxFrames : frame + 1.0;
  std::vector<Vec3> f(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double ai = std::min(c.age[i] * s.fps / maxFrames, 1.0);
    Vec3 pull{};
    double pullMass = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const Vec3 rij = c.x[j] - c.x[i];
      const double r = norm(rij);
      if (r < R && c.age[i] * s.fps > s.ageThreshold) {
        pull += rij * c.m[j];
        pullMass += c.m[j];
      }
      if (r >= h || r == 0.0) continue;
      const Vec3 nrm = rij / r;
      const double u = dot(c.v[i] - c.v[j], nrm);
      if (u <= 0.0) continue;
      const double aj = std::min(c.age[j] * s.fps / maxFrames, 1.0);
      const double thick = 1.0 + s.thickening * 0.5 * (ai + aj);
      const double I = std::min(s.impulseScale * dt * (1.0 - r / h) * thick * (s.viscosity * u + s.beta * u * u), u);
      f[i] -= nrm * (c.m[i] * c.m[j] / (c.m[i] + c.m[j]) * I / dt);
    }
    if (pullMass > 0.0) f[i] += pull * (c.m[i] * s.cohesion / pullMass);
    f[i] -= c.v[i] * (s.cooling * ai * c.m[i]);
    f[i] += g * (s.gravityScale * c.m[i]);
  }
  return f;
}

double maxNorm(const std::vector<Vec3>& f) {
  double top = 0.0;
  for (const Vec3& a : f) top = std::max(top, norm(a));
  return top;
}

SeedFieldSettings everythingOn() {
  SeedFieldSettings s;
  s.radius = 0.05;
  s.maxFrames = 100;
  s.cohesion = 3.0;
  s.cooling = 2.0;
  s.thickening = 4.0;
  return s;
}

const Vec3 kGravity{{0.0, 0.0, -9.81}};

TEST(SeedField, CorrectedGridEqualsBruteForce) {
  // Second case: a large S and dt so that many pairs hit the |S I| <= u clamp.
  const struct { double impulseScale, dt; unsigned seed; } cases[] = {{1.0, 1.0 / 96.0, 7}, {80.0, 0.05, 11}};
  for (const auto& k : cases) {
    SeedFieldSettings s = everythingOn();
    s.impulseScale = k.impulseScale;
    const Cloud c = randomCloud(600, 0.6, k.seed);
    const auto grid = evaluate(s, c, kGravity, k.dt, 40);
    const auto ref = bruteForceCorrected(s, c, kGravity, k.dt, 40);
    const double scale = maxNorm(ref);
    ASSERT_GT(scale, 0.0);
    for (std::size_t i = 0; i < c.x.size(); ++i)
      ASSERT_LE(norm(grid[i] - ref[i]), 1e-5 * norm(ref[i]) + 1e-12 * scale) << "particle " << i;
  }
}

TEST(SeedField, CorrectedViscosityConservesMomentum) {
  // Gravity, cohesion and cooling drag off. Thickening stays on in the second case: its factor
  // uses the pair's mean age, so the pair force is still equal and opposite.
  for (double thickening : {0.0, 4.0}) {
    SeedFieldSettings s = everythingOn();
    s.cohesion = 0.0;
    s.cooling = 0.0;
    s.gravityScale = 0.0;
    s.thickening = thickening;
    const Cloud c = randomCloud(800, 0.6, 3);
    const auto f = evaluate(s, c, kGravity, 1.0 / 96.0, 40);
    Vec3 total{}, torque{};
    double magnitude = 0.0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      total += f[i];
      torque += cross(c.x[i], f[i]);
      magnitude += norm(f[i]);
    }
    ASSERT_GT(magnitude, 1.0);  // the test is not vacuous: many approaching pairs
    EXPECT_LE(norm(total), 1e-12 * magnitude);
    EXPECT_LE(norm(torque), 1e-12 * magnitude);  // radial pair forces: angular momentum too
  }
}

TEST(SeedField, CorrectedIsTranslationInvariant) {
  const SeedFieldSettings s = everythingOn();
  Cloud c = randomCloud(600, 0.6, 5);
  const auto before = evaluate(s, c, kGravity, 1.0 / 96.0, 40);
  for (Vec3& x : c.x) x += Vec3{{12.5, -7.25, 3.0}};
  const auto after = evaluate(s, c, kGravity, 1.0 / 96.0, 40);
  const double scale = maxNorm(before);
  for (std::size_t i = 0; i < before.size(); ++i)
    ASSERT_LE(norm(after[i] - before[i]), 1e-9 * scale) << "particle " << i;
}

TEST(SeedField, CorrectedIsIndependentOfThreadCount) {
  const SeedFieldSettings s = everythingOn();
  const Cloud c = randomCloud(3000, 1.0, 9);
  std::vector<Vec3> one, all;
  {
    ThreadLimit limit(1);
    one = evaluate(s, c, kGravity, 1.0 / 96.0, 40);
  }
  all = evaluate(s, c, kGravity, 1.0 / 96.0, 40);
  for (std::size_t i = 0; i < one.size(); ++i) ASSERT_EQ(one[i], all[i]) << "particle " << i;
}

TEST(SeedField, TwoDimensionalApproachingPair) {
  // 2D, equal masses 2 kg, 0.06 m apart (h = 0.1, q = 0.6), approaching at u = 1 m/s along x:
  // F = mu (1 - q)(visc u + beta u^2) = 1 * 0.4 * (2.5 + 0.5) = 1.2 N against the approach.
  SeedFieldSettings s;
  s.gravityScale = 0.0;
  const std::vector<Vec2> x = {Vec2{{0.0, 0.0}}, Vec2{{0.06, 0.0}}};
  const std::vector<Vec2> v = {Vec2{{0.5, 0.0}}, Vec2{{-0.5, 0.0}}};
  const std::vector<double> m = {2.0, 2.0}, age = {0.0, 0.0};
  SeedField<2> field(s);
  std::vector<Vec2> f(2);
  const FieldReport report = field.evaluate({x, v, m, age, {}}, Vec2{{0.0, -9.81}}, 0.01, 0, f);
  EXPECT_EQ(report.activePairs, 1u);
  EXPECT_NEAR(f[0][0], -1.2, 1e-12);
  EXPECT_EQ(f[1][0], -f[0][0]);
  EXPECT_EQ(f[0][1], 0.0);
}

/// Three particles on the x axis, chosen so that every branch of the printed pseudocode runs.
Cloud threeParticles() {
  Cloud c;
  c.x = {Vec3{{0.0, 0.0, 0.0}}, Vec3{{2.2, 0.0, 0.0}}, Vec3{{5.0, 0.0, 0.0}}};
  c.v = {Vec3{{0.0, 0.0, 0.0}}, Vec3{{1.0, 0.0, 0.0}}, Vec3{{3.0, 0.0, 0.0}}};
  c.m = {1.0, 1.0, 1.0};
  c.age = {3.0, 1.0, 0.0};  // s: 72, 24 and 0 frames at 24 fps
  return c;
}

SeedFieldSettings literalSettings() {
  SeedFieldSettings s;
  s.mode = SeedFieldMode::Literal;
  s.radius = 0.5;        // r: line 7's d > 2r is |ij| > 2; R = 1.25, line 17's d < R is |ij| < 2.5
  s.viscosity = 2.5;
  s.beta = 0.5;
  s.impulseScale = 2.0;  // S
  s.maxFrames = 100;
  s.ageThreshold = 50.0;
  s.cohesion = 0.5;
  s.gravityScale = 0.1;
  s.fps = 24.0;
  return s;
}

TEST(SeedField, LiteralReproducesHandComputedCase) {
  // dT = 0.1, g = (0, 0, -10). All pairs have ijN = (-1, 0, 0) (ij = i.pos - j.pos) and all are
  // separating, u = (v_i - v_j)·ijN > 0, with 1 - d < 0:
  //  (0,1): |ij| 2.2, d 1.1, u 1: vI = -(0.1·(-0.1)·2.5·1 + 0.5·1) = -0.475;  vI/2·S = -0.475
  //         F0 += 0.475, F1 -= 0.475. d < R and age0 = 72 > 50: center0 += x1 = 2.2
  //  (0,2): |ij| 5.0, d 2.5, u 3: vI = -(0.1·(-1.5)·2.5·3 + 0.5·9) = -3.375
  //         F0 += 3.375, F2 -= 3.375. d = 2.5 is not < R = 1.25
  //  (1,2): |ij| 2.8, d 1.4, u 2: vI = -(0.1·(-0.4)·2.5·2 + 0.5·4) = -1.8
  //         F1 += 1.8, F2 -= 1.8. age1 = 24 is not > 50
  // Epilogue, x components (S·5 = 10):
  //  F0 = (3.85 + 0.5·2.2)·(1 - 72/100)/10 = 4.95·0.28/10 = 0.1386
  //  F1 = (-0.475 + 1.8)·(1 - 24/100)/10 = 1.325·0.76/10 = 0.1007
  //  F2 = (-3.375 - 1.8)·(1 - 0/100)/10 = -0.5175
  // and every z component is gravity·0.1 = -1.
  const auto f = evaluate(literalSettings(), threeParticles(), Vec3{{0.0, 0.0, -10.0}}, 0.1, 80);
  const double expectedX[3] = {0.1386, 0.1007, -0.5175};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(f[i][0], expectedX[i], 1e-12) << "particle " << i;
    EXPECT_EQ(f[i][1], 0.0);
    EXPECT_NEAR(f[i][2], -1.0, 1e-12);
  }
}

TEST(SeedField, LiteralIsNotTranslationInvariant) {
  // Line 18 sums absolute positions: moving everything by 10 m along x moves particle 0's centre
  // by 10 (one neighbour in R), which adds 10·0.5·0.28/10 = 0.14 to its force. Nothing else moves.
  Cloud c = threeParticles();
  const Vec3 g{{0.0, 0.0, -10.0}};
  const auto before = evaluate(literalSettings(), c, g, 0.1, 80);
  for (Vec3& x : c.x) x += Vec3{{10.0, 0.0, 0.0}};
  const auto after = evaluate(literalSettings(), c, g, 0.1, 80);
  EXPECT_NEAR(after[0][0] - before[0][0], 0.14, 1e-12);
  EXPECT_NEAR(after[1][0], before[1][0], 1e-12);
  EXPECT_NEAR(after[2][0], before[2][0], 1e-12);
}

TEST(SeedField, LiteralPairOrderFollowsIds) {
  // Reversing the arrays reverses "j > i" (only i's centre sums j > i), unless ids carry the order.
  const Cloud c = threeParticles();
  const auto forward = evaluate(literalSettings(), c, kGravity, 0.1, 80);
  Cloud reversed = c;
  std::reverse(reversed.x.begin(), reversed.x.end());
  std::reverse(reversed.v.begin(), reversed.v.end());
  std::reverse(reversed.age.begin(), reversed.age.end());
  const auto byIndex = evaluate(literalSettings(), reversed, kGravity, 0.1, 80);
  EXPECT_GT(std::abs(byIndex[2][0] - forward[0][0]), 0.01);  // particle 0 lost its centre term
  reversed.id = {2, 1, 0};
  const auto byId = evaluate(literalSettings(), reversed, kGravity, 0.1, 80);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(byId[2 - i], forward[i]) << "particle " << i;
}

TEST(SeedField, ValidationNamesTheSetting) {
  SeedFieldSettings s;
  EXPECT_TRUE(validateSeedField(s).ok());
  s.radius = 0.0;
  const Status bad = validateSeedField(s);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("radius"), std::string::npos);
  s = SeedFieldSettings{};
  s.impulseScale = std::nan("");
  EXPECT_FALSE(validateSeedField(s).ok());
}

}  // namespace
}  // namespace molten
