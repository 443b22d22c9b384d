// Implicit viscosity of Weiler, Koschier, Brand & Bender 2018 ("A physically consistent implicit
// viscosity solver for SPH fluids", CGF 37(2)). Their Laplacian (eq. 10)
//   lap v_i = 2(d+2) sum_j (m_j/rho_j) (v_ij . x_ij) / (|x_ij|^2 + 0.01 h^2) gradW_ij
// times mu/rho_i, in force form, is F_i = -sum_j g_ij x_ij (x_ij . v_ij) with the symmetric pair
// weight g_ij = 2(d+2) mu_ij c V_i V_j (-W'(r)/r) / (r^2 + 0.01 h^2) >= 0, V = m/(rho c) (lattice-
// corrected volumes, so that sum_j V_j W_ij = 1 as the Laplacian assumes; c V_i = m_i/rho_i). Backward Euler
// gives (M + dt L) v = M v*, symmetric positive definite, solved by CG (their Sec. 4) with the
// D x D block-Jacobi preconditioner, warm-started from v*. Pair forces are equal, opposite and
// along x_ij, so linear and angular momentum are conserved up to the CG residual.
// The spline's vector instantiations (core/kernels.h) are inlined into fluidBlockAvx2, so no vector
// crosses a call whose ABI this note is about.
#pragma GCC diagnostic ignored "-Wpsabi"
#include <algorithm>
#include <bit>
#include <cmath>

#include "core/attributes.h"
#include "core/buffers.h"
#include "core/parallel.h"
#include "core/simd.h"
#include "models/sph.h"
#include "models/sph_simd.h"

