#pragma once
// Pair lists of the SPH model: for every fluid particle, its fluid and boundary neighbours within
// the kernel support, with periodic images, as gradW_ij = W'(r)/r x_ij in single precision: a
// pair is 16 bytes, and the solves stream them many times a sub-step (their tolerances, 1e-4
// relative and more, lie far above float rounding). The few passes that need r itself (Weiler's
// weights, the strain rate's correction) take it from the positions (pairOffset).
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "core/kernels.h"
#include "core/neighbor_grid.h"
#include "core/vec.h"

namespace molten {

/// Periodic box: on a periodic axis k, x and x + (hi - lo) e_k are the same point.
template <int D>
struct PeriodicBox {
  std::array<bool, 3> axis{};
  Vec<D> lo{}, hi{};
  bool any() const { for (int k = 0; k < D; ++k) if (axis[k]) return true; return false; }
  /// Wraps x into [lo, hi) on the periodic axes.
  void wrap(Vec<D>& x) const;
};

/// One pair: gradW_ij = W'(r)/r (x_i - x_j) (x_j: the periodic image of j within h) and j side by
/// side, 16 bytes (the AVX2 sweeps load both as one vector). j < fluidCount: a fluid particle;
/// else boundary sample j - fluidCount.
template <int D>
struct SphPair {
  std::array<float, D> g;
  std::uint32_t j;
  Vec<D> gradient() const {
    Vec<D> out;
    for (int c = 0; c < D; ++c) out[c] = double(g[c]);
    return out;
  }
};

template <int D>
struct SphPairs {
  std::uint32_t fluidCount = 0;
  std::vector<std::uint32_t> offset;  ///< CSR over fluid particles
  std::vector<std::uint32_t> fluidEnd;  ///< per particle: its fluid neighbours are [offset, fluidEnd)
  std::vector<SphPair<D>> pair;
  /// per fluid particle: sum_j V_j W_ij with its own term, from the double positions. Float x_ij
  /// would leave ~1e-8 of noise in it, and the pressure solves answer that noise with velocities
  /// of ~1e-8 h / dt.
  std::vector<double> density;
  /// Per fluid particle: its rank among those with wall pairs (their per-particle wall sums are
  /// kept for them alone, at this index), or kNoWalls; walled of them.
  static constexpr std::uint32_t kNoWalls = ~std::uint32_t(0);
  std::vector<std::uint32_t> wallIndex;
  std::uint32_t walled = 0;
  std::uint32_t j(std::uint32_t k) const { return pair[k].j; }
  std::size_t size() const { return pair.size(); }
  bool isBoundary(std::uint32_t k) const { return pair[k].j >= fluidCount; }
  std::uint32_t begin(std::uint32_t i) const { return offset[i]; }
  std::uint32_t end(std::uint32_t i) const { return offset[i + 1]; }
  std::uint32_t fluidEndOf(std::uint32_t i) const { return fluidEnd[i]; }
};

/// One writable 32-bit word per pair of a build, row by row: pair k of fluid particle i is
/// row(i)[k - begin(i)]. The words are the pair builder's grid lists, which the build has read
/// (every list entry became a pair), so a solve keeps per-pair values there until the next build
/// without memory of its own (the viscosity CG's weights).
template <int D>
struct PairWords {
  NeighborGrid<D>* grid = nullptr;
  std::uint32_t* row(std::uint32_t i) const { return grid->listWords(i).data(); }
};

/// Scratch of the pair build: the points' sources and the grid (and, periodic, the points with their images).
template <int D>
struct PairBuilder {
  NeighborGrid<D> grid;
  std::vector<Vec<D>> points;          ///< withImages' points (periodic builds; the others read theirs in place)
  std::vector<std::uint32_t> source;   ///< withImages' sources (periodic builds)

  /// Lists every pair i (fluid) - j (fluid or boundary) with |x_ij| < h, fluid neighbours first,
  /// and the densities sum_j V_j W_ij (the volumes: one per fluid particle and boundary sample).
  /// Boundary samples farther than h outside the fluid's bounding box stay out of the grid.
  void build(std::span<const Vec<D>> fluid, std::span<const Vec<D>> boundary, const PeriodicBox<D>& box,
             const CubicSplineKernel<D>& W, SphPairs<D>& out, std::span<const double> fluidVolume,
             std::span<const double> boundaryVolume);
  /// The last build's pairs' words (PairWords).
  PairWords<D> words() { return {&grid}; }
  /// Points plus their periodic images within h of the box faces; source[k] = original index.
  void withImages(std::span<const Vec<D>> a, std::span<const Vec<D>> b, const PeriodicBox<D>& box, double h);

 private:
  std::vector<std::uint32_t> near_;  ///< the boundary samples in points (non-periodic builds)
};

/// x_i - x_j, of the periodic image of x_j nearest x_i (the pair's image: within h, and the box
/// is wider than 2h), from the double positions.
template <int D>
inline Vec<D> pairOffset(const Vec<D>& xi, const Vec<D>& xj, const PeriodicBox<D>& box) {
  Vec<D> d = xi - xj;
  for (int k = 0; k < D; ++k)
    if (box.axis[k]) {
      const double L = box.hi[k] - box.lo[k];
      d[k] -= L * std::round(d[k] / L);
    }
  return d;
}

/// W'(r)/r of the cubic spline (support h): gradW(x_ij) = dWr * x_ij, zero at r = 0 and r >= h.
template <int D>
inline double kernelDerivativeOverR(const CubicSplineKernel<D>& W, double r) {
  const double q = r / W.h;
  if (q >= 1.0 || r < 1e-12 * W.h) return 0.0;
  return CubicSplineKernel<D>::slopeAt(W.normalisation(), q) / (W.h * r);
}

extern template struct PairBuilder<2>;
extern template struct PairBuilder<3>;

}  // namespace molten
