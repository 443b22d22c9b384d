// Clavet 2005 step throughput on the 3D goo dam break, and the neighbour-sweep roofline.
// Reports particle-steps per second (items_per_second) at 10k, 100k and 1M particles, 1 and 2 threads,
// and 3M at 2 threads; BM_ClavetSkin the step at 100k with other Verlet skins; BM_ClavetPass
// profiles the step pass by pass at 100k.
//   ./build/bench/bench_clavet --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <utility>

#include "core/kernels.h"
#include "core/parallel.h"
#include "models/clavet.h"

namespace molten {
namespace {

struct DamBreak {
  ParticleSet<3> particles;
  Collider<3> tank;
  ClavetSettings settings;
};

/// A block of n particles (spacing 0.05 m, h = 2 spacings, ~25-35 neighbours) in a tank twice
/// its length, released and run for a few steps so the flow is under way.
DamBreak makeDamBreak(std::size_t n) {
  DamBreak d;
  const double s = 0.05;
  const int side = int(std::cbrt(double(n) / 2.0));
  const int nx = side, ny = side, nz = int(n / std::size_t(nx * ny));
  for (int a = 0; a < nx; ++a)
    for (int b = 0; b < ny; ++b)
      for (int c = 0; c < nz; ++c)
        d.particles.add(Vec3{{(a + 0.5) * s, (b + 0.5) * s, (c + 0.5) * s}}, Vec3{}, 1.0);
  d.tank.shape = ColliderShape::Box;
  d.tank.inside = true;
  d.tank.halfExtents = Vec3{{nx * s, 0.5 * ny * s, nz * s}};
  d.tank.point = d.tank.halfExtents;
  d.tank.friction = 0.2;
  d.settings.radius = 2.0 * s;
  d.settings.restDensity = latticeRestDensity(3, s, d.settings.radius);
  d.settings.collisionMargin = 0.5 * s;
  d.settings.linearViscosity = 2.0;
  // Cell order, as Simulation keeps it (it re-sorts every few steps).
  NeighborGrid<3> sorter;
  sorter.build(d.particles.positions(), d.settings.radius, 0);
  const auto order = sorter.sortedOrder();
  d.particles.permute(std::vector<std::uint32_t>(order.begin(), order.end()));
  return d;
}

/// skin < 0: the default Verlet skin.
void runDamBreak(benchmark::State& state, double skin) {
  const std::size_t n = std::size_t(state.range(0));
  ThreadLimit limit(int(state.range(1)));
  DamBreak d = makeDamBreak(n);
  if (skin >= 0.0) d.settings.neighborSkin = skin;
  ClavetModel<3> model(d.settings);
  const Vec3 g{{0, 0, -9.81}};
  const double dt = 1.0 / 240.0;
  for (int k = 0; k < 3; ++k) model.step(d.particles, std::span<const Collider<3>>(&d.tank, 1), g, dt);
  double neighbours = 0.0, builds = 0.0;
  for (auto _ : state) {
    const StepReport r = model.step(d.particles, std::span<const Collider<3>>(&d.tank, 1), g, dt);
    neighbours = r.meanNeighbors;
    builds += r.neighborBuilds;
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(d.particles.size()));
  state.counters["particles"] = double(d.particles.size());
  state.counters["neighbours"] = neighbours;
  state.counters["builds_per_step"] = builds / double(state.iterations());
}

void BM_ClavetDamBreak(benchmark::State& state) { runDamBreak(state, -1.0); }

/// The step with other Verlet skins (percent of h): shorter lists against more frequent
/// rebuilds. The skin changes when the lists are rebuilt and so their order: results differ.
void BM_ClavetSkin(benchmark::State& state) { runDamBreak(state, 0.01 * double(state.range(2))); }

/// Roofline: the cheapest useful pass, summing one kernel over every neighbour of every particle
/// from prebuilt lists. A full Clavet step does ~4 such sweeps plus two list builds.
void BM_NeighbourSweep(benchmark::State& state) {
  const std::size_t n = std::size_t(state.range(0));
  ThreadLimit limit(int(state.range(1)));
  DamBreak d = makeDamBreak(n);
  NeighborGrid<3> grid;
  grid.build(d.particles.positions(), d.settings.radius);
  const auto x = d.particles.positions();
  const double h = d.settings.radius;
  std::vector<double> out(n);
  for (auto _ : state) {
    parallelFor(0, x.size(), [&](std::size_t i) {
      double sum = 0.0;
      for (std::uint32_t j : grid.neighbors(std::uint32_t(i))) {
        const double q = norm(x[j] - x[i]) / h;
        if (q < 1.0) sum += clavetDensityWeight(q);
      }
      out[i] = sum;
    }, 512);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(x.size()));
  state.counters["neighbours"] = double(grid.totalNeighbors()) / double(x.size());
}

void BM_NeighbourGridBuild(benchmark::State& state) {
  const std::size_t n = std::size_t(state.range(0));
  ThreadLimit limit(int(state.range(1)));
  DamBreak d = makeDamBreak(n);
  NeighborGrid<3> grid;
  for (auto _ : state) grid.build(d.particles.positions(), d.settings.radius);
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(n));
}

/// One pass of the step, repeated on the dam break's state after a few steps (the profile of a
/// step: each pass's time as a multiple of BM_NeighbourSweep in the same run).
enum class Pass { ExternalForces, MovedCheck, Viscosity, Predict, ListBuild, Relaxation, Collisions, Velocities, Report };

void BM_ClavetPass(benchmark::State& state) {
  const std::size_t n = std::size_t(state.range(0));
  ThreadLimit limit(int(state.range(1)));
  const Pass pass = Pass(state.range(2));
  DamBreak d = makeDamBreak(n);
  ClavetModel<3> model(d.settings);
  const Vec3 g{{0, 0, -9.81}};
  const double dt = 1.0 / 240.0;
  const std::span<const Collider<3>> tank(&d.tank, 1);
  for (int k = 0; k < 3; ++k) model.step(d.particles, tank, g, dt);
  const ClavetSettings& s = d.settings;
  ParticleSet<3>& p = d.particles;
  NeighborGrid<3> grid;
  const double listRadius = s.radius * (1.0 + s.neighborSkin);
  grid.build(p.positions(), listRadius, NeighborGrid<3>::kAllPoints, NeighborGrid<3>::ListOrder::HigherFirst);
  std::vector<Vec3> builtAt(p.positions().begin(), p.positions().end());
  for (auto _ : state) {
    switch (pass) {
      case Pass::ExternalForces: applyExternalForces<3>(p.velocities(), g, dt); break;
      case Pass::MovedCheck: {
        const auto x = std::as_const(p).positions();
        benchmark::DoNotOptimize(parallelSum<double>(x.size(), 0.0, [&](std::size_t i) {
          return squaredNorm(x[i] - builtAt[i]) > 1e-4 ? 1.0 : 0.0;
        }));
        break;
      }
      case Pass::Viscosity: applyViscosity(p, grid, s, dt); break;
      case Pass::Predict: predictPositions(p, 0.0); break;
      case Pass::ListBuild: grid.build(p.positions(), listRadius, NeighborGrid<3>::kAllPoints, NeighborGrid<3>::ListOrder::HigherFirst); break;
      case Pass::Relaxation: doubleDensityRelaxation(p, grid, s, dt); break;
      case Pass::Collisions: resolveCollisions<3>(p, tank, s.collisionMargin, dt); break;
      case Pass::Velocities: velocitiesFromPositions(p, dt); break;
      case Pass::Report: {
        const auto v = std::as_const(p).velocities();
        benchmark::DoNotOptimize(parallelMax(p.size(), 0.0, [&](std::size_t i) { return squaredNorm(v[i]); }));
        break;
      }
    }
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(n));
}

void passes(benchmark::internal::Benchmark* b) {
  for (int threads : {1, 2})
    for (int pass = 0; pass <= int(Pass::Report); ++pass) b->Args({100000, threads, pass});
  b->ArgNames({"n", "threads", "pass"})->Unit(benchmark::kMillisecond)->UseRealTime();
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int threads : {1, 2})
    for (int n : {10000, 100000, 1000000}) b->Args({n, threads});
  b->Args({3000000, 2});
  b->ArgNames({"n", "threads"})->Unit(benchmark::kMillisecond)->UseRealTime();
}

// The same 10 steps from the same start at every size, so the sizes see the same flow (speed sets
// how often the Verlet lists are rebuilt) and their times compare.
BENCHMARK(BM_ClavetDamBreak)->Apply(sizes)->Iterations(10);
BENCHMARK(BM_ClavetSkin)
    ->ArgsProduct({{100000}, {1, 2}, {5, 10, 15, 20}})
    ->ArgNames({"n", "threads", "skin"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(10);
BENCHMARK(BM_NeighbourSweep)->Apply(sizes);
BENCHMARK(BM_NeighbourGridBuild)->Apply(sizes);
BENCHMARK(BM_ClavetPass)->Apply(passes);

}  // namespace
}  // namespace molten

BENCHMARK_MAIN();
