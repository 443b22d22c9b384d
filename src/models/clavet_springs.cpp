// Viscoelastic springs of Clavet et al. 2005: plasticity (Alg. 4) and elasticity (Alg. 3).
#include <algorithm>
#include <cmath>
#include <utility>

#include "core/parallel.h"
#include "models/clavet.h"

namespace molten {
namespace {

/// New springs for neighbour pairs (i < j, q < 1) that have none, in (i, j) order.
template <int D>
std::vector<std::uint64_t> missingSprings(const ParticleSet<D>& p, const NeighborGrid<D>& grid, double h) {
  constexpr std::size_t kBlock = 1024;
  const std::size_t n = p.size(), blocks = (n + kBlock - 1) / kBlock;
  const auto x = p.positions();
  const SpringStore& springs = p.springs();
  std::vector<std::vector<std::uint64_t>> found(blocks);
  parallelFor(0, blocks, [&](std::size_t b) {
    for (std::uint32_t i = std::uint32_t(b * kBlock); i < std::min(n, (b + 1) * kBlock); ++i)
      for (std::uint32_t j : grid.neighbors(i))
        if (j > i && squaredNorm(x[j] - x[i]) < h * h && springs.find(i, j) < 0)
          found[b].push_back(SpringStore::makeKey(i, j));
  }, 1);
  std::vector<std::uint64_t> all;
  for (auto& f : found) {
    std::sort(f.begin(), f.end());
    all.insert(all.end(), f.begin(), f.end());
  }
  return all;
}

}  // namespace

// Alg. 4: add springs between new neighbours, relax rest lengths beyond the tolerable deformation
// d = gamma L, remove springs longer than h.
template <int D>
void adjustSprings(ParticleSet<D>& p, const NeighborGrid<D>& grid, const ClavetSettings& s, double dt) {
  const double h = s.radius;
  const auto x = p.positions();
  SpringStore& springs = p.springs();
  const std::vector<std::uint64_t> added = missingSprings(p, grid, h);
  if (!added.empty()) {
    std::vector<std::uint64_t> keys;
    std::vector<double> lengths;
    keys.reserve(springs.size() + added.size());
    lengths.reserve(keys.capacity());
    std::size_t a = 0, b = 0;
    while (a < springs.size() || b < added.size()) {
      if (b == added.size() || (a < springs.size() && springs.key[a] < added[b])) {
        keys.push_back(springs.key[a]);
        lengths.push_back(springs.restLength[a++]);
      } else {
        const std::uint64_t k = added[b++];
        keys.push_back(k);
        lengths.push_back(s.springRestLength == SpringRestLength::Radius
                              ? h
                              : norm(x[SpringStore::second(k)] - x[SpringStore::first(k)]));
      }
    }
    springs.key.swap(keys);
    springs.restLength.swap(lengths);
  }
  const auto gamma = std::as_const(p).attribute("clavet_yield_ratio");  // thermal curves, if any
  const auto alpha = std::as_const(p).attribute("clavet_plasticity");
  parallelFor(0, springs.size(), [&](std::size_t k) {
    const std::uint32_t i = SpringStore::first(springs.key[k]), j = SpringStore::second(springs.key[k]);
    const double r = norm(x[j] - x[i]);
    if (r < h)
      springs.restLength[k] = plasticRestLength(springs.restLength[k], r, pairCoefficient(gamma, s.yieldRatio, i, j),
                                                pairCoefficient(alpha, s.plasticity, i, j), dt);
  }, 2048);
  std::size_t kept = 0;
  for (std::size_t k = 0; k < springs.size(); ++k) {
    if (springs.restLength[k] > h) continue;
    springs.key[kept] = springs.key[k];
    springs.restLength[kept++] = springs.restLength[k];
  }
  springs.key.resize(kept);
  springs.restLength.resize(kept);
}

// Alg. 3: D = dt^2 k_spring (1 - L/h)(L - r) n; x_i -= D/2, x_j += D/2. Serial: in place, spring
// order. Parallel: Jacobi from the current positions, gathered per particle in spring order.
template <int D>
void applySpringDisplacements(ParticleSet<D>& p, const ClavetSettings& s, double dt,
                              std::vector<Vec<D>>& scratch) {
  const SpringStore& springs = p.springs();
  const auto stiffness = std::as_const(p).attribute("clavet_spring_stiffness");  // thermal curve, if any
  if (springs.size() == 0 || (s.springStiffness == 0.0 && stiffness.empty())) return;
  auto x = p.positions();
  const auto prev = p.previousPositions();
  const auto m = p.masses();
  const double h = s.radius, dt2 = dt * dt;
  auto displacement = [&](std::size_t k) {
    const std::uint32_t i = SpringStore::first(springs.key[k]), j = SpringStore::second(springs.key[k]);
    const Vec<D> rij = x[j] - x[i];
    const double r = norm(rij), L = springs.restLength[k];
    if (r <= 0.0) return Vec<D>{};
    const double kSpring = pairCoefficient(stiffness, s.springStiffness, i, j);
    return pairDirection(prev[i], prev[j], rij, r) * (dt2 * kSpring * (1.0 - L / h) * (L - r));
  };
  if (s.execution == ClavetExecution::Serial) {
    for (std::size_t k = 0; k < springs.size(); ++k) {
      const std::uint32_t i = SpringStore::first(springs.key[k]), j = SpringStore::second(springs.key[k]);
      const Vec<D> Dk = displacement(k);
      x[i] -= Dk * (m[j] / (m[i] + m[j]));
      x[j] += Dk * (m[i] / (m[i] + m[j]));
    }
    return;
  }
  std::vector<Vec<D>> perSpring(springs.size());
  parallelFor(0, springs.size(), [&](std::size_t k) { perSpring[k] = displacement(k); }, 2048);
  // Gather: springs are sorted by i, so each particle's "first" springs are contiguous; its
  // "second" springs are collected by a stable counting sort on j.
  const std::size_t n = p.size();
  std::vector<std::uint32_t> firstStart(n + 1, 0), secondStart(n + 1, 0);
  for (std::uint64_t key : springs.key) {
    ++firstStart[SpringStore::first(key) + 1];
    ++secondStart[SpringStore::second(key) + 1];
  }
  for (std::size_t i = 0; i < n; ++i) {
    firstStart[i + 1] += firstStart[i];
    secondStart[i + 1] += secondStart[i];
  }
  std::vector<std::uint32_t> bySecond(springs.size());
  {
    std::vector<std::uint32_t> fill(secondStart.begin(), secondStart.end() - 1);
    for (std::uint32_t k = 0; k < springs.size(); ++k) bySecond[fill[SpringStore::second(springs.key[k])]++] = k;
  }
  scratch.assign(n, Vec<D>{});
  parallelFor(0, n, [&](std::size_t i) {
    Vec<D> dx{};
    for (std::uint32_t k = firstStart[i]; k < firstStart[i + 1]; ++k) {
      const std::uint32_t j = SpringStore::second(springs.key[k]);
      dx -= perSpring[k] * (m[j] / (m[i] + m[j]));
    }
    for (std::uint32_t s2 = secondStart[i]; s2 < secondStart[i + 1]; ++s2) {
      const std::uint32_t k = bySecond[s2];
      const std::uint32_t j = SpringStore::first(springs.key[k]);
      dx += perSpring[k] * (m[j] / (m[i] + m[j]));
    }
    scratch[i] = dx;
  }, 2048);
  parallelFor(0, n, [&](std::size_t i) { x[i] += scratch[i]; }, 4096);
}

template void adjustSprings<2>(ParticleSet<2>&, const NeighborGrid<2>&, const ClavetSettings&, double);
template void adjustSprings<3>(ParticleSet<3>&, const NeighborGrid<3>&, const ClavetSettings&, double);
template void applySpringDisplacements<2>(ParticleSet<2>&, const ClavetSettings&, double, std::vector<Vec<2>>&);
template void applySpringDisplacements<3>(ParticleSet<3>&, const ClavetSettings&, double, std::vector<Vec<3>>&);

}  // namespace molten