namespace molten {
namespace {

/// Inverts a symmetric D x D matrix (row-major) by cofactors; returns its determinant.
template <int D>
double invertBlock(const double* a, double* out) {
  if constexpr (D == 2) {
    const double det = a[0] * a[3] - a[1] * a[2];
    out[0] = a[3] / det; out[1] = -a[1] / det; out[2] = -a[2] / det; out[3] = a[0] / det;
    return det;
  } else {
    const double c0 = a[4] * a[8] - a[5] * a[7], c1 = a[5] * a[6] - a[3] * a[8], c2 = a[3] * a[7] - a[4] * a[6];
    const double det = a[0] * c0 + a[1] * c1 + a[2] * c2, inv = 1.0 / det;
    out[0] = c0 * inv; out[1] = (a[2] * a[7] - a[1] * a[8]) * inv; out[2] = (a[1] * a[5] - a[2] * a[4]) * inv;
    out[3] = c1 * inv; out[4] = (a[0] * a[8] - a[2] * a[6]) * inv; out[5] = (a[2] * a[3] - a[0] * a[5]) * inv;
    out[6] = c2 * inv; out[7] = (a[1] * a[6] - a[0] * a[7]) * inv; out[8] = (a[0] * a[4] - a[1] * a[3]) * inv;
    return det;
  }
}

/// invertBlock for a matrix that may be near singular (a particle with too few neighbours): false
/// then, and out is not to be used.
template <int D>
bool invertBlockChecked(const double* a, double* out) {
  double scale = 0.0;
  for (int k = 0; k < D; ++k) scale = std::max(scale, std::abs(a[k * D + k]));
  return std::abs(invertBlock<D>(a, out)) > 1e-3 * std::pow(scale, D);
}

/// Entries of a symmetric D x D block as stored: the diagonal, then the upper triangle row by row.
template <int D>
inline constexpr int kPacked = D * (D + 1) / 2;

template <int D>
constexpr int packedIndex(int r, int c) {
  if (r == c) return r;
  if (r > c) return packedIndex<D>(c, r);
  return D == 2 ? 2 : (r == 0 ? 2 + c : 5);  // 3D: xy 3, xz 4, yz 5
}

template <int D, class T>
Vec<D> applyBlock(const T* m, const Vec<D>& x) {
  Vec<D> y{};
  for (int r = 0; r < D; ++r)
    for (int c = 0; c < D; ++c) y[r] += double(m[packedIndex<D>(r, c)]) * x[c];
  return y;
}

/// Running sum of w x x^T (all D x D entries, each as (w x_r) x_c) in named registers: an array
/// indexed in the pair loop stays on the stack, one store-to-load round trip per entry and pair.
template <int D>
struct OuterSum;
template <>
struct OuterSum<2> {
  double m00 = 0.0, m01 = 0.0, m10 = 0.0, m11 = 0.0;
  void add(double w, const Vec<2>& x) {
    const double w0 = w * x[0], w1 = w * x[1];
    m00 += w0 * x[0]; m01 += w0 * x[1];
    m10 += w1 * x[0]; m11 += w1 * x[1];
  }
  void addTo(double* block) const {
    block[0] += m00; block[1] += m01; block[2] += m10; block[3] += m11;
  }
};
template <>
struct OuterSum<3> {
  double m00 = 0.0, m01 = 0.0, m02 = 0.0, m10 = 0.0, m11 = 0.0, m12 = 0.0, m20 = 0.0, m21 = 0.0, m22 = 0.0;
  void add(double w, const Vec<3>& x) {
    const double w0 = w * x[0], w1 = w * x[1], w2 = w * x[2];
    m00 += w0 * x[0]; m01 += w0 * x[1]; m02 += w0 * x[2];
    m10 += w1 * x[0]; m11 += w1 * x[1]; m12 += w1 * x[2];
    m20 += w2 * x[0]; m21 += w2 * x[1]; m22 += w2 * x[2];
  }
  void addTo(double* block) const {
    block[0] += m00; block[1] += m01; block[2] += m02;
    block[3] += m10; block[4] += m11; block[5] += m12;
    block[6] += m20; block[7] += m21; block[8] += m22;
  }
};

/// v_b of wall particle b: SphScratch::boundaryVelocity, or where that is empty (every wall a
/// collider at rest) its collider's velocity.
template <int D>
Vec<D> wallVelocity(const SphScratch<D>& s, const SphBoundary<D>& boundary,
                           std::span<const Collider<D>> colliders, std::uint32_t b) {
  return s.boundaryVelocity.size() == boundary.x.size() ? s.boundaryVelocity[b] : colliders[boundary.collider[b]].velocityAt(boundary.x[b]);
}

/// No-slip wall velocity of Morris, Fox & Zhu 1997 (JCP 136, eq. 28-29): a wall particle at depth
/// d_b behind the surface takes v_b = v_w - (d_b / d_i)(v_i - v_w), so that the velocity vanishes
/// at the surface and not half a layer behind it; beta = d_b / d_i is capped at 1.5 as there.
/// Linear in v_i, so the pair weight becomes (1 + beta) g_ib against v_w: still implicit and SPD.
inline double morrisFactor(double fluidDistance, double wallDepth) {
  constexpr double kBetaMax = 1.5;
  return 1.0 + (fluidDistance > 0.0 ? std::min(wallDepth / fluidDistance, kBetaMax) : kBetaMax);
}

/// Weiler's pair term g_ij x_ij x_ij^T without the viscosity and volumes, in the gradient form
/// the pairs store: -W'(r)/r / (r^2 + eps) x_ij x_ij^T = kernel gradW_ij gradW_ij^T with
/// kernel = -1 / (W'(r)/r (r^2 + eps)) = -h r / (dW/dq (r^2 + eps)), eps = 0.01 h^2, r from the
/// positions; 0 where the gradient vanishes (r >= h, or r ~ 0 as in kernelDerivativeOverR).
template <int D>
struct WeilerKernel {
  double h, s, eps;  ///< support, the spline's normalisation
  explicit WeilerKernel(double support)
      : h(support), s(CubicSplineKernel<D>{support}.normalisation()), eps(0.01 * support * support) {}
  /// The kernel where the gradient does not vanish; T: double, or a GCC vector of doubles (the
  /// AVX2 assembly), lane by lane.
  template <class T>
  T inside(T r, T r2) const {
    const T splat = T{} + s;  // s in every lane
    return -(h * r) / (CubicSplineKernel<D>::slopeAt(splat, r / h) * (r2 + eps));
  }
  double operator()(double r2) const {
    const double r = std::sqrt(r2);
    if (r / h >= 1.0 || r < 1e-12 * h) return 0.0;
    return inside(r, r2);
  }
};

/// The CG weight w_ij of fluid pair k of particle i (y_i -= w_ij gradW_ij (gradW_ij . x_j)), dt
/// g_ij in the gradient form, rounded to float as the CG stores it.
template <int D>
inline float fluidPairWeight(const SphPairs<D>& pairs, const SphScratch<D>& s, std::uint32_t i, std::uint32_t k,
                             double kernel, double Vi, double factor, double dt) {
  const std::uint32_t j = pairs.j(k);
  const double mu = 0.5 * (s.viscosity[i] + s.viscosity[j]);  // pair average
  return float(dt * (factor * mu * Vi * (s.volume[j] / pairs.density[j]) * kernel));
}

/// The CG weight of a row's m-th pair, kept as its float's bits (PairWords).
inline float weightAt(const std::uint32_t* row, std::uint32_t m) { return std::bit_cast<float>(row[m]); }
inline void storeWeight(std::uint32_t* row, std::uint32_t m, float w) { row[m] = std::bit_cast<std::uint32_t>(w); }

/// Where a pass reads the pairs' offsets from the positions (Weiler's kernel, the strain rate).
template <int D>
struct PairGeometry {
  std::span<const Vec<D>> fluid;
  const SphBoundary<D>& walls;
  PeriodicBox<D> box;
  WeilerKernel<D> weiler;
  /// x_i - x_j of pair k of fluid particle i
  Vec<D> offset(const SphPairs<D>& pairs, std::uint32_t i, std::uint32_t k) const {
    const std::uint32_t j = pairs.j(k);
    return pairOffset(fluid[i], j < pairs.fluidCount ? fluid[j] : walls.x[j - pairs.fluidCount], box);
  }
  double kernel(const SphPairs<D>& pairs, std::uint32_t i, std::uint32_t k) const {
    return weiler(squaredNorm(offset(pairs, i, k)));
  }
};

#if defined(MOLTEN_AVX2_KERNELS)
/// The fluid pairs of particle i in assembleViscosity with AVX2 + FMA: their weights (into row,
/// particle i's PairWords), and sum_j w_ij gradW_ij gradW_ij^T added to block (row-major 3 x 3) as
/// three row vectors. Returns the first wall pair, where the scalar loop goes on.
__attribute__((target("avx2,fma"))) std::uint32_t fluidBlockAvx2(const SphPairs<3>& pairs, const SphScratch<3>& s,
                                                                 const PairGeometry<3>& geometry, std::uint32_t i,
                                                                 double Vi, double factor, double dt,
                                                                 std::uint32_t* row, double* block) {
  __m256d row0 = _mm256_setzero_pd(), row1 = _mm256_setzero_pd(), row2 = _mm256_setzero_pd();
  const std::uint32_t begin = pairs.begin(i), end = pairs.fluidEndOf(i);
  // Weiler's kernel of four pairs at a time (a square root and a division each), off the periodic box.
  thread_local std::vector<double> kernels;
  kernels.resize(end - begin + 4);
  std::uint32_t k = begin;
  if (!geometry.box.any()) {
    const WeilerKernel<3>& K = geometry.weiler;
    const Vec<3>& xi = geometry.fluid[i];
    const Vec<3>* xf = geometry.fluid.data();
    const V4 zero = {};
    for (; k + 4 <= end; k += 4) {
      const FourOffsets o = fourOffsets(xi, xf[pairs.j(k)], xf[pairs.j(k + 1)], xf[pairs.j(k + 2)], xf[pairs.j(k + 3)]);
      const V4 r2 = o.x * o.x + o.y * o.y + o.z * o.z, r = __builtin_ia32_sqrtpd256(r2);
      const V4 out = ((r / K.h < 1.0) & (r >= 1e-12 * K.h)) ? K.inside(r, r2) : zero;
      __builtin_memcpy(&kernels[k - begin], &out, sizeof(V4));
    }
  }
  for (; k < end; ++k) kernels[k - begin] = geometry.kernel(pairs, i, k);
  for (k = begin; k < end; ++k) {
    const Vec<3> g = pairs.pair[k].gradient();
    const float w = fluidPairWeight<3>(pairs, s, i, k, kernels[k - begin], Vi, factor, dt);
    storeWeight(row, k - begin, w);
    const __m256d wg = _mm256_mul_pd(_mm256_set1_pd(double(w)), pairVectorAvx2(pairs.pair[k]));
    row0 = _mm256_fmadd_pd(_mm256_set1_pd(g[0]), wg, row0);
    row1 = _mm256_fmadd_pd(_mm256_set1_pd(g[1]), wg, row1);
    row2 = _mm256_fmadd_pd(_mm256_set1_pd(g[2]), wg, row2);
  }
  alignas(32) double rows[3][4];
  _mm256_store_pd(rows[0], row0);
  _mm256_store_pd(rows[1], row1);
  _mm256_store_pd(rows[2], row2);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) block[3 * r + c] += rows[r][c];
  return end;
}
#endif

/// The CG pair weights w_ij = dt g_ij (single precision, into PairWords; the product takes each
/// fluid pair's force from its rounded weight, equal and opposite at i and j), the right-hand side
/// b = M v* + dt sum_b g_ib x_ib (x_ib . v_b) (into SphScratch::residual, which the CG turns into
/// b - A v), the diagonal blocks m_i I + dt sum_j g_ij x_ij x_ij^T inverted (the preconditioner)
/// and their walls' part dt sum_b g_ib x_ib x_ib^T (the product takes the fluid part pair by
/// pair), all in the gradient form (WeilerKernel). Wall pairs use mu_b = friction mu_i (frozen
/// particles: mu_i, at rest).
template <int D>
void assembleViscosity(const ParticleSet<D>& p, const SphPairs<D>& pairs, const PairWords<D>& words,
                       const SphBoundary<D>& boundary,
                       std::span<const Collider<D>> colliders, SphScratch<D>& s, const ViscositySolve<D>& solve,
                       std::span<const Vec<D>> vStar) {
  const std::size_t n = pairs.fluidCount;
  const auto m = p.masses();
  const auto xi = p.positions();
  const double h = solve.radius, dt = solve.dt;
  const PairGeometry<D> geometry{xi, boundary, solve.box, WeilerKernel<D>{h}};
  const double factor = 2.0 * (D + 2) * s.laplacianCalibration;
  [[maybe_unused]] const bool wide = D == 3 && simd::avx2();  // the AVX2 kernel for the fluid pairs
  s.blockInverse.resize(n * kPacked<D>);
  s.residual.resize(n);
  s.wallBlock.resize(std::size_t(pairs.walled) * kPacked<D>);
  // Wall depths are kept by sampleBoundary (SphBoundary::depth); the fluid particle's distance is
  // taken once per collider (not per pair). A periodic image of a wall particle has its original's depth.
  parallelFor(0, n, [&](std::size_t i) {
    const double Vi = s.latticeSum * s.volume[i] / pairs.density[i];
    OuterSum<D> outer, wallOuter;
    Vec<D> rhs = vStar[i] * m[i];
    std::uint32_t distanceOf = ~std::uint32_t(0);  // the collider whose distance to x_i is cached
    double distance = 0.0;
    double block[D * D] = {};
    const std::uint32_t begin = pairs.begin(std::uint32_t(i));
    std::uint32_t* row = words.row(std::uint32_t(i));
    std::uint32_t k = begin;
#if defined(MOLTEN_AVX2_KERNELS)
    if constexpr (D == 3)
      if (wide) k = fluidBlockAvx2(pairs, s, geometry, std::uint32_t(i), Vi, factor, dt, row, block);
#endif
    for (; k < pairs.end(std::uint32_t(i)); ++k) {
      const std::uint32_t j = pairs.j(k);
      const Vec<D> grad = pairs.pair[k].gradient();
      const double kernel = geometry.kernel(pairs, std::uint32_t(i), k);
      if (!pairs.isBoundary(k)) {
        const float w = fluidPairWeight<D>(pairs, s, std::uint32_t(i), k, kernel, Vi, factor, dt);
        storeWeight(row, k - begin, w);
        outer.add(double(w), grad);
        continue;
      }
      const std::uint32_t b = j - pairs.fluidCount;
      double g;
      if (boundary.frozen(b)) {
        // A prescribed particle is a fluid neighbour held at its velocity (no slip, on the fluid's lattice).
        g = factor * s.viscosity[i] * Vi * boundary.volume[b] * kernel;
      } else {
        const Collider<D>& wall = colliders[boundary.collider[b]];
        if (boundary.collider[b] != distanceOf) {
          distanceOf = boundary.collider[b];
          distance = wall.distance(xi[i]);
        }
        const double beta = morrisFactor(distance, boundary.depth[b]);
        g = factor * wall.friction * s.viscosity[i] * Vi * boundary.volume[b] * kernel * beta;
      }
      rhs += grad * (dt * g * dot(grad, wallVelocity<D>(s, boundary, colliders, b)));
      wallOuter.add(dt * g, grad);
    }
    double walls[D * D] = {};
    wallOuter.addTo(walls);
    outer.addTo(block);
    for (int r = 0; r < D; ++r)
      for (int c = 0; c < D; ++c) block[r * D + c] += walls[r * D + c] + (r == c ? m[i] : 0.0);
    double inverse[D * D];
    invertBlock<D>(block, inverse);
    const std::uint32_t w = pairs.wallIndex[i];
    for (int r = 0; r < D; ++r)
      for (int c = r; c < D; ++c) {
        if (w != SphPairs<D>::kNoWalls) s.wallBlock[w * kPacked<D> + packedIndex<D>(r, c)] = walls[r * D + c];
        s.blockInverse[i * kPacked<D> + packedIndex<D>(r, c)] = float(inverse[r * D + c]);
      }
    s.residual[i] = rhs;
  }, 512);
}

/// The CG's search direction: Vec<D>, or in 3D with AVX2 padded vectors (PaddedVec3) for the
/// AVX2 product.
template <int D>
struct Direction {
  std::span<Vec<D>> plain;
  PaddedVec3* padded = nullptr;
  Vec<D> get(std::size_t i) const {
    if constexpr (D == 3)
      if (padded) return {padded[i].c[0], padded[i].c[1], padded[i].c[2]};
    return plain[i];
  }
  void set(std::size_t i, const Vec<D>& x) {
    if constexpr (D == 3)
      if (padded) {
        padded[i] = {{x[0], x[1], x[2], 0.0}};
        return;
      }
    plain[i] = x;
  }
};

#if defined(MOLTEN_AVX2_KERNELS)
/// sum + w g_ij (g_ij . (x_i - x_j)) of one pair (g_ij = gradW_ij), the dot product summed across the lanes in the vector.
__attribute__((target("avx2,fma"), always_inline)) inline __m256d pairTermAvx2(const SphPair<3>& q, float w, __m256d xi,
                                                                                const PaddedVec3* x, __m256d sum) {
  const __m256d a = pairVectorAvx2(q);
  const __m256d p = _mm256_mul_pd(a, _mm256_sub_pd(xi, _mm256_load_pd(x[q.j].c)));
  const __m256d half = _mm256_add_pd(p, _mm256_permute_pd(p, 0b0101));
  const __m256d dot = _mm256_add_pd(half, _mm256_permute2f128_pd(half, half, 1));
  return _mm256_fmadd_pd(a, _mm256_mul_pd(dot, _mm256_set1_pd(double(w))), sum);
}

/// applyBlock with AVX2 + FMA: a packed symmetric 3 x 3 block (xx yy zz xy xz yz, double or
/// float) times x, column by column; w stays 0.
template <class T>
__attribute__((target("avx2,fma"), always_inline)) inline __m256d applyBlockAvx2(const T* m, __m256d x) {
  __m256d y = _mm256_mul_pd(_mm256_setr_pd(m[0], m[3], m[4], 0.0), _mm256_permute4x64_pd(x, 0b00000000));
  y = _mm256_fmadd_pd(_mm256_setr_pd(m[3], m[1], m[5], 0.0), _mm256_permute4x64_pd(x, 0b01010101), y);
  return _mm256_fmadd_pd(_mm256_setr_pd(m[4], m[5], m[2], 0.0), _mm256_permute4x64_pd(x, 0b10101010), y);
}

/// Row i of the product with AVX2 + FMA: y_i = (m_i + W_i) x_i + sum_{fluid j} w_ij g_ij (g_ij .
/// (x_i - x_j)) (W_i: the walls' block), g_ij and x_j one vector each, two accumulators for the
/// FMA latency. Returns x_i . y_i.
__attribute__((target("avx2,fma"))) double productRowAvx2(const SphPairs<3>& pairs, const PairWords<3>& words,
                                                          const SphScratch<3>& s, double mass, const PaddedVec3* x,
                                                          std::uint32_t i, Vec<3>& y) {
  const std::uint32_t begin = pairs.begin(i), end = pairs.fluidEndOf(i);
  const SphPair<3>* pp = pairs.pair.data() + begin;
  const std::uint32_t* w = words.row(i);
  const __m256d xi = _mm256_load_pd(x[i].c);
  __m256d sum0 = _mm256_setzero_pd(), sum1 = _mm256_setzero_pd();
  const std::uint32_t count = end - begin;
  std::uint32_t m = 0;
  for (; m + 1 < count; m += 2) {
    sum0 = pairTermAvx2(pp[m], weightAt(w, m), xi, x, sum0);
    sum1 = pairTermAvx2(pp[m + 1], weightAt(w, m + 1), xi, x, sum1);
  }
  if (m < count) sum0 = pairTermAvx2(pp[m], weightAt(w, m), xi, x, sum0);
  __m256d yi = _mm256_fmadd_pd(_mm256_set1_pd(mass), xi, _mm256_add_pd(sum0, sum1));
  if (const std::uint32_t b = pairs.wallIndex[i]; b != SphPairs<3>::kNoWalls)
    yi = _mm256_add_pd(yi, applyBlockAvx2(&s.wallBlock[b * kPacked<3>], xi));
  alignas(32) double out[4];
  _mm256_store_pd(out, yi);
  y = {out[0], out[1], out[2]};
  return horizontalSumAvx2(_mm256_mul_pd(xi, yi));
}

/// Three doubles of a Vec<3> (24-byte stride) as one vector, w = 0, and back.
__attribute__((target("avx2,fma"), always_inline)) inline __m256d loadVec3(const Vec<3>& a) {
  return _mm256_maskload_pd(a.c, _mm256_set_epi64x(0, -1, -1, -1));
}
__attribute__((target("avx2,fma"), always_inline)) inline void storeVec3(Vec<3>& a, __m256d x) {
  _mm256_maskstore_pd(a.c, _mm256_set_epi64x(0, -1, -1, -1), x);
}

/// The CG's update of particles [begin, end) with AVX2 + FMA: v += alpha d, r -= alpha q; adds
/// r . z and r . r to dots[0], dots[1], z = P r (P: the packed float block inverses) not stored:
/// directionAvx2 computes it again.
__attribute__((target("avx2,fma"))) void updateAvx2(std::size_t begin, std::size_t end, double alpha, Vec<3>* v,
                                                    const PaddedVec3* d, Vec<3>* r, const Vec<3>* q,
                                                    const float* inverse, double* dots) {
  const __m256d a = _mm256_set1_pd(alpha);
  __m256d rz = _mm256_setzero_pd(), rr = _mm256_setzero_pd();
  for (std::size_t i = begin; i < end; ++i) {
    storeVec3(v[i], _mm256_fmadd_pd(_mm256_load_pd(d[i].c), a, loadVec3(v[i])));
    const __m256d ri = _mm256_fnmadd_pd(loadVec3(q[i]), a, loadVec3(r[i]));
    storeVec3(r[i], ri);
    const __m256d zi = applyBlockAvx2(inverse + i * kPacked<3>, ri);
    rz = _mm256_fmadd_pd(ri, zi, rz);
    rr = _mm256_fmadd_pd(ri, ri, rr);
  }
  alignas(32) double sums[2][4];
  _mm256_store_pd(sums[0], rz);
  _mm256_store_pd(sums[1], rr);
  dots[0] += (sums[0][0] + sums[0][1]) + sums[0][2];
  dots[1] += (sums[1][0] + sums[1][1]) + sums[1][2];
}

/// The CG's new direction d = P r + beta d of particles [begin, end) with AVX2: updateAvx2's z,
/// then a product and a sum, the scalar pass's bits (the empty asm keeps GCC from contracting
/// the two into an FMA).
__attribute__((target("avx2,fma"))) void directionAvx2(std::size_t begin, std::size_t end, double beta,
                                                       PaddedVec3* d, const Vec<3>* r, const float* inverse) {
  const __m256d b = _mm256_set1_pd(beta);
  for (std::size_t i = begin; i < end; ++i) {
    const __m256d zi = applyBlockAvx2(inverse + i * kPacked<3>, loadVec3(r[i]));
    __m256d scaled = _mm256_mul_pd(_mm256_load_pd(d[i].c), b);
    asm("" : "+x"(scaled));
    _mm256_store_pd(d[i].c, _mm256_add_pd(zi, scaled));
  }
}
#endif

/// y = (M + dt L) x over fluid particles (boundary velocities live in the right-hand side):
/// y_i = (m_i + W_i) x_i + sum_{fluid j} w_ij g_ij (g_ij . (x_i - x_j)) (g_ij = gradW_ij; W_i the
/// walls' part of the diagonal block, the fluid pairs' part taken pair by pair, so that a uniform
/// x gives exactly m_i x_i away from walls). Returns sum_i x_i . y_i (the CG step's d . A d).
template <int D>
double multiply(const SphPairs<D>& pairs, const PairWords<D>& words, const SphScratch<D>& s,
                std::span<const double> mass, const Direction<D>& x, std::span<Vec<D>> y) {
  return parallelSum<double>(pairs.fluidCount, 0.0, [&](std::size_t i) {
#if defined(MOLTEN_AVX2_KERNELS)
    if constexpr (D == 3)
      if (x.padded) return productRowAvx2(pairs, words, s, mass[i], x.padded, std::uint32_t(i), y[i]);
#endif
    const Vec<D> xi = x.get(i);
    Vec<D> sum{};
    const std::uint32_t begin = pairs.begin(std::uint32_t(i));
    const std::uint32_t* w = words.row(std::uint32_t(i));
    for (std::uint32_t k = begin; k < pairs.fluidEndOf(std::uint32_t(i)); ++k) {
      const Vec<D> a = pairs.pair[k].gradient();
      sum += a * (double(weightAt(w, k - begin)) * dot(a, xi - x.plain[pairs.j(k)]));
    }
    sum += xi * mass[i];
    if (const std::uint32_t b = pairs.wallIndex[i]; b != SphPairs<D>::kNoWalls)
      sum += applyBlock<D>(&s.wallBlock[b * kPacked<D>], xi);
    y[i] = sum;
    return dot(xi, sum);
  });
}

template <int D>
double dotAll(std::span<const Vec<D>> a, std::span<const Vec<D>> b) {
  return parallelSum<double>(a.size(), 0.0, [&](std::size_t i) { return dot(a[i], b[i]); });
}

}  // namespace

