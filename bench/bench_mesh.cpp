// Surface meshing throughput: 100k particles (a jittered 50x50x40 block at 0.02 m spacing) ->
// OpenVDB level set (the defaults: radius 1.5 x spacing, voxel 2/3 x spacing, 1 smoothing pass) -> triangles ->
// attributes sampled on the vertices -> binary PLY bytes, at 1 and 2 threads.
// Goal: <= 2 s per frame on 2 cores.
//   ./build/bench/bench_mesh
#include <benchmark/benchmark.h>

#include <random>

#include "core/parallel.h"
#include "io/mesh_ply.h"
#include "pipeline/mesh_cache.h"

namespace {

constexpr double kSpacing = 0.02;  // m

molten::ParticleFrame jitteredBlock(int nx, int ny, int nz) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> jitter(-0.3f * float(kSpacing), 0.3f * float(kSpacing));
  molten::ParticleFrame f;
  f.count = std::size_t(nx) * std::size_t(ny) * std::size_t(nz);
  for (const char* name : {"x", "y", "z", "vx", "vy", "vz", "age", "temperature"})
    f.columns.push_back({name, false, {}, {}});
  for (auto& c : f.columns) c.values.reserve(f.count);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int idx[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) f.columns[std::size_t(a)].values.push_back(float((idx[a] + 0.5) * kSpacing) + jitter(rng));
        for (int a = 3; a < 6; ++a) f.columns[std::size_t(a)].values.push_back(jitter(rng));
        f.columns[6].values.push_back(float(i) / float(nx));          // an age ramp along x
        f.columns[7].values.push_back(1400.0f - 10.0f * float(k));    // K, cooler upwards
      }
  return f;
}

const molten::ParticleFrame& block() {
  static const molten::ParticleFrame frame = jitteredBlock(50, 50, 40);
  return frame;
}

void BM_MeshFrame(benchmark::State& state) {
  const molten::ThreadLimit threads(int(state.range(0)));
  std::size_t vertices = 0, triangles = 0;
  for (auto _ : state) {
    auto mesh = molten::meshFrame(block(), molten::SurfaceSettings{.spacing = kSpacing});
    const std::string bytes = molten::encodeMeshPly(mesh.value());
    benchmark::DoNotOptimize(bytes.data());
    vertices = mesh->geometry.vertices.size();
    triangles = mesh->geometry.triangles.size();
  }
  state.counters["particles"] = double(block().count);
  state.counters["vertices"] = double(vertices);
  state.counters["triangles"] = double(triangles);
}
BENCHMARK(BM_MeshFrame)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
