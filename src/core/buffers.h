#pragma once
// Per-step buffers that are overwritten whole: grow them without keeping their old contents.
#include <cstddef>
#include <vector>

namespace molten {

/// Resizes v to n elements that the caller overwrites. Growing frees the old block before the new
/// one is allocated (std::vector::resize would copy the old contents into the new block, both held
/// at once: the run's peak memory for the largest buffers) and leaves an eighth of headroom, so a
/// list that grows a little each step is not reallocated every step.
template <class T>
void resizeForOverwrite(std::vector<T>& v, std::size_t n) {
  if (n > v.capacity()) {
    std::vector<T>().swap(v);
    v.reserve(n + n / 8);
  }
  v.resize(n);
}

}  // namespace molten
