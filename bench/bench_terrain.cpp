// Collider look-up costs on sampled shapes: heightfield distance+normal (bilinear DEM), mesh SDF
// distance+normal (trilinear grid) against an analytic box, and the mesh -> SDF build.
//   ./build/bench/bench_terrain --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "core/collider.h"

namespace molten {
namespace {

TriangleMesh icosphere() {  // an icosahedron of radius 0.5, 20 faces
  const double t = (1.0 + std::sqrt(5.0)) / 2.0, s = 0.5 / std::sqrt(1.0 + t * t);
  TriangleMesh m;
  const double v[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                           {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (const auto& p : v) m.vertices.push_back(Vec3{{p[0] * s, p[1] * s, p[2] * s}});
  m.triangles = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  return m;
}

std::vector<Vec3> samplePoints(double half) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-half, half);
  std::vector<Vec3> x(4096);
  for (Vec3& p : x) p = Vec3{{u(rng), u(rng), u(rng)}};
  return x;
}

void lookups(benchmark::State& state, const Collider<3>& c, double half) {
  const std::vector<Vec3> x = samplePoints(half);
  for (auto _ : state)
    for (const Vec3& p : x) {
      benchmark::DoNotOptimize(c.distance(p));
      benchmark::DoNotOptimize(c.outwardNormal(p));
    }
  state.SetItemsProcessed(state.iterations() * std::int64_t(x.size()));
}

void BM_HeightfieldLookup(benchmark::State& state) {
  std::vector<double> h;
  for (int j = 0; j < 512; ++j)
    for (int i = 0; i < 512; ++i) h.push_back(std::sin(0.05 * i) * std::cos(0.03 * j));
  Collider<3> c;
  c.shape = ColliderShape::Heightfield;
  c.terrain = std::make_shared<HeightGrid>(512, 512, -2.0, -2.0, 4.0 / 511.0, h);
  lookups(state, c, 2.0);
}

void BM_MeshSdfLookup(benchmark::State& state) {
  Collider<3> c;
  c.shape = ColliderShape::Mesh;
  c.mesh = std::make_shared<SdfGrid>(SdfGrid::fromMesh(icosphere(), 0.02, 0.1));
  lookups(state, c, 0.6);
}

void BM_AnalyticBoxLookup(benchmark::State& state) {
  Collider<3> c;
  c.shape = ColliderShape::Box;
  c.halfExtents = Vec3{{0.4, 0.4, 0.4}};
  lookups(state, c, 0.6);
}

void BM_MeshToSdf(benchmark::State& state) {
  const TriangleMesh m = icosphere();
  const double voxel = 1.0 / double(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(SdfGrid::fromMesh(m, voxel, 3 * voxel));
  const auto n = SdfGrid::nodeCount(m, voxel, 3 * voxel);
  state.counters["nodes"] = double(n[0] * n[1] * n[2]);
}

BENCHMARK(BM_HeightfieldLookup);
BENCHMARK(BM_MeshSdfLookup);
BENCHMARK(BM_AnalyticBoxLookup);
BENCHMARK(BM_MeshToSdf)->Arg(32)->Arg(64)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace molten

BENCHMARK_MAIN();
