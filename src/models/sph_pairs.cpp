// The spline's vector instantiations (core/kernels.h) are inlined into pairValuesAvx, so no vector
// crosses a call whose ABI this note is about.
#pragma GCC diagnostic ignored "-Wpsabi"
#include "models/sph_pairs.h"

#include <algorithm>
#include <cmath>

#include "core/buffers.h"
#include "core/parallel.h"
#include "core/simd.h"
#include "models/sph_simd.h"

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
#if defined(MOLTEN_AVX2_KERNELS)
/// PairValues::compute for 3D, four candidates at a time with AVX (no FMA: the sums and products
/// of the scalar loop, one by one, so every value has the same bits; sqrt and division are exact
/// in both). Returns how many candidates it did (a multiple of 4); the scalar loop does the rest.
__attribute__((target("avx2"))) std::size_t pairValuesAvx(const PointSpans<3>& points, std::uint32_t i,
                                                          std::span<const std::uint32_t> list, double h, double s,
                                                          double tiny, double* gx, double* gy, double* gz,
                                                          double* w) {
  const Vec<3> xi = points[i];
  const V4 hv = {h, h, h, h}, sv = {s, s, s, s}, zero = {0.0, 0.0, 0.0, 0.0};
  std::size_t c = 0;
  for (; c + 4 <= list.size(); c += 4) {
    const FourOffsets o = fourOffsets(xi, points[list[c]], points[list[c + 1]], points[list[c + 2]], points[list[c + 3]]);
    const V4 r = __builtin_ia32_sqrtpd256(o.x * o.x + o.y * o.y + o.z * o.z), q = r / hv;
    const auto inside = q < 1.0;
    const V4 slope = CubicSplineKernel<3>::slopeAt(sv, q) / (hv * r);
    const V4 d = (inside & (r >= tiny)) ? slope : zero, v = inside ? CubicSplineKernel<3>::valueAt(sv, q) : zero;
    const V4 g0 = d * o.x, g1 = d * o.y, g2 = d * o.z;
    __builtin_memcpy(gx + c, &g0, sizeof(V4));
    __builtin_memcpy(gy + c, &g1, sizeof(V4));
    __builtin_memcpy(gz + c, &g2, sizeof(V4));
    __builtin_memcpy(w + c, &v, sizeof(V4));
  }
  return c;
}
#endif

/// The boundary samples within h of the fluid's bounding box (the others meet no fluid particle):
/// a tank sampled whole holds several times the fluid's particles, most of them far from it.
template <int D>
void nearBoundary(std::span<const Vec<D>> fluid, std::span<const Vec<D>> boundary, double h,
                  std::vector<std::uint32_t>& near) {
  near.clear();
  Vec<D> lo, hi;
  boundingBox(fluid, lo, hi);
  for (std::uint32_t b = 0; b < boundary.size(); ++b) {
    bool inside = true;
    for (int k = 0; k < D && inside; ++k) inside = boundary[b][k] > lo[k] - h && boundary[b][k] < hi[k] + h;
    if (inside) near.push_back(b);
  }
}
}  // namespace

/// gradW_ij (W'(r)/r x_ij) and W of every candidate in one list (the grid's: all within h), before
/// they are sorted into fluid and wall pairs.
template <int D>
struct PairValues {
  std::array<std::vector<double>, D> g;
  std::vector<double> w;

  void compute(const PointSpans<D>& points, std::uint32_t i, std::span<const std::uint32_t> list, double h,
               double s, double tiny, [[maybe_unused]] bool wide) {
    for (auto& c : g) c.resize(list.size());
    w.resize(list.size());
    std::size_t c = 0;
#if defined(MOLTEN_AVX2_KERNELS)
    if constexpr (D == 3)
      if (wide) c = pairValuesAvx(points, i, list, h, s, tiny, g[0].data(), g[1].data(), g[2].data(), w.data());
#endif
    for (; c < list.size(); ++c) {
      const Vec<D> d = points[i] - points[list[c]];
      const double r = norm(d), q = r / h;
      const double dWr = q < 1.0 && r >= tiny ? CubicSplineKernel<D>::slopeAt(s, q) / (h * r) : 0.0;
      for (int k = 0; k < D; ++k) g[k][c] = dWr * d[k];
      w[c] = q < 1.0 ? CubicSplineKernel<D>::valueAt(s, q) : 0.0;
    }
  }
};

