#include "model/threads.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include "core/error.h"
#include "core/tsan.h"

// Debian's libtbb is not built with ThreadSanitizer, so For() states the
// scheduler's happens-before edges itself (core/tsan.h): the caller's writes
// happen before every task, and every task's writes before For() returns.

namespace budvln::model {

struct Threads::Arena {
  explicit Arena(int n) : arena(n) {}
  mutable tbb::task_arena arena;
};

Threads::Threads(int num_threads) : num_threads_(num_threads) {
  BUDVLN_CHECK_GE(num_threads, 1);
  if (num_threads > 1) arena_ = std::make_unique<Arena>(num_threads);
}

Threads::~Threads() = default;

void Threads::For(int64_t n, const std::function<void(int64_t)>& fn) const {
  if (n <= 0) return;
  if (!arena_ || n == 1) {
    for (int64_t i = 0; i < n; ++i) fn(i);
    return;
  }
  char sync = 0;
  BUDVLN_TSAN_RELEASE(&sync);
  arena_->arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<int64_t>(0, n, 1),
        [&](const tbb::blocked_range<int64_t>& r) {
          BUDVLN_TSAN_ACQUIRE(&sync);
          for (int64_t i = r.begin(); i != r.end(); ++i) fn(i);
          BUDVLN_TSAN_RELEASE(&sync);
        },
        tbb::simple_partitioner());
  });
  BUDVLN_TSAN_ACQUIRE(&sync);
}

const Threads& SerialThreads() {
  static const Threads* serial = new Threads(1);
  return *serial;
}

}  // namespace budvln::model
