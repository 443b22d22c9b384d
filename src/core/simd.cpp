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

bool cpuHasAvx2() {
#if (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__)
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has;
#else
  return false;
#endif
}

bool cpuHasAvx512() {
#if (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__)
  static const bool has = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
  return has;
#else
  return false;
#endif
}
}  // namespace

bool avx512() { return avx2() && cpuHasAvx512(); }
bool avx2() { return allowed.load(std::memory_order_relaxed) && cpuHasAvx2(); }
void allowAvx2(bool value) { allowed.store(value, std::memory_order_relaxed); }

}  // namespace molten::simd
