// DFSPH pressure solves of the SPH model: the Gauss-Seidel sweeps' projection on the summed kappa.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <vector>

#include "../physics/sph_fixtures.h"
#include "core/simd.h"
#include "models/sph.h"

namespace molten {
namespace {

/// A 0.4 x 0.4 x 0.4 m lattice block at rest on a no-slip floor, one sub-step of gravity in its
/// velocities: the pair data and scratch a step prepares before its density solve.
struct RestingBlock {
  static constexpr double kSpacing = 0.05, kDt = 0.005;
  ParticleSet<3> particles;
  SphSettings settings = test::sphSettings(kSpacing, 1000.0, 0.0, 2.0);
  CubicSplineKernel<3> W{2.0 * kSpacing};
  std::vector<Collider<3>> colliders = {test::plane<3>(Vec3{}, Vec3{{0.0, 0.0, 1.0}}, 1.0)};
  SphBoundary<3> boundary;
  PairBuilder<3> builder;
  SphPairs<3> pairs;
  SphScratch<3> scratch;

  RestingBlock() {
    test::fillBox<3>(particles, Vec3{}, Vec3{{0.4, 0.4, 0.4}}, kSpacing, 1000.0);
    sampleBoundary<3>(colliders, particles.positions(), settings, boundary);
    computeBoundaryVolumes(boundary, settings, W);
    scratch.latticeSum = latticeKernelSum(W, kSpacing);
    for (std::size_t i = 0; i < particles.size(); ++i)
      scratch.volume.push_back(particles.masses()[i] / (1000.0 * scratch.latticeSum));
    builder.build(particles.positions(), boundary.x, PeriodicBox<3>{}, W, pairs, scratch.volume, boundary.volume);
    scratch.boundaryVelocity.assign(boundary.x.size(), Vec3{});
    computeDensities(pairs, boundary, scratch);
  }
  /// The density solve from velocities g dt and the warm start `warm` (out: the summed kappa).
  std::vector<Vec3> solve(std::vector<double>& warm, int& sweeps, double& error) {
    std::vector<Vec3> v(particles.size(), Vec3{{0.0, 0.0, -9.81 * kDt}});
    const SolveResult r = solvePressureGS<3>(pairs, builder.grid, false,
                                             PressureSolve{false, kDt, 1e-7, 2000, kGaussSeidelRelaxation, warm}, v, scratch);
    sweeps = r.iterations;
    error = r.error;
    return v;
  }
};

// The sweeps project the summed kappa, not its increments, onto kappa >= 0, so a warm start with too
// much pressure is lowered again. A solve stops once the compression is within tolerance, and an
// excess pressure only expands, so one solve lowers it part of the way; successive sub-steps, each
// warm-started from the last, forget it. Two chains of solves, one cold-started and one from three
// times the first solve's pressure, end at the same pressure and velocities.
TEST(SphPressure, GaussSeidelForgetsAnExcessiveWarmStart) {
  RestingBlock block;
  const std::size_t n = block.particles.size();
  const double gdt = 9.81 * RestingBlock::kDt;
  std::vector<double> a(n, 0.0), b(n);
  int sweeps = 0;
  double error = 0.0;
  std::vector<Vec3> va = block.solve(a, sweeps, error), vb;
  for (std::size_t i = 0; i < n; ++i) b[i] = 3.0 * a[i];
  auto sum = [](const std::vector<double>& k) { return std::accumulate(k.begin(), k.end(), 0.0); };
  const double first = sum(a);
  double worst = 0.0;
  int lastSweeps = 0;
  for (int step = 1; step <= 30; ++step) {
    va = block.solve(a, lastSweeps, error);
    EXPECT_LE(error, 1e-7);
    vb = block.solve(b, sweeps, error);
    EXPECT_LE(error, 1e-7);
    worst = 0.0;
    for (std::size_t i = 0; i < n; ++i) worst = std::max(worst, norm(vb[i] - va[i]));
    if (step == 1 || step % 10 == 0)
      std::printf("solve %d: sum kappa %.6g (cold chain, %d sweeps), %.6g (from 3 x %.5g); max |v_b - v_a| %.2e g dt\n",
                  step, sum(a), lastSweeps, sum(b), first, worst / gdt);
  }
  // 4.8e-6 g dt apart after 10 solves, 7e-12 after 30.
  EXPECT_LT(worst, 1e-4 * gdt);
  EXPECT_NEAR(sum(b), sum(a), 1e-4 * sum(a));
  EXPECT_GE(*std::min_element(b.begin(), b.end()), 0.0);
  // The minimum: the last pressure is the solution. With the halved warm start (the sweeps before,
  // increments >= 0) every solve rebuilt half of it: 4 sweeps.
  EXPECT_EQ(lastSweeps, 2);
}

// The warm starts follow the particles by id: an emission keeps every particle's entries and gives
// the new ones zeros, a removal drops the removed ones' entries, and a reorder the warm start was
// not told about is mapped by id too.
TEST(SphWarmStart, FollowsEmissionRemovalAndReordersById) {
  ParticleSet<3> p;
  for (int k = 0; k < 6; ++k) p.add(Vec3{{0.1 * k, 0.0, 0.0}}, Vec3{}, 1.0);
  SphWarmStart<3> warm;
  warm.follow(p);
  ASSERT_EQ(warm.pressure.size(), 6u);
  const auto set = [&] {
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double id = p.ids()[i];
      warm.pressure[i] = 10.0 + id;
      warm.divergence[i] = 20.0 + id;
      warm.viscousChange[i] = Vec3{{id, 0.0, 0.0}};
    }
  };
  const auto expectById = [&](std::uint32_t fresh, const char* what) {
    ASSERT_EQ(warm.pressure.size(), p.size()) << what;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const std::uint32_t id = p.ids()[i];
      const bool kept = id < fresh;
      EXPECT_EQ(warm.pressure[i], kept ? 10.0 + id : 0.0) << what << ", id " << id;
      EXPECT_EQ(warm.divergence[i], kept ? 20.0 + id : 0.0) << what << ", id " << id;
      EXPECT_EQ(warm.viscousChange[i][0], kept ? double(id) : 0.0) << what << ", id " << id;
    }
  };
  set();
  p.add(Vec3{{1.0, 0.0, 0.0}}, Vec3{}, 1.0);  // ids 6 and 7: emitted
  p.add(Vec3{{1.1, 0.0, 0.0}}, Vec3{}, 1.0);
  warm.follow(p);
  expectById(6, "after an emission");
  set();
  std::vector<std::uint8_t> out(p.size(), 0);
  out[1] = out[4] = 1;
  p.removeIf(out);
  warm.follow(p);
  expectById(8, "after a removal");
  std::vector<std::uint32_t> reversed(p.size());
  std::iota(reversed.rbegin(), reversed.rend(), 0u);
  p.permute(reversed);  // not passed to warm.permute
  p.add(Vec3{{2.0, 0.0, 0.0}}, Vec3{}, 1.0);
  warm.follow(p);
  expectById(8, "after a reorder and an emission");
  std::vector<std::uint32_t> swapped(p.size());
  std::iota(swapped.begin(), swapped.end(), 0u);
  std::swap(swapped[0], swapped[1]);
  const std::uint64_t before = p.layoutVersion();
  p.permute(swapped);
  warm.permute(swapped, before, p.layoutVersion());  // the spatial sort's path
  EXPECT_EQ(warm.layout, p.layoutVersion());
  expectById(8, "after a followed reorder");
}

