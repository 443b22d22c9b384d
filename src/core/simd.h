#pragma once
// Which vector instruction set the hot solver kernels use. The build targets baseline x86-64
// (SSE2); kernels compiled for AVX2 + FMA with a target attribute run only where the CPU has them.
namespace molten::simd {

/// True when the AVX2 + FMA kernels run: the CPU supports both, the environment does not set
/// MOLTEN_SIMD=baseline, and allowAvx2(false) was not called.
bool avx2();
/// True when avx2() is and the CPU also has AVX-512F + VL (the neighbour lists' distance tests).
bool avx512();
/// Tests compare the AVX2 and the baseline kernels on one machine by switching this off and on.
void allowAvx2(bool allowed);

}  // namespace molten::simd
