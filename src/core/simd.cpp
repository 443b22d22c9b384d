#include "core/simd.h"

#include <atomic>
#include <cstdlib>
#include <string_view>

namespace molten::simd {
namespace {
// MOLTEN_SIMD=baseline in the environment keeps the baseline kernels (a check, or a CPU that
// reports AVX2 it should not use).
bool environmentAllows() {
  const char* value = std::getenv("MOLTEN_SIMD");
  return value == nullptr || std::string_view(value) != "baseline";
}
std::atomic<bool> allowed{environmentAllows()};

/// What the CPU reports, probed once (__builtin_cpu_supports takes only literal feature names).
struct CpuFeatures {
  bool avx2 = false;    ///< AVX2 and FMA
  bool avx512 = false;  ///< AVX-512F and VL
};
const CpuFeatures& cpu() {
#if (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__)
  static const CpuFeatures features{__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"),
                                    __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl")};
#else
  static const CpuFeatures features;
#endif
  return features;
}
}  // namespace

bool avx512() { return avx2() && cpu().avx512; }
bool avx2() { return allowed.load(std::memory_order_relaxed) && cpu().avx2; }
void allowAvx2(bool value) { allowed.store(value, std::memory_order_relaxed); }

}  // namespace molten::simd