namespace {
// v_j - v_i of a wall pair as the viscosity solve sees it: a collider sample carries the Morris
// velocity v_w - (beta)(v_i - v_w) (morrisFactor = 1 + beta) scaled by the friction, so the rate
// of a fluid particle sheared against a no-slip floor is its velocity over its distance to the
// surface, not over the distance to the sample (half of it); a prescribed particle has its own.
template <int D>
Vec<D> wallVelocityDifference(const SphBoundary<D>& boundary, std::span<const Collider<D>> colliders,
                              const SphScratch<D>& s, std::uint32_t b, const Vec<D>& xi, const Vec<D>& vi,
                              std::uint32_t& distanceOf, double& distance) {
  if (boundary.frozen(b)) return s.boundaryVelocity[b] - vi;
  const Collider<D>& wall = colliders[boundary.collider[b]];
  if (boundary.collider[b] != distanceOf) {
    distanceOf = boundary.collider[b];
    distance = wall.distance(xi);
  }
  return (wallVelocity<D>(s, boundary, colliders, b) - vi) * (wall.friction * morrisFactor(distance, boundary.depth[b]));
}

template <int D>
double strainRate(const SphPairs<D>& pairs, const SphBoundary<D>& boundary, std::span<const Collider<D>> colliders,
                  const SphScratch<D>& s, const PairGeometry<D>& geometry, std::span<const Vec<D>> v, std::uint32_t i) {
  double grad[D][D] = {}, moment[D * D] = {};
  std::uint32_t distanceOf = ~std::uint32_t(0);
  double distance = 0.0;
  const Vec<D>& xi = geometry.fluid[i];
  for (std::uint32_t k = pairs.begin(i); k < pairs.end(i); ++k) {
    const std::uint32_t j = pairs.j(k);
    const bool wall = pairs.isBoundary(k);
    const double V = wall ? s.volume[i] : s.volume[j] / pairs.density[j];
    const Vec<D> g = pairs.pair[k].gradient(), xij = geometry.offset(pairs, i, k);
    const Vec<D> dv = (wall ? wallVelocityDifference<D>(boundary, colliders, s, j - pairs.fluidCount, xi, v[i],
                                                        distanceOf, distance)
                            : v[j] - v[i]) * V;
    for (int r = 0; r < D; ++r)
      for (int c = 0; c < D; ++c) {
        grad[r][c] += dv[r] * g[c];
        moment[r * D + c] -= V * g[r] * xij[c];
      }
  }
  // Kernel-gradient correction (Bonet & Lok 1999): grad v B^-1, B = sum_j V_j x_ji gradW_ij^T, exact
  // for linear fields also where the neighbourhood is cut by the free surface.
  {
    double inv[D * D];
    if (invertBlockChecked<D>(moment, inv)) {
      double g2[D][D] = {};
      for (int r = 0; r < D; ++r)
        for (int c = 0; c < D; ++c)
          for (int k = 0; k < D; ++k) g2[r][c] += grad[r][k] * inv[k * D + c];
      for (int r = 0; r < D; ++r)
        for (int c = 0; c < D; ++c) grad[r][c] = g2[r][c];
    }
  }
  double dd = 0.0;
  for (int r = 0; r < D; ++r)
    for (int c = 0; c < D; ++c) dd += 0.25 * (grad[r][c] + grad[c][r]) * (grad[r][c] + grad[c][r]);
  return std::sqrt(2.0 * dd);
}
}  // namespace

