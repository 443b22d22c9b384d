#include "models/sph_pairs.h"

#include <algorithm>
#include <cmath>

#include "core/buffers.h"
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

namespace {
/// The boundary samples within h of the fluid's bounding box (the others meet no fluid particle):
/// a tank sampled whole holds several times the fluid's particles, most of them far from it.
template <int D>
void nearBoundary(std::span<const Vec<D>> fluid, std::span<const Vec<D>> boundary, double h,
                  std::vector<std::uint32_t>& near) {
  near.clear();
  Vec<D> lo, hi;
  for (int k = 0; k < D; ++k) { lo[k] = 1e300; hi[k] = -1e300; }
  for (const Vec<D>& x : fluid)
    for (int k = 0; k < D; ++k) { lo[k] = std::min(lo[k], x[k]); hi[k] = std::max(hi[k], x[k]); }
  for (std::uint32_t b = 0; b < boundary.size(); ++b) {
    bool inside = true;
    for (int k = 0; k < D && inside; ++k) inside = boundary[b][k] > lo[k] - h && boundary[b][k] < hi[k] + h;
    if (inside) near.push_back(b);
  }
}
}  // namespace

template <int D>
void PairBuilder<D>::build(std::span<const Vec<D>> fluid, std::span<const Vec<D>> boundary,
                           const PeriodicBox<D>& box, const CubicSplineKernel<D>& W, SphPairs<D>& out,
                           std::span<const double> fluidVolume, std::span<const double> boundaryVolume) {
  const double h = W.h;
  const std::uint32_t n = std::uint32_t(fluid.size());
  if (box.any()) {
    withImages(fluid, boundary, box, h);
  } else {
    // source[m] = n + b names boundary sample b, as withImages does for the whole set.
    nearBoundary<D>(fluid, boundary, h, near_);
    points.assign(fluid.begin(), fluid.end());
    source.resize(n + near_.size());
    for (std::uint32_t k = 0; k < n; ++k) source[k] = k;
    for (std::size_t q = 0; q < near_.size(); ++q) {
      points.push_back(boundary[near_[q]]);
      source[n + q] = n + near_[q];
    }
  }
  grid.build(points, h, fluid.size());  // lists for the fluid particles only
  out.fluidCount = n;
  out.offset.assign(n + 1, 0);
  for (std::uint32_t i = 0; i < n; ++i) out.offset[i + 1] = out.offset[i] + std::uint32_t(grid.neighbors(i).size());
  const std::size_t total = out.offset[n];
  resizeForOverwrite(out.pair, total);
  resizeForOverwrite(out.dWr, total);
  out.fluidEnd.resize(n);
  const bool density = fluidVolume.size() == fluid.size() && boundaryVolume.size() == boundary.size();
  out.density.resize(density ? n : 0);
  // The kernel's normalisation once, not per pair, and q once for W and W'(r)/r: the same values
  // as W.W and kernelDerivativeOverR, two divisions a pair fewer.
  const double s = W.normalisation(), tiny = 1e-12 * h, self = W.W(0.0);
  parallelFor(0, n, [&](std::size_t i) {
    std::uint32_t k = out.offset[i];
    double sum = density ? fluidVolume[i] * self : 0.0;
    auto put = [&](std::uint32_t m) {
      SphPair<D>& p = out.pair[k];
      const Vec<D> x = points[i] - points[m];
      const double r = norm(x), q = r / h;
      for (int c = 0; c < D; ++c) p.x[c] = float(x[c]);
      p.j = source[m];
      double dWr = 0.0, w = 0.0;
      if (q < 1.0) {
        if (r >= tiny) dWr = CubicSplineKernel<D>::slopeAt(s, q) / (h * r);
        w = CubicSplineKernel<D>::valueAt(s, q);
      }
      out.dWr[k] = float(dWr);
      if (density) sum += (p.j < n ? fluidVolume[p.j] : boundaryVolume[p.j - n]) * w;
      ++k;
    };
    // Fluid neighbours (and their periodic images) first: the solver iterations run over these only.
    for (std::uint32_t m : grid.neighbors(std::uint32_t(i)))
      if (source[m] < n) put(m);
    out.fluidEnd[i] = k;
    for (std::uint32_t m : grid.neighbors(std::uint32_t(i)))
      if (source[m] >= n) put(m);
    if (density) out.density[i] = sum;
  }, 512);
}

template struct PeriodicBox<2>;
template struct PeriodicBox<3>;
template struct PairBuilder<2>;
template struct PairBuilder<3>;

}  // namespace molten
