// The process's memory as the tools report it: resident set (/proc/self/status VmRSS) and glibc's
// heap (core::heapStats: bytes in use by live allocations vs. bytes all arenas hold, plus mmap'd
// chunks). Their difference is memory malloc keeps but the program no longer uses (fragmentation,
// free lists not given back to the kernel).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "splam_mm/core/common/heap.h"

namespace splam_mm {
namespace tools {

struct ProcessMemory {
  long rss_kb = 0;            // VmRSS
  size_t heap_in_use = 0;     // bytes: uordblks + hblkhd (live allocations, incl. mmap'd chunks)
  size_t heap_held = 0;       // bytes: arena + hblkhd (what malloc holds from the kernel)
};

inline ProcessMemory processMemory() {
  ProcessMemory m;
  if (FILE* f = std::fopen("/proc/self/status", "r")) {
    char line[256];
    while (std::fgets(line, sizeof(line), f)) {
      if (std::strncmp(line, "VmRSS:", 6) == 0) {
        m.rss_kb = std::atol(line + 6);
        break;
      }
    }
    std::fclose(f);
  }
  const core::HeapStats h = core::heapStats();
  m.heap_in_use = h.in_use;
  m.heap_held = h.held;
  return m;
}

}  // namespace tools
}  // namespace splam_mm
