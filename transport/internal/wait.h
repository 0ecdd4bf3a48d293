// WaitUntil: std::condition_variable::wait_until with a predicate, minus the
// system call. glibc still makes a futex call for a deadline that has
// already passed, and the actors poll (deadline = now) several readers per
// tick: on a paravirtualised VM those calls were most of the actors'
// transport time (docs/history/benchmarks.md, end to end). Here a predicate
// already true, or a passed deadline, returns without touching the futex.
//
// Thread safety: as wait_until; `lock` must hold the mutex the predicate's
// state is guarded by.
#pragma once

#include <condition_variable>
#include <mutex>

#include "transport/link.h"

namespace budvln::transport::internal {

template <typename Ready>
bool WaitUntil(std::condition_variable& cv, std::unique_lock<std::mutex>& lock, Deadline deadline,
               Ready ready) {
  if (ready()) return true;
  if (Clock::now() >= deadline) return false;
  return cv.wait_until(lock, deadline, ready);
}

}  // namespace budvln::transport::internal