// Papanastasiou 1987: mu_eff = mu + tau0 (1 - exp(-m gamma)) / gamma, gamma = sqrt(2 D:D) from the
// SPH velocity gradient sum_j V_j (v_j - v_i) gradW_ij^T, wall pairs included (the velocity the
// viscosity solve gives them, lattice volume m_i/(rho0 c): without them the rate near a no-slip
// wall is too low and the yield stress acts too strongly at the base); capped at maxViscosity.
template <int D>
void computeViscosities(const ParticleSet<D>& p, const SphPairs<D>& pairs, const SphBoundary<D>& boundary,
                        std::span<const Collider<D>> colliders, const SphSettings& st,
                        std::span<const Vec<D>> v, SphScratch<D>& s) {
  const std::size_t n = pairs.fluidCount;
  const auto field = p.attribute(kViscosity);
  const auto yield = p.attribute(kYieldStress);  // tau0(T) of the thermal stage, per particle
  const auto x = p.positions();
  const PairGeometry<D> geometry{x, boundary, periodicBoxOf<D>(st), WeilerKernel<D>{st.radius}};
  s.viscosity.resize(n);
  parallelFor(0, n, [&](std::size_t i) {
    double mu = field.empty() ? st.viscosity : double(field[i]);
    const double tau0 = yield.empty() ? st.yieldStress : double(yield[i]);
    if (tau0 > 0.0) {
      const double rate = strainRate<D>(pairs, boundary, colliders, s, geometry, v, std::uint32_t(i)), mr = st.regularisation * rate;
      const double yieldTerm = mr > 1e-8 ? tau0 * (1.0 - std::exp(-mr)) / rate : tau0 * st.regularisation;
      mu = std::min(mu + yieldTerm, std::max(st.maxViscosity, mu));
    }
    s.viscosity[i] = mu;
  }, 512);
}

