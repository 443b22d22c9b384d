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

/// Deterministic reduction: fixed blocks of kBlock items (independent of the thread count), each
/// folded with combine in index order, then the partials folded in block order.
template <class T, class F, class C>
T parallelReduce(std::size_t n, T identity, F&& term, C&& combine) {
  constexpr std::size_t kBlock = 2048;
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<T> partial(blocks, identity);
  parallelFor(0, blocks, [&](std::size_t b) {
    T acc = identity;
    const std::size_t e = std::min(n, (b + 1) * kBlock);
    for (std::size_t i = b * kBlock; i < e; ++i) acc = combine(acc, term(i));
    partial[b] = acc;
  }, 1);
  T total = identity;
  for (const T& p : partial) total = combine(total, p);
  return total;
}

/// Deterministic sum of term(i) over [0, n).
template <class T, class F>
T parallelSum(std::size_t n, T zero, F&& term) {
  return parallelReduce(n, zero, term, [](const T& a, const T& b) { return a + b; });
}

/// Maximum of term(i) over [0, n) (exact at any thread count: max is order-independent).
template <class F>
double parallelMax(std::size_t n, double lowest, F&& term) {
  return parallelReduce(n, lowest, term, [](double a, double b) { return std::max(a, b); });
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
