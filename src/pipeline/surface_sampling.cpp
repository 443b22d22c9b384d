#include "pipeline/surface_sampling.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>

#include "core/kernels.h"
#include "core/parallel.h"

namespace molten {
namespace {

/// Particles sorted by a cell key (cells of edge h): the 27 cells around a point hold every
/// particle within h of it.
class CellIndex {
 public:
  CellIndex(std::span<const std::array<float, 3>> x, double h) : x_(x), h_(h) {
    key_.resize(x.size());
    order_.resize(x.size());
    std::iota(order_.begin(), order_.end(), 0u);
    for (std::size_t i = 0; i < x.size(); ++i) key_[i] = keyOf(cell(x[i][0]), cell(x[i][1]), cell(x[i][2]));
    std::stable_sort(order_.begin(), order_.end(), [&](std::uint32_t a, std::uint32_t b) { return key_[a] < key_[b]; });
    std::vector<std::uint64_t> sorted(x.size());
    for (std::size_t k = 0; k < x.size(); ++k) sorted[k] = key_[order_[k]];
    key_ = std::move(sorted);
  }
  template <class F>
  void forNear(const std::array<float, 3>& p, F&& visit) const {
    const std::int64_t c[3] = {cell(p[0]), cell(p[1]), cell(p[2])};
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto [lo, hi] = std::equal_range(key_.begin(), key_.end(), keyOf(c[0] + dx, c[1] + dy, c[2] + dz));
          for (auto it = lo; it != hi; ++it) visit(order_[std::size_t(it - key_.begin())]);
        }
  }

 private:
  std::int64_t cell(float v) const { return std::int64_t(std::floor(double(v) / h_)); }
  static std::uint64_t keyOf(std::int64_t i, std::int64_t j, std::int64_t k) {
    constexpr std::int64_t kBias = 1 << 20;  // 21 bits per axis: +-1M cells
    const auto part = [](std::int64_t v) { return std::uint64_t(std::clamp<std::int64_t>(v + kBias, 0, 2 * kBias - 1)); };
    return (part(i) << 42) | (part(j) << 21) | part(k);
  }
  std::span<const std::array<float, 3>> x_;
  double h_;
  std::vector<std::uint64_t> key_;
  std::vector<std::uint32_t> order_;
};

double distance2(const std::array<float, 3>& a, const std::array<float, 3>& b) {
  const double dx = double(a[0]) - b[0], dy = double(a[1]) - b[1], dz = double(a[2]) - b[2];
  return dx * dx + dy * dy + dz * dz;
}

std::uint32_t nearestParticle(std::span<const std::array<float, 3>> x, const std::array<float, 3>& p) {
  std::uint32_t best = 0;
  double bestD = std::numeric_limits<double>::infinity();
  for (std::uint32_t j = 0; j < x.size(); ++j)
    if (const double d = distance2(x[j], p); d < bestD) bestD = d, best = j;
  return best;
}

}  // namespace

std::vector<std::array<float, 3>> framePositions(const ParticleFrame& particles) {
  std::vector<std::array<float, 3>> x(particles.count, {0.0f, 0.0f, 0.0f});
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k)
    if (const PlyColumn* c = particles.column(names[k]); c && !c->integer)
      for (std::size_t i = 0; i < particles.count; ++i) x[i][k] = c->values[i];
  return x;
}

std::vector<PlyColumn> sampleParticleAttributes(const ParticleFrame& particles,
                                                std::span<const std::array<float, 3>> vertices, double support) {
  std::vector<const PlyColumn*> sources;
  std::vector<PlyColumn> out;
  for (const PlyColumn& c : particles.columns)
    if (!c.integer && c.name != "x" && c.name != "y" && c.name != "z") {
      sources.push_back(&c);
      out.push_back({c.name, false, std::vector<float>(vertices.size(), 0.0f), {}});
    }
  if (particles.count == 0 || sources.empty()) return out;
  const std::vector<std::array<float, 3>> x = framePositions(particles);
  const CellIndex index(x, support);
  const CubicSplineKernel<3> kernel{support};
  parallelFor(0, vertices.size(), [&](std::size_t v) {
    std::vector<double> sum(sources.size(), 0.0);
    double weight = 0.0;
    index.forNear(vertices[v], [&](std::uint32_t j) {
      const double w = kernel.W(std::sqrt(distance2(x[j], vertices[v])));
      if (w <= 0.0) return;
      weight += w;
      for (std::size_t a = 0; a < sources.size(); ++a) sum[a] += w * sources[a]->values[j];
    });
    if (weight > 0.0) {
      for (std::size_t a = 0; a < sources.size(); ++a) out[a].values[v] = float(sum[a] / weight);
    } else {
      const std::uint32_t j = nearestParticle(x, vertices[v]);
      for (std::size_t a = 0; a < sources.size(); ++a) out[a].values[v] = sources[a]->values[j];
    }
  }, 64);
  return out;
}

}  // namespace molten
