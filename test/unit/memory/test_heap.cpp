// common/heap.h: malloc's free memory given back to the kernel (issue 16, RSS in the long-term run).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "splam_mm/core/common/heap.h"
#include "splam_mm/core/engine.h"

namespace splam_mm {
namespace core {
namespace {

long rssKib() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

// glibc's allocator itself: under AddressSanitizer malloc is ASan's (scripts/test_sanitizers).
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SPLAM_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(SPLAM_ASAN)
#define SPLAM_GLIBC_MALLOC 0
#elif defined(__GLIBC__)
#define SPLAM_GLIBC_MALLOC 1
#else
#define SPLAM_GLIBC_MALLOC 0
#endif

#if SPLAM_GLIBC_MALLOC
// The pattern of the long-term run: a transient buffer of many blocks, a longer-lived allocation
// made after it (e.g. the kept result), then the transient freed. glibc only trims the top of the
// arena, so most of the 48 MiB stay resident until releaseFreeHeap().
TEST(Heap, ReleaseFreeHeapGivesBackMemoryFreedUnderALiveAllocation) {
  constexpr size_t kBlock = 32 * 1024, kBlocks = 1536;  // 48 MiB, blocks under the mmap threshold
  std::vector<char*> blocks;
  for (size_t i = 0; i < kBlocks; ++i) {
    blocks.push_back(static_cast<char*>(std::malloc(kBlock)));
    ASSERT_NE(blocks.back(), nullptr);
    std::memset(blocks.back(), 1, kBlock);  // resident
  }
  char* pin = static_cast<char*>(std::malloc(64));
  ASSERT_NE(pin, nullptr);
  pin[0] = 1;
  const long with_blocks = rssKib();
  for (char* b : blocks) std::free(b);
  const long after_free = rssKib();
  const HeapStats freed = heapStats();
  EXPECT_GT(freed.held, freed.in_use + 24u * 1024 * 1024);  // held by malloc, not in use
  EXPECT_GT(after_free, with_blocks - 24 * 1024);           // mostly still resident (glibc's behaviour)
  ASSERT_TRUE(releaseFreeHeap());
  const long released = rssKib();
  EXPECT_LT(released, after_free - 24 * 1024) << "RSS " << after_free << " KiB -> " << released << " KiB";
  std::free(pin);
}

// The cause in the long-term run: a large mmap'd buffer freed (here 16 MiB) makes glibc raise its
// mmap threshold, so the next large buffers come from the arena and stay resident once freed under
// a live allocation. With the thresholds fixed they are mmap'd and given back at free().
TEST(Heap, FixedThresholdsGiveBackLargeBuffersAtFree) {
  ASSERT_TRUE(fixMallocThresholds());
  constexpr size_t kBig = 16 << 20, kBlock = 2 << 20, kBlocks = 32;  // blocks over the 1 MiB threshold
  char* big = static_cast<char*>(std::malloc(kBig));
  ASSERT_NE(big, nullptr);
  std::memset(big, 1, kBig);
  std::free(big);
  std::vector<char*> blocks;
  for (size_t i = 0; i < kBlocks; ++i) {
    blocks.push_back(static_cast<char*>(std::malloc(kBlock)));
    ASSERT_NE(blocks.back(), nullptr);
    std::memset(blocks.back(), 1, kBlock);
  }
  char* pin = static_cast<char*>(std::malloc(64));
  ASSERT_NE(pin, nullptr);
  pin[0] = 1;
  const long with_blocks = rssKib();
  for (char* b : blocks) std::free(b);
  const long after_free = rssKib();  // no releaseFreeHeap
  EXPECT_LT(after_free, with_blocks - 48 * 1024) << "RSS " << with_blocks << " KiB -> " << after_free << " KiB";
  std::free(pin);
}
#endif

TEST(Heap, TrimmerWithPeriodZeroNeverReleases) {
  HeapTrimmer t(0.0);
  EXPECT_FALSE(t.maybeRelease());
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_FALSE(t.maybeRelease());
}

TEST(Heap, TrimmerReleasesOncePerPeriod) {
  HeapTrimmer t(0.05);
  EXPECT_FALSE(t.maybeRelease());  // the period starts at construction
  std::this_thread::sleep_for(std::chrono::milliseconds(80));
#if SPLAM_GLIBC_MALLOC
  EXPECT_TRUE(t.maybeRelease());
#else
  t.maybeRelease();  // the period passed: whatever malloc_trim does, not again within the period
#endif
  EXPECT_FALSE(t.maybeRelease());  // not again within the period
}

TEST(Heap, EngineConfigRejectsABadTrimPeriod) {
  EngineConfig c;
  EXPECT_TRUE(c.validate().ok());
  c.heap_trim_period = -1.0;
  EXPECT_FALSE(c.validate().ok());
  c.heap_trim_period = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(c.validate().ok());
  c.heap_trim_period = 0.0;
  EXPECT_TRUE(c.validate().ok());
}

}  // namespace
}  // namespace core
}  // namespace splam_mm