// A block on a floor (settled for 0.3 s, slumping slowly) keeps its pressure while particles are
// emitted far from it: its sub-steps need the sweeps of those without the emission, and it stays as
// incompressible. With the warm starts dropped on every emission (as they were), the pressure
// restarts from zero each time.
TEST(SphWarmStart, EmissionKeepsTheBlocksPressure) {
  const double s = 0.05;
  SphSettings st = test::sphSettings(s, 1000.0, 10.0, 2.0);
  st.densityTolerance = 1e-5;
  ParticleSet<3> p;
  test::fillBox<3>(p, Vec3{}, Vec3{{0.4, 0.4, 0.8}}, s, 1000.0);
  const std::vector<Collider<3>> floor = {test::plane<3>(Vec3{}, Vec3{{0.0, 0.0, 1.0}}, 1.0)};
  const Vec3 g{{0.0, 0.0, -9.81}};
  const double dt = 0.005;
  SphModel<3> model(st);
  for (int k = 0; k < 60; ++k) ASSERT_TRUE(model.step(p, floor, g, dt).finite);
  struct Chain { SphModel<3> model; ParticleSet<3> p; int sweeps = 0; double worst = 0.0; };
  Chain still{model, p}, emitting{model, p}, dropped{model, p};
  for (int k = 0; k < 10; ++k) {
    for (Chain* c : {&emitting, &dropped}) c->p.add(Vec3{{3.0 + k, 3.0, 3.0}}, Vec3{}, p.masses()[0]);  // far off
    dropped.model = SphModel<3>(st);  // the model's state as the old reset left it (its walls sampled again)
    for (Chain* c : {&still, &emitting, &dropped}) {
      const StepReport r = c->model.step(c->p, floor, g, dt);
      ASSERT_TRUE(r.finite);
      c->sweeps += r.pressureIterations;
      c->worst = std::max(c->worst, r.maxDensityError);
    }
  }
  std::printf("density sweeps over 10 steps: %d at rest, %d emitting, %d with the warm starts dropped; "
              "worst compression %.3g %%, %.3g %%, %.3g %%\n",
              still.sweeps, emitting.sweeps, dropped.sweeps, 100 * still.worst, 100 * emitting.worst, 100 * dropped.worst);
  EXPECT_LE(emitting.sweeps, still.sweeps + 2);
  EXPECT_LE(emitting.worst, 1.05 * still.worst);
  EXPECT_GE(dropped.sweeps, emitting.sweeps + 3);
}

