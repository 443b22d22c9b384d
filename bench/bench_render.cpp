// Preview renderer throughput: 100k particles (a jittered block) at 1280x720, auto-framed 3/4 view
// with the ground plane, at 1 and 2 threads. Goal: <= 1 s per frame on 2 cores, PNG encoding included.
// BM_RenderTerrainFrame: the same block standing on a heightfield hill (the terrain march, no
// backdrop cache: every frame of a moving camera pays it).
// BM_SurfaceFrame: the same block as `molten render --surface` draws it (OpenVDB level set,
// attributes on the vertices, z-buffered triangles); BM_SurfaceMesh and BM_SurfaceRaster are its
// two halves. Goal: <= 1.5 s per frame on 2 cores. Compare with BM_RenderFrame of the same run.
//   ./build/bench/bench_render
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>

#include "core/parallel.h"
#include "io/ply.h"
#include "pipeline/surface_preview.h"
#include "render/preview.h"
#include "render/world.h"

namespace {

molten::ParticleFrame jitteredBlock(int nx, int ny, int nz, double spacing) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> jitter(-0.3f * float(spacing), 0.3f * float(spacing));
  molten::ParticleFrame f;
  f.count = std::size_t(nx) * std::size_t(ny) * std::size_t(nz);
  for (const char* name : {"x", "y", "z", "vx", "vy", "vz", "age"}) f.columns.push_back({name, false, {}, {}});
  for (auto& c : f.columns) c.values.reserve(f.count);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int idx[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) f.columns[std::size_t(a)].values.push_back(float((idx[a] + 0.5) * spacing) + jitter(rng));
        for (int a = 3; a < 6; ++a) f.columns[std::size_t(a)].values.push_back(jitter(rng));
        f.columns[6].values.push_back(float(i) / float(nx));  // an age ramp along x
      }
  return f;
}

const molten::ParticleFrame& block() {
  static const molten::ParticleFrame frame = jitteredBlock(50, 50, 40, 0.02);
  return frame;
}

molten::PreviewSettings hd() {
  molten::PreviewSettings s;
  s.width = 1280;
  s.height = 720;
  return s;
}

void BM_RenderFrame(benchmark::State& state) {
  const molten::ThreadLimit threads(int(state.range(0)));
  const molten::PreviewContext context{3, 0.02, std::nullopt, nullptr};
  for (auto _ : state) {
    auto image = molten::renderPreview(block(), hd(), context);
    benchmark::DoNotOptimize(image.value().rgb.data());
  }
  state.counters["particles"] = double(block().count);
  state.SetItemsProcessed(state.iterations() * std::int64_t(block().count));
}
BENCHMARK(BM_RenderFrame)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderAndEncodeFrame(benchmark::State& state) {
  const molten::ThreadLimit threads(int(state.range(0)));
  const molten::PreviewContext context{3, 0.02, std::nullopt, nullptr};
  for (auto _ : state) {
    auto image = molten::renderPreview(block(), hd(), context);
    auto png = molten::encodePng(image.value());
    benchmark::DoNotOptimize(png.value().data());
  }
  state.counters["particles"] = double(block().count);
}
BENCHMARK(BM_RenderAndEncodeFrame)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

/// A 10 m x 10 m DEM, 101 x 101 nodes: a Gaussian hill 2 m high under the block, flat around it.
molten::World hill() {
  const int n = 101;
  std::vector<double> h(std::size_t(n * n));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = -4.5 + 0.1 * i, y = -4.5 + 0.1 * j;
      h[std::size_t(j * n + i)] = 2.0 * std::exp(-(x * x + y * y) / 8.0) - 2.0;
    }
  molten::Collider<3> c;
  c.shape = molten::ColliderShape::Heightfield;
  c.terrain = std::make_shared<molten::HeightGrid>(n, n, -4.5, -4.5, 0.1, std::move(h));
  return molten::World({c}, {});
}

void BM_RenderTerrainFrame(benchmark::State& state) {
  const molten::ThreadLimit threads(int(state.range(0)));
  const molten::World world = hill();
  const molten::WorldFrame posed = world.at(0.0);
  const molten::PreviewContext context{3, 0.02, std::nullopt, &posed};
  for (auto _ : state) {
    auto image = molten::renderPreview(block(), hd(), context);
    benchmark::DoNotOptimize(image.value().rgb.data());
  }
  state.counters["particles"] = double(block().count);
}
BENCHMARK(BM_RenderTerrainFrame)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SurfaceFrame(benchmark::State& state) {
  const molten::ThreadLimit threads(int(state.range(0)));
  const molten::PreviewContext context{.dimension = 3, .particleSpacing = 0.02};
  for (auto _ : state) {
    auto image = molten::renderSurfacePreview(block(), hd(), context);
    benchmark::DoNotOptimize(image.value().rgb.data());
  }
  state.counters["particles"] = double(block().count);
}
BENCHMARK(BM_SurfaceFrame)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SurfaceMesh(benchmark::State& state) {
  const molten::ThreadLimit threads(int(state.range(0)));
  const molten::PreviewContext context{.dimension = 3, .particleSpacing = 0.02};
  std::size_t triangles = 0;
  for (auto _ : state) {
    auto mesh = molten::meshPreviewSurface(block(), context);
    triangles = mesh.value().geometry.triangles.size();
    benchmark::DoNotOptimize(triangles);
  }
  state.counters["triangles"] = double(triangles);
}
BENCHMARK(BM_SurfaceMesh)->ArgName("threads")->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SurfaceRaster(benchmark::State& state) {
  const molten::ThreadLimit threads(int(state.range(0)));
  const molten::PreviewContext context{.dimension = 3, .particleSpacing = 0.02};
  static const molten::SurfaceMesh mesh = molten::meshPreviewSurface(block(), context).value();
  for (auto _ : state) {
    auto image = molten::renderSurfacePreview(block(), mesh, hd(), context);
    benchmark::DoNotOptimize(image.value().rgb.data());
  }
  state.counters["triangles"] = double(mesh.geometry.triangles.size());
}
BENCHMARK(BM_SurfaceRaster)->ArgName("threads")->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
