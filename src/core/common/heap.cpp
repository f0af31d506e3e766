#include "splam_mm/core/common/heap.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace splam_mm {
namespace core {

HeapStats heapStats() {
  HeapStats s;
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 33))
  const struct mallinfo2 mi = mallinfo2();
  s.in_use = mi.uordblks + mi.hblkhd;
  s.held = mi.arena + mi.hblkhd;
#endif
  return s;
}

bool fixMallocThresholds(size_t mmap_threshold) {
#if defined(__GLIBC__)
  const int t = static_cast<int>(mmap_threshold);
  return mallopt(M_MMAP_THRESHOLD, t) == 1 && mallopt(M_TRIM_THRESHOLD, t) == 1;
#else
  (void)mmap_threshold;
  return false;
#endif
}

bool releaseFreeHeap() {
#if defined(__GLIBC__)
  malloc_trim(0);
  return true;
#else
  return false;
#endif
}

bool HeapTrimmer::maybeRelease() {
  if (!(period_ > 0.0)) return false;
  const Clock::time_point now = Clock::now();
  if (now - last_ < std::chrono::duration<double>(period_)) return false;
  last_ = now;
  return releaseFreeHeap();
}

}  // namespace core
}  // namespace splam_mm
