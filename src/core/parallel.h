#pragma once
// The one parallel seam: every loop over particles, cells or pixels goes through parallelFor.
// Work is split into fixed blocks that do not depend on the thread count, so reductions that sum
// per-block partials in block order are deterministic at any number of threads.
#include <algorithm>
#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

namespace molten {

/// Calls body(begin, end) on disjoint sub-ranges of [begin, end), possibly concurrently.
void parallelForRange(std::size_t begin, std::size_t end, std::size_t grain,
                      const std::function<void(std::size_t, std::size_t)>& body);

/// Calls body(i) for every i in [begin, end), possibly concurrently.
template <class F>
void parallelFor(std::size_t begin, std::size_t end, F&& body, std::size_t grain = 256) {
  parallelForRange(begin, end, grain, [&body](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) body(i);
  });
}

/// Deterministic sum: fixed blocks of kBlock items, partials added in block order.
template <class T, class F>
T parallelSum(std::size_t n, T zero, F&& term) {
  constexpr std::size_t kBlock = 1024;
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<T> partial(blocks, zero);
  parallelFor(0, blocks, [&](std::size_t b) {
    T s = zero;
    const std::size_t e = std::min(n, (b + 1) * kBlock);
    for (std::size_t i = b * kBlock; i < e; ++i) s += term(i);
    partial[b] = s;
  }, 1);
  T total = zero;
  for (const T& p : partial) total += p;
  return total;
}

/// Deterministic maximum of term(i) over [0, n) (max is order-independent; blocks as parallelSum).
template <class F>
double parallelMax(std::size_t n, double lowest, F&& term) {
  constexpr std::size_t kBlock = 4096;
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<double> partial(blocks, lowest);
  parallelFor(0, blocks, [&](std::size_t b) {
    double m = lowest;
    const std::size_t e = std::min(n, (b + 1) * kBlock);
    for (std::size_t i = b * kBlock; i < e; ++i) m = std::max(m, term(i));
    partial[b] = m;
  }, 1);
  double top = lowest;
  for (double p : partial) top = std::max(top, p);
  return top;
}

/// Limits the worker threads while alive (0 = all hardware threads). One per run, not global state
/// of the numerics: it only caps the scheduler.
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Number of threads the scheduler will use now.
int availableThreads();

}  // namespace molten
