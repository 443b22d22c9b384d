#include "models/sph_pairs.h"

#include <cmath>

#include "core/parallel.h"

namespace molten {

template <int D>
void PeriodicBox<D>::wrap(Vec<D>& x) const {
  for (int k = 0; k < D; ++k) {
    if (!axis[k]) continue;
    const double L = hi[k] - lo[k];
    x[k] -= L * std::floor((x[k] - lo[k]) / L);
    if (x[k] >= hi[k]) x[k] -= L;  // rounding at the upper face
  }
}

// Ghost images: every point within h of a periodic face is copied shifted by +-L, including the
// corner combinations, so the ordinary grid search finds every periodic pair (requires L > 2h).
template <int D>
void PairBuilder<D>::withImages(std::span<const Vec<D>> a, std::span<const Vec<D>> b,
                                const PeriodicBox<D>& box, double h) {
  points.assign(a.begin(), a.end());
  points.insert(points.end(), b.begin(), b.end());
  source.resize(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) source[k] = std::uint32_t(k);
  if (!box.any()) return;
  const std::size_t n = points.size();
  int combos = 1;
  for (int k = 0; k < D; ++k) combos *= 3;
  for (std::size_t p = 0; p < n; ++p) {
    for (int c = 0; c < combos; ++c) {
      if (c == (combos - 1) / 2) continue;  // the shift (0, ..., 0): the point itself
      Vec<D> y = points[p];
      bool keep = true;
      int rest = c;
      for (int k = 0; k < D && keep; ++k, rest /= 3) {
        const int s = rest % 3 - 1;  // -1, 0, +1
        if (s == 0) continue;
        if (!box.axis[k]) { keep = false; break; }
        y[k] += s * (box.hi[k] - box.lo[k]);
        keep = y[k] >= box.lo[k] - h && y[k] < box.hi[k] + h;
      }
      if (!keep) continue;
      points.push_back(y);
      source.push_back(source[p]);
    }
  }
}

template <int D>
void PairBuilder<D>::build(std::span<const Vec<D>> fluid, std::span<const Vec<D>> boundary,
                           const PeriodicBox<D>& box, const CubicSplineKernel<D>& W, SphPairs<D>& out) {
  const double h = W.h;
  withImages(fluid, boundary, box, h);
  grid.build(points, h, fluid.size());  // lists for the fluid particles only
  const std::uint32_t n = std::uint32_t(fluid.size());
  out.fluidCount = n;
  out.offset.assign(n + 1, 0);
  for (std::uint32_t i = 0; i < n; ++i) out.offset[i + 1] = out.offset[i] + std::uint32_t(grid.neighbors(i).size());
  const std::size_t total = out.offset[n];
  out.j.resize(total);
  out.xij.resize(total);
  out.W.resize(total);
  out.dWr.resize(total);
  out.fluidEnd.resize(n);
  parallelFor(0, n, [&](std::size_t i) {
    std::uint32_t k = out.offset[i];
    auto put = [&](std::uint32_t m) {
      const Vec<D> x = points[i] - points[m];
      const double r = norm(x);
      out.j[k] = source[m];
      out.xij[k] = x;
      out.W[k] = W.W(r);
      out.dWr[k] = kernelDerivativeOverR(W, r);
      ++k;
    };
    // Fluid neighbours (and their periodic images) first: the solver iterations run over these only.
    for (std::uint32_t m : grid.neighbors(std::uint32_t(i)))
      if (source[m] < n) put(m);
    out.fluidEnd[i] = k;
    for (std::uint32_t m : grid.neighbors(std::uint32_t(i)))
      if (source[m] >= n) put(m);
  }, 512);
}

template struct PeriodicBox<2>;
template struct PeriodicBox<3>;
template struct PairBuilder<2>;
template struct PairBuilder<3>;

}  // namespace molten
