// ScopedFlushDenormals: flush-to-zero and denormals-are-zero for the calling
// thread while in scope (Embree asks for both; denormal arithmetic is slow),
// restoring the caller's floating-point mode on exit so code outside the
// renderer is unaffected.
//
// Thread safety: affects only the calling thread's MXCSR register.
#pragma once

#include <pmmintrin.h>
#include <xmmintrin.h>

namespace budvln::env {

class ScopedFlushDenormals {
 public:
  ScopedFlushDenormals() : saved_(_mm_getcsr()) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  }
  ~ScopedFlushDenormals() { _mm_setcsr(saved_); }
  ScopedFlushDenormals(const ScopedFlushDenormals&) = delete;
  ScopedFlushDenormals& operator=(const ScopedFlushDenormals&) = delete;

 private:
  unsigned int saved_;
};

}  // namespace budvln::env
