// Happens-before annotations for ThreadSanitizer around oneTBB loops.
// Debian's libtbb is not built with TSan, so TSan cannot see that a
// parallel_for's tasks start after the caller's writes and finish before it
// returns. Code that runs a tbb::parallel_for directly states those edges:
//
//   BUDVLN_TSAN_RELEASE(&sync);            // before the loop
//   parallel_for(..., [&] { BUDVLN_TSAN_ACQUIRE(&sync); ...; BUDVLN_TSAN_RELEASE(&sync); });
//   BUDVLN_TSAN_ACQUIRE(&sync);            // after it
//
// Without TSan the macros compile to nothing.
#pragma once

#if defined(__SANITIZE_THREAD__)
#include <sanitizer/tsan_interface.h>
#define BUDVLN_TSAN_RELEASE(addr) __tsan_release(addr)
#define BUDVLN_TSAN_ACQUIRE(addr) __tsan_acquire(addr)
#else
#define BUDVLN_TSAN_RELEASE(addr) (void)(addr)
#define BUDVLN_TSAN_ACQUIRE(addr) (void)(addr)
#endif
