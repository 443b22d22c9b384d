#pragma once
// The AVX2 layout the SPH kernels share (3D): a vector is 4 doubles, w = 0, 32-byte aligned, so a
// neighbour's value is one 256-bit load; a pair's gradW_ij is one 128-bit load (SphPair: g, then j).
#include <cstddef>
#include <cstdint>
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define MOLTEN_AVX2_KERNELS 1
#endif

#include <vector>

#include "models/sph_pairs.h"

namespace molten {

/// A 3-vector padded to 4 doubles (w = 0), 32-byte aligned.
struct alignas(32) PaddedVec3 {
  double c[4];
};

/// n padded vectors in storage (resized here; its alignment is taken inside it).
inline PaddedVec3* paddedVectors(std::vector<double>& storage, std::size_t n) {
  storage.resize(4 * n + 4);
  const auto address = reinterpret_cast<std::uintptr_t>(storage.data());
  return reinterpret_cast<PaddedVec3*>((address + 31) & ~std::uintptr_t(31));
}

#if defined(MOLTEN_AVX2_KERNELS)
/// A pair's gradW_ij as 4 doubles, w = 0 (the 128-bit load takes j along in the fourth lane).
__attribute__((target("avx2,fma"), always_inline)) inline __m256d pairVectorAvx2(const SphPair<3>& q) {
  static_assert(sizeof(SphPair<3>) == 16 && offsetof(SphPair<3>, g) == 0);
  return _mm256_cvtps_pd(_mm_blend_ps(_mm_loadu_ps(q.g.data()), _mm_setzero_ps(), 0b1000));
}

/// Four doubles as a GCC vector (the kernels' arithmetic on four pairs, written as for one).
using V4 = double __attribute__((vector_size(32)));
/// x_i - x_a, ..., x_i - x_d of four points, one vector an axis.
struct FourOffsets {
  V4 x, y, z;
};
__attribute__((target("avx2"), always_inline)) inline FourOffsets fourOffsets(const Vec<3>& xi, const Vec<3>& a,
                                                                              const Vec<3>& b, const Vec<3>& c,
                                                                              const Vec<3>& d) {
  return {V4{xi[0], xi[0], xi[0], xi[0]} - V4{a[0], b[0], c[0], d[0]},
          V4{xi[1], xi[1], xi[1], xi[1]} - V4{a[1], b[1], c[1], d[1]},
          V4{xi[2], xi[2], xi[2], xi[2]} - V4{a[2], b[2], c[2], d[2]}};
}

/// x + y + z of a padded vector (w = 0 is added too).
__attribute__((target("avx2,fma"), always_inline)) inline double horizontalSumAvx2(__m256d v) {
  const __m128d half = _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
  return _mm_cvtsd_f64(_mm_add_sd(half, _mm_unpackhi_pd(half, half)));
}
#endif

}  // namespace molten
