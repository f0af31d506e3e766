// The process heap (glibc malloc): what it holds versus what is in use, and giving its free memory
// back to the kernel (issue 16, the long-term experiment's RSS grew with the global map).
// Cause, measured (splam_bench_planning --heap): glibc's mmap threshold is dynamic; once a large
// mmap'd buffer is freed (one of the snapshot's or the optimization's) it rises up to 32 MiB and the
// trim threshold to twice that, so later large buffers come from the arenas instead, and an arena
// is only shrunk from its top: the freed snapshot / optimization buffers, which grow with the global
// map, stay resident in each thread's arena (10,002 nodes: RSS 77 MiB for 1.7 MiB in use; with the
// thresholds fixed at 1 MiB, 15 MiB; at 128 KiB the same, at 4 MiB 21 MiB). fixMallocThresholds()
// keeps them fixed; releaseFreeHeap() gives back the free pages inside the arenas (fragmentation).
#pragma once

#include <chrono>
#include <cstddef>

namespace splam_mm {
namespace core {

struct HeapStats {
  size_t in_use = 0;  // bytes in live allocations (mallinfo2 uordblks + hblkhd)
  size_t held = 0;    // bytes malloc holds from the kernel (arena + hblkhd), in use or free
};

/** Fixes malloc's mmap threshold (buffers of at least `mmap_threshold` bytes are mmap'd and given
 *  back when freed) and trim threshold (to the same value), which also stops glibc from raising
 *  them; process-wide. False where not glibc. Larger buffers then cost an mmap and fresh pages each
 *  time (1 MiB: a 640x480 colour image stays in the heap, its float depth image is mmap'd). */
bool fixMallocThresholds(size_t mmap_threshold = 1 << 20);

/** malloc's figures over all arenas (zeros where not glibc). Walks the free lists: not for every
 *  allocation, fine once per iteration. */
HeapStats heapStats();

/** Gives the free pages of every malloc arena back to the kernel (glibc malloc_trim(0)); false
 *  where unsupported. Costs a walk over the free chunks and later page faults when the memory is
 *  used again (Engine::process reports it as time_ms["heap_trim"]). */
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
