// Scoped flush-to-zero / denormals-are-zero for Embree work on the current thread (Embree's
// recommendation for ray-tracing throughput); restores the previous MXCSR so other modules'
// kernels running later on the same TBB worker are unaffected.
#pragma once

#include <pmmintrin.h>
#include <xmmintrin.h>

namespace ao {

class DenormalsFlushed {
 public:
  DenormalsFlushed() : saved_(_mm_getcsr()) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  }
  ~DenormalsFlushed() { _mm_setcsr(saved_); }
  DenormalsFlushed(const DenormalsFlushed&) = delete;
  DenormalsFlushed& operator=(const DenormalsFlushed&) = delete;

 private:
  unsigned saved_;
};

}  // namespace ao
