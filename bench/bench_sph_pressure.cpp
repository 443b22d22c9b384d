// Cost of one pressure iteration of the SPH model's two solvers on a frozen state: the 3D lava dam
// break at 48k (spacing 20 mm) or 197k particles (12.5 mm), mu = 1e3 Pa s, after 3 frames; every
// benchmark iteration runs 10 density-solve iterations (tolerance 0, so all 10) from the same
// velocities.
// Jacobi (BK17): two sweeps over the pairs per iteration; Gauss-Seidel: one coloured in-place sweep
// (it does more per pair: the neighbours' velocities are updated in place).
// avx2 = 0 runs the baseline (SSE2) sweep where the CPU has AVX2 (core/simd.h).
// Counter pairs_per_s: fluid pairs visited per second (pairs x iterations / time).
// Also: 10 iterations of the viscosity CG on the same state (viscosityIterations).
// Run: build/bench/bench_sph_pressure --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/lattice.h"
#include "core/parallel.h"
#include "core/simd.h"
#include "models/sph.h"
#include "sim/simulation.h"

namespace {

using namespace molten;

struct Frozen {
  SphSettings settings;
  CubicSplineKernel<3> kernel{0.04};
  SphBoundary<3> boundary;
  PairBuilder<3> builder;
  SphPairs<3> pairs;
  SphScratch<3> scratch;
  std::vector<Vec<3>> v;
  std::vector<Collider<3>> colliders;
  ParticleSet<3> particles;
  std::size_t fluidPairs = 0;
};

const Frozen& frozen(int spacingTenthMm) {
  static std::map<int, std::unique_ptr<Frozen>> cache;
  auto& slot = cache[spacingTenthMm];
  if (slot) return *slot;
  slot = [spacingTenthMm] {
    auto out = std::make_unique<Frozen>();
    auto scene = loadScene(std::string(MOLTEN_SOURCE_DIR) + "/scenes/lava_dam_break_sph.json",
                           {"particle_spacing=" + std::to_string(1e-4 * spacingTenthMm), "model.viscosity=1000"});
    Simulation<3> sim(scene.value());
    for (int k = 0; k < 3; ++k) sim.advanceFrame();
    out->settings = std::get<SphSettings>(scene.value().model);
    out->kernel = CubicSplineKernel<3>{out->settings.radius};
    const auto& p = sim.particles();
    sampleBoundary<3>(sim.colliders(), p.positions(), out->settings, out->boundary);
    computeBoundaryVolumes(out->boundary, out->settings, out->kernel);
    Frozen& s = *out;
    s.scratch.latticeSum = latticeKernelSum(s.kernel, s.settings.particleSpacing);
    s.scratch.volume.resize(p.size());
    for (std::size_t i = 0; i < p.size(); ++i)
      s.scratch.volume[i] = p.masses()[i] / (s.settings.restDensity * s.scratch.latticeSum);
    out->builder.build(p.positions(), out->boundary.x, PeriodicBox<3>{}, out->kernel, out->pairs, s.scratch.volume,
                       s.boundary.volume);
    s.scratch.boundaryVelocity.assign(s.boundary.x.size(), Vec<3>{});
    computeDensities(s.pairs, s.boundary, s.scratch);
    s.v.assign(p.velocities().begin(), p.velocities().end());
    s.particles = p;
    s.colliders.assign(sim.colliders().begin(), sim.colliders().end());
    computeViscosities<3>(s.particles, s.pairs, s.boundary, s.colliders, s.settings, s.particles.velocities(), s.scratch);
    for (std::uint32_t i = 0; i < s.pairs.fluidCount; ++i) s.fluidPairs += s.pairs.fluidEndOf(i) - s.pairs.begin(i);
    return out;
  }();
  return *slot;
}

void pressureIterations(benchmark::State& state) {
  const Frozen& f = frozen(int(state.range(2)));
  ThreadLimit limit(int(state.range(1)));
  simd::allowAvx2(state.range(3) != 0);
  SphScratch<3> scratch = f.scratch;
  std::vector<Vec<3>> v;
  constexpr int kIterations = 10;
  const double dt = 0.005;
  long done = 0;
  for (auto _ : state) {
    v = f.v;
    if (state.range(0) == 0)
      done += solvePressure<3>(f.pairs, PressureSolve{false, dt, 0.0, kIterations,
                                                      automaticRelaxation(f.settings.radius, f.settings.particleSpacing)},
                               v, scratch).iterations;
    else
      done += solvePressureGS<3>(f.pairs, f.builder.grid, false,
                                 PressureSolve{false, dt, 0.0, kIterations, kGaussSeidelRelaxation}, v, scratch).iterations;
    benchmark::DoNotOptimize(v.data());
  }
  state.counters["particles"] = double(f.pairs.fluidCount);
  state.counters["pairs_per_s"] = benchmark::Counter(double(f.fluidPairs) * double(done), benchmark::Counter::kIsRate);
  state.counters["iterations"] = double(done) / double(state.iterations());
  simd::allowAvx2(true);
}

// 10 iterations of the implicit viscosity CG (tolerance 0) from the frozen velocities, with its
// assembly (pair vectors, diagonal blocks) and the first residual: pairs_per_s counts the 10
// matrix products' fluid pairs.
void viscosityIterations(benchmark::State& state) {
  const Frozen& f = frozen(int(state.range(1)));
  ThreadLimit limit(int(state.range(0)));
  SphScratch<3> scratch = f.scratch;
  PairBuilder<3> builder = f.builder;  // its lists take the CG's pair weights
  std::vector<Vec<3>> v;
  constexpr int kIterations = 10;
  long done = 0;
  for (auto _ : state) {
    v = f.v;
    done += solveViscosity<3>(f.particles, f.pairs, builder.words(), f.boundary, f.colliders,
                              ViscositySolve<3>{f.settings.radius, 0.005, 0.0, kIterations}, v, scratch).iterations;
    benchmark::DoNotOptimize(v.data());
  }
  state.counters["particles"] = double(f.pairs.fluidCount);
  state.counters["pairs_per_s"] = benchmark::Counter(double(f.fluidPairs) * double(done), benchmark::Counter::kIsRate);
  state.counters["iterations"] = double(done) / double(state.iterations());
}

BENCHMARK(viscosityIterations)
    ->ArgNames({"threads", "spacing_0.1mm"})
    ->Args({1, 200})->Args({2, 200})->Args({2, 125})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK(pressureIterations)
    ->ArgNames({"gauss_seidel", "threads", "spacing_0.1mm", "avx2"})
    ->Args({0, 1, 200, 1})->Args({1, 1, 200, 0})->Args({1, 1, 200, 1})->Args({0, 2, 200, 1})->Args({1, 2, 200, 0})
    ->Args({1, 2, 200, 1})->Args({0, 2, 125, 1})->Args({1, 2, 125, 0})->Args({1, 2, 125, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