template <int D>
void PairBuilder<D>::build(std::span<const Vec<D>> fluid, std::span<const Vec<D>> boundary,
                           const PeriodicBox<D>& box, const CubicSplineKernel<D>& W, SphPairs<D>& out,
                           std::span<const double> fluidVolume, std::span<const double> boundaryVolume) {
  const double h = W.h;
  const std::uint32_t n = std::uint32_t(fluid.size());
  PointSpans<D> all;
  if (box.any()) {
    withImages(fluid, boundary, box, h);
    all = {points, {}, {}};
  } else {
    // The fluid, then the boundary samples near it, read in place (their sources: sourceOf).
    nearBoundary<D>(fluid, boundary, h, near_);
    std::vector<Vec<D>>().swap(points);
    std::vector<std::uint32_t>().swap(source);
    all = {fluid, boundary, near_};
  }
  // The particle or sample a grid point stands for: n + b names boundary sample b.
  const bool periodic = box.any();
  auto sourceOf = [&](std::uint32_t m) { return periodic ? source[m] : m < n ? m : n + near_[m - n]; };
  grid.build(all, h, fluid.size());  // lists for the fluid particles only
  out.fluidCount = n;
  out.offset.assign(n + 1, 0);
  for (std::uint32_t i = 0; i < n; ++i) out.offset[i + 1] = out.offset[i] + std::uint32_t(grid.neighbors(i).size());
  const std::size_t total = out.offset[n];
  resizeForOverwrite(out.pair, total);
  out.fluidEnd.resize(n);
  out.density.resize(n);
  // The kernel's normalisation once, not per pair, and q once for W and W'(r)/r: the same values
  // as W.W and kernelDerivativeOverR, two divisions a pair fewer.
  const double s = W.normalisation(), tiny = 1e-12 * h, self = W.W(0.0);
  const bool wide = D == 3 && simd::avx2();  // the AVX pair values
  parallelFor(0, n, [&](std::size_t i) {
    const std::span<const std::uint32_t> list = grid.neighbors(std::uint32_t(i));
    thread_local PairValues<D> values;
    values.compute(all, std::uint32_t(i), list, h, s, tiny, wide);
    std::uint32_t k = out.offset[i];
    double sum = fluidVolume[i] * self;
    auto put = [&](std::size_t c, std::uint32_t j) {
      SphPair<D>& p = out.pair[k];
      for (int d = 0; d < D; ++d) p.g[d] = float(values.g[d][c]);
      p.j = j;
      sum += (j < n ? fluidVolume[j] : boundaryVolume[j - n]) * values.w[c];
      ++k;
    };
    // Fluid neighbours (and their periodic images) first: the solver iterations run over these only.
    for (std::size_t c = 0; c < list.size(); ++c)
      if (const std::uint32_t j = sourceOf(list[c]); j < n) put(c, j);
    out.fluidEnd[i] = k;
    for (std::size_t c = 0; c < list.size(); ++c)
      if (const std::uint32_t j = sourceOf(list[c]); j >= n) put(c, j);
    out.density[i] = sum;
  }, 512);
  out.wallIndex.resize(n);
  out.walled = 0;
  for (std::uint32_t i = 0; i < n; ++i) out.wallIndex[i] = out.end(i) > out.fluidEnd[i] ? out.walled++ : SphPairs<D>::kNoWalls;
}

template struct PeriodicBox<2>;
template struct PeriodicBox<3>;
template struct PairBuilder<2>;
template struct PairBuilder<3>;

}  // namespace molten