// The AVX pair build (four candidates a vector, no FMA) gives the scalar build's bits: every
// gradW_ij and the summed densities, on a jittered block (off the lattice) over a wall.
TEST(SphPairs, AvxBuildHasTheBaselineBits) {
  if (!simd::avx2()) GTEST_SKIP() << "this CPU has no AVX2: only the scalar build exists here";
  RestingBlock block;
  auto x = block.particles.positions();
  for (std::size_t i = 0; i < x.size(); ++i)
    for (int k = 0; k < 3; ++k) x[i][k] += 0.2 * RestingBlock::kSpacing * std::sin(1.7 * double(i) + 2.3 * k);
  auto build = [&](bool avx) {
    simd::allowAvx2(avx);
    SphPairs<3> pairs;
    PairBuilder<3> builder;
    builder.build(block.particles.positions(), block.boundary.x, PeriodicBox<3>{}, block.W, pairs,
                  block.scratch.volume, block.boundary.volume);
    simd::allowAvx2(true);
    return pairs;
  };
  const SphPairs<3> wide = build(true), base = build(false);
  ASSERT_EQ(wide.size(), base.size());
  ASSERT_GT(base.size(), 20 * x.size());
  EXPECT_EQ(wide.offset, base.offset);
  EXPECT_EQ(wide.fluidEnd, base.fluidEnd);
  EXPECT_EQ(0, std::memcmp(wide.pair.data(), base.pair.data(), base.pair.size() * sizeof(SphPair<3>)));
  EXPECT_EQ(wide.density, base.density);
}

}  // namespace
}  // namespace molten
