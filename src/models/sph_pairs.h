#pragma once
// Pair lists of the SPH model: for every fluid particle, its fluid and boundary neighbours within
// the kernel support, with periodic images, x_ij, W_ij and W'(r)/r (so gradW_ij = dWr * x_ij).
#include <array>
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

template <int D>
struct SphPairs {
  std::uint32_t fluidCount = 0;
  std::vector<std::uint32_t> offset;  ///< CSR over fluid particles
  std::vector<std::uint32_t> fluidEnd;  ///< per particle: its fluid neighbours are [offset, fluidEnd)
  std::vector<std::uint32_t> j;       ///< < fluidCount: fluid particle; else boundary j - fluidCount
  std::vector<Vec<D>> xij;            ///< x_i - x_j (periodic image of j)
  std::vector<double> W, dWr;         ///< W(r) and W'(r) / r
  bool isBoundary(std::uint32_t k) const { return j[k] >= fluidCount; }
  std::uint32_t begin(std::uint32_t i) const { return offset[i]; }
  std::uint32_t end(std::uint32_t i) const { return offset[i + 1]; }
  std::uint32_t fluidEndOf(std::uint32_t i) const { return fluidEnd[i]; }
};

/// Scratch of the pair build: all points (fluid, boundary, periodic images) and their sources.
template <int D>
struct PairBuilder {
  NeighborGrid<D> grid;
  std::vector<Vec<D>> points;
  std::vector<std::uint32_t> source;

  /// Lists every pair i (fluid) - j (fluid or boundary) with |x_ij| < h, fluid neighbours first.
  void build(std::span<const Vec<D>> fluid, std::span<const Vec<D>> boundary, const PeriodicBox<D>& box,
             const CubicSplineKernel<D>& W, SphPairs<D>& out);
  /// Points plus their periodic images within h of the box faces; source[k] = original index.
  void withImages(std::span<const Vec<D>> a, std::span<const Vec<D>> b, const PeriodicBox<D>& box, double h);
};

/// W'(r)/r of the cubic spline (support h): gradW(x_ij) = dWr * x_ij, zero at r = 0 and r >= h.
template <int D>
inline double kernelDerivativeOverR(const CubicSplineKernel<D>& W, double r) {
  const double q = r / W.h;
  if (q >= 1.0 || r < 1e-12 * W.h) return 0.0;
  const double s = W.normalisation();
  const double dWdq = q <= 0.5 ? s * (18.0 * q * q - 12.0 * q) : -6.0 * s * (1.0 - q) * (1.0 - q);
  return dWdq / (W.h * r);
}

extern template struct PairBuilder<2>;
extern template struct PairBuilder<3>;

}  // namespace molten