template <int D>
SolveResult solveViscosity(const ParticleSet<D>& p, const SphPairs<D>& pairs, const PairWords<D>& words,
                           const SphBoundary<D>& boundary, std::span<const Collider<D>> colliders,
                           const ViscositySolve<D>& solve, std::span<Vec<D>> v, SphScratch<D>& s) {
  const std::size_t n = pairs.fluidCount;
  const std::span<Vec<D>> warm = solve.warm;
  assembleViscosity(p, pairs, words, boundary, colliders, s, solve, std::span<const Vec<D>>(v));
  // Warm start (as SPlisHSPlasH's Weiler solver): v* plus the previous sub-step's viscous change.
  const bool warmStart = warm.size() == n;
  if (warmStart)  // warm holds v* until the solve is done
    parallelFor(0, n, [&](std::size_t i) {
      const Vec<D> vStar = v[i];
      v[i] += warm[i];
      warm[i] = vStar;
    }, 4096);
  s.product.resize(n);
  auto& r = s.residual; auto& q = s.product;
  Direction<D> d;
  if constexpr (D == 3)
    if (simd::avx2()) d.padded = paddedVectors(s.paddedVelocity, n);  // free outside the pressure sweeps
  if (!d.padded) {
    s.direction.resize(n);
    d.plain = s.direction;
  }
  // z = P r (the block-Jacobi preconditioner) is computed where it is used, never stored.
  auto precondition = [&](std::size_t i) { return applyBlock<D>(&s.blockInverse[i * kPacked<D>], r[i]); };
  const double bNorm = std::sqrt(dotAll<D>(r, r));  // r holds b until r = b - A v below
  parallelFor(0, n, [&](std::size_t i) { d.set(i, v[i]); }, 4096);  // d = v for the product A v
  multiply<D>(pairs, words, s, p.masses(), d, q);
  parallelFor(0, n, [&](std::size_t i) {
    r[i] = r[i] - q[i];
    d.set(i, precondition(i));
  }, 4096);
  double rz = parallelSum<double>(n, 0.0, [&](std::size_t i) { return dot(r[i], precondition(i)); });
  double residual = bNorm > 0.0 ? std::sqrt(dotAll<D>(r, r)) / bNorm : 0.0;
  int it = 0;
  // Preconditioned CG; each iteration is three passes: q = A d (with d . q), the updates of v and r
  // (with r . z and r . r), and the new direction d = z + beta d (z = P r again).
  struct Dots { double rz = 0.0, rr = 0.0; };
  std::vector<Dots> partial;
  while (it < solve.maxIterations && residual > solve.tolerance && std::isfinite(residual)) {
    const double alpha = rz / multiply<D>(pairs, words, s, p.masses(), d, q);
    const auto sum = [](const Dots& a, const Dots& b) { return Dots{a.rz + b.rz, a.rr + b.rr}; };
    Dots dots;
#if defined(MOLTEN_AVX2_KERNELS)
    if constexpr (D == 3)
      if (d.padded) {
        // Runs of particles split independently of the thread count; their sums folded in order.
        constexpr std::size_t kRun = 1024;
        partial.assign((n + kRun - 1) / kRun, Dots{});
        parallelFor(0, partial.size(), [&](std::size_t b) {
          double out[2] = {0.0, 0.0};
          updateAvx2(b * kRun, std::min(n, (b + 1) * kRun), alpha, v.data(), d.padded, r.data(), q.data(),
                     s.blockInverse.data(), out);
          partial[b] = {out[0], out[1]};
        }, 1);
        for (const Dots& p : partial) dots = sum(dots, p);
      }
#endif
    if (!d.padded)
      dots = parallelReduce(n, Dots{}, [&](std::size_t i) {
        v[i] += d.get(i) * alpha;
        r[i] -= q[i] * alpha;
        return Dots{dot(r[i], precondition(i)), dot(r[i], r[i])};
      }, sum);
    const double beta = dots.rz / rz;
    rz = dots.rz;
#if defined(MOLTEN_AVX2_KERNELS)
    if constexpr (D == 3)
      if (d.padded)
        parallelForRange(0, n, 4096, [&](std::size_t begin, std::size_t end) {
          directionAvx2(begin, end, beta, d.padded, r.data(), s.blockInverse.data());
        });
#endif
    if (!d.padded) parallelFor(0, n, [&](std::size_t i) { d.set(i, precondition(i) + d.get(i) * beta); }, 4096);
    residual = std::sqrt(dots.rr) / bNorm;
    ++it;
  }
  if (warmStart) parallelFor(0, n, [&](std::size_t i) { warm[i] = v[i] - warm[i]; }, 4096);
  return {it, residual};
}

#define MOLTEN_INSTANTIATE_SPH_VISCOSITY(D)                                                                 \
  template void computeViscosities<D>(const ParticleSet<D>&, const SphPairs<D>&, const SphBoundary<D>&,     \
                                      std::span<const Collider<D>>, const SphSettings&,                     \
                                      std::span<const Vec<D>>, SphScratch<D>&);                             \
  template SolveResult solveViscosity<D>(const ParticleSet<D>&, const SphPairs<D>&, const PairWords<D>&,      \
                                         const SphBoundary<D>&,                                              \
                                         std::span<const Collider<D>>, const ViscositySolve<D>&,             \
                                         std::span<Vec<D>>, SphScratch<D>&);

MOLTEN_INSTANTIATE_SPH_VISCOSITY(2)
MOLTEN_INSTANTIATE_SPH_VISCOSITY(3)

}  // namespace molten
