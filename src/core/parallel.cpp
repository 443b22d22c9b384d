#include "core/parallel.h"

#include <algorithm>
#include <thread>

#ifdef MOLTEN_WITH_TBB
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#endif

namespace molten {

void parallelForRange(std::size_t begin, std::size_t end, std::size_t grain,
                      const std::function<void(std::size_t, std::size_t)>& body) {
  if (end <= begin) return;
#ifdef MOLTEN_WITH_TBB
  if (end - begin > grain) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(begin, end, std::max<std::size_t>(grain, 1)),
                      [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
    return;
  }
#endif
  (void)grain;
  body(begin, end);
}

struct ThreadLimit::Impl {
#ifdef MOLTEN_WITH_TBB
  std::unique_ptr<tbb::global_control> control;
#endif
};

ThreadLimit::ThreadLimit(int threads) : impl_(std::make_unique<Impl>()) {
#ifdef MOLTEN_WITH_TBB
  if (threads > 0)
    impl_->control = std::make_unique<tbb::global_control>(
        tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
#else
  (void)threads;
#endif
}
ThreadLimit::~ThreadLimit() = default;

int availableThreads() {
#ifdef MOLTEN_WITH_TBB
  return static_cast<int>(
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
#else
  return 1;
#endif
}

}  // namespace molten
