// Threads: the CPU budget of one model call, given by the caller.
//
// The model never creates threads on its own: every forward, backward and
// optimizer call takes a `const Threads&` and runs its parallel loops inside
// that object's oneTBB arena (or inline, when it has one thread). Work is cut
// into pieces that depend only on the problem size, never on the thread count,
// and every reduction adds its pieces in index order, so results are bitwise
// identical for any number of threads (tests/model/policy_concurrent_test.cc).
//
// Thread safety: For() may be called from several threads at once and from
// inside another For() of the same object (nested loops share the arena).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>

namespace budvln::model {

class Threads {
 public:
  // num_threads >= 1; 1 runs every loop inline on the calling thread.
  explicit Threads(int num_threads = 1);
  ~Threads();
  Threads(const Threads&) = delete;
  Threads& operator=(const Threads&) = delete;

  int num_threads() const { return num_threads_; }

  // Calls fn(i) once for every i in [0, n), in any order and on any of the
  // arena's threads; returns when all calls have returned. fn must not
  // depend on which thread runs it.
  void For(int64_t n, const std::function<void(int64_t)>& fn) const;

 private:
  struct Arena;
  int num_threads_;
  std::unique_ptr<Arena> arena_;
};

// A process-wide single-thread instance, for callers with no budget of their own.
const Threads& SerialThreads();

}  // namespace budvln::model
