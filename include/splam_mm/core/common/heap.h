// The process heap (glibc malloc): what it holds versus what is in use, and giving its free memory
// back to the kernel (issue 16, the long-term experiment's RSS). glibc returns freed memory to the
// kernel only from the top of each arena; transient buffers (the global map's snapshot and
// optimization, retrieved nodes, vocabulary rebuilds, on several threads and so several arenas)
// freed under a longer-lived allocation stay resident, so RSS follows the largest transient peak
// seen rather than the live heap. malloc_trim(0) releases the whole free pages of every arena.
#pragma once

#include <chrono>
#include <cstddef>

namespace splam_mm {
namespace core {

struct HeapStats {
  size_t in_use = 0;  // bytes in live allocations (mallinfo2 uordblks + hblkhd)
  size_t held = 0;    // bytes malloc holds from the kernel (arena + hblkhd), in use or free
};

/** malloc's figures over all arenas (zeros where not glibc). Walks the free lists: not for every
 *  allocation, fine once per iteration. */
HeapStats heapStats();

/** Gives the free pages of every malloc arena back to the kernel (glibc malloc_trim(0)); false
 *  where unsupported. Costs a walk over the free chunks (about 1 ms per 100 MB held, measured by
 *  splam_sim_eval --memory-every) and later page faults when the memory is used again. */
bool releaseFreeHeap();

/** releaseFreeHeap() at most once every `period` (s, steady clock); period 0 never releases. */
class HeapTrimmer {
 public:
  explicit HeapTrimmer(double period = 0.0) : period_(period) {}
  /** Releases when at least `period` has passed since the last release (or since construction):
   *  true when it did. */
  bool maybeRelease();
  double period() const { return period_; }

 private:
  using Clock = std::chrono::steady_clock;
  double period_;
  Clock::time_point last_ = Clock::now();
};

}  // namespace core
}  // namespace splam_mm
