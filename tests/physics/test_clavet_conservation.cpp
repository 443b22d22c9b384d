// Clavet 2005 step: conservation, settling, determinism (issue 2, must-show 3).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "clavet_fixtures.h"
#include "core/parallel.h"

namespace molten {
namespace {


/// A spinning, randomly stirred ball of goo, no gravity, no colliders.
ParticleSet<3> spinningBall() {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 0.2);
  return testing::latticeBall<3>(0.3, 0.05, Vec3{{0.1, -0.2, 0.3}}, [&](const Vec3& x) {
    return Vec3{{-2.0 * x[1] + g(rng), 2.0 * x[0] + g(rng), g(rng)}};
  });
}

struct Scales {
  double momentum = 0.0, angular = 0.0;  // sum m|v| and sum m|(x-c) x v|: what "relative" means
};
Scales scalesOf(const ParticleSet<3>& p, const Vec3& c) {
  Scales s;
  for (std::size_t i = 0; i < p.size(); ++i) {
    s.momentum += p.masses()[i] * norm(p.velocities()[i]);
    s.angular += p.masses()[i] * norm(cross(p.positions()[i] - c, p.velocities()[i]));
  }
  return s;
}

void expectConservation(ClavetExecution mode, bool springs) {
  ClavetSettings s = testing::gooSettings(0.05);
  s.execution = mode;
  s.springs = springs;
  ParticleSet<3> p = spinningBall();
  ClavetModel<3> model(s);
  const Vec3 P0 = linearMomentum(p), L0 = angularMomentum(p);
  const Scales scale = scalesOf(p, Vec3{{0.1, -0.2, 0.3}});
  for (int k = 0; k < 1000; ++k) ASSERT_TRUE(model.step(p, {}, Vec3{}, 1.0 / 240.0).finite);
  const double dP = norm(linearMomentum(p) - P0) / scale.momentum;
  const double dL = norm(angularMomentum(p) - L0) / norm(L0);
  std::printf("  %zu particles, %zu springs: |dP|/sum m|v| = %.3g, |dL|/|L0| = %.3g\n", p.size(),
              p.springs().size(), dP, dL);
  EXPECT_LT(dP, 1e-5);
  EXPECT_LT(dL, 1e-5);
  EXPECT_GT(scale.angular, 0.5 * norm(L0));  // the ball really spins
  if (springs) {
    EXPECT_GT(p.springs().size(), p.size());
  }
}

TEST(ClavetConservation, ParallelMode) { expectConservation(ClavetExecution::Parallel, false); }
TEST(ClavetConservation, SerialMode) { expectConservation(ClavetExecution::Serial, false); }
TEST(ClavetConservation, ParallelModeWithSprings) { expectConservation(ClavetExecution::Parallel, true); }
TEST(ClavetConservation, SerialModeWithSprings) { expectConservation(ClavetExecution::Serial, true); }

/// A block of goo dropped in a closed box settles and comes to rest without exploding.
void expectSettles(ClavetExecution mode) {
  const double spacing = 0.05;
  ClavetSettings s = testing::gooSettings(spacing);
  s.execution = mode;
  ParticleSet<3> p;
  for (int a = 0; a < 10; ++a)
    for (int b = 0; b < 6; ++b)
      for (int c = 0; c < 10; ++c)
        p.add(Vec3{{(a + 0.5) * spacing, (b + 0.5) * spacing, 0.1 + (c + 0.5) * spacing}}, Vec3{}, 1.0);
  Collider<3> box;
  box.shape = ColliderShape::Box;
  box.inside = true;
  box.point = Vec3{{0.25, 0.15, 0.5}};  // the block's footprint: it falls 0.1 m and settles
  box.halfExtents = Vec3{{0.25, 0.15, 0.5}};
  box.friction = 0.3;
  ClavetModel<3> model(s);
  const Vec3 g{{0.0, 0.0, -9.81}};
  const double dt = 1.0 / 240.0;
  double maxSpeedSeen = 0.0;
  for (int k = 0; k < 240 * 8; ++k) {  // 8 s
    const StepReport r = model.step(p, std::span<const Collider<3>>(&box, 1), g, dt);
    ASSERT_TRUE(r.finite);
    maxSpeedSeen = std::max(maxSpeedSeen, r.maxSpeed);
  }
  double maxSpeed = 0.0, meanSpeed = 0.0, top = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    maxSpeed = std::max(maxSpeed, norm(p.velocities()[i]));
    meanSpeed += norm(p.velocities()[i]) / double(p.size());
    top = std::max(top, p.positions()[i][2]);
    ASSERT_GE(box.distance(p.positions()[i]), 0.0) << "particle " << i << " left the box";
  }
  std::printf("  settled: max speed %.4f m/s, mean %.5f m/s (peak %.3f during the fall), top %.3f m\n",
              maxSpeed, meanSpeed, maxSpeedSeen, top);
  // The block's top falls 0.1 m onto the pile: sqrt(2 g 0.1) = 1.4 m/s at impact. No explosion:
  // never beyond 2x that. At rest after 8 s: no particle faster than 0.05 m/s (0.4 % of a spacing
  // per step: what is left are single packing rearrangements) and a mean below 0.003 m/s (0.2 %
  // of the impact speed).
  EXPECT_LT(maxSpeed, 0.05);
  EXPECT_LT(meanSpeed, 0.003);
  EXPECT_LT(maxSpeedSeen, 2.0 * std::sqrt(2.0 * 9.81 * 0.1));
  EXPECT_LT(top, 0.1 + 10 * spacing);  // the block ends lower than it started
}

TEST(ClavetSettling, ParallelModeComesToRest) { expectSettles(ClavetExecution::Parallel); }
TEST(ClavetSettling, SerialModeComesToRest) { expectSettles(ClavetExecution::Serial); }

/// Parallel mode: bit-identical positions at 1 and 2 threads after 200 steps.
std::uint64_t hashAfter200Steps(int threads) {
  ThreadLimit limit(threads);
  ClavetSettings s = testing::gooSettings(0.05);
  s.springs = true;
  ParticleSet<3> p = spinningBall();
  Collider<3> floor;
  floor.point = Vec3{{0.0, 0.0, 0.05}};
  floor.normal = Vec3{{0.0, 0.0, 1.0}};
  floor.friction = 0.5;
  ClavetModel<3> model(s);
  for (int k = 0; k < 200; ++k) model.step(p, std::span<const Collider<3>>(&floor, 1), Vec3{{0, 0, -9.81}}, 1.0 / 240.0);
  return stateHash(p);
}

TEST(ClavetDeterminism, SameHashAtOneAndTwoThreads) {
  const std::uint64_t one = hashAfter200Steps(1), two = hashAfter200Steps(2);
  std::printf("  hash 1 thread %016llx, 2 threads %016llx\n", (unsigned long long)one, (unsigned long long)two);
  EXPECT_EQ(one, two);
}

}  // namespace
}  // namespace molten
