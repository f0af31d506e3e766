// The process's memory as the tools report it: resident set (/proc/self/status VmRSS) and glibc's
// heap (mallinfo2: bytes in use by live allocations vs. bytes the arenas hold, main arena + mmap'd
// chunks). Their difference is memory malloc keeps but the program no longer uses (fragmentation,
// free lists not given back to the kernel).
#pragma once

#include <malloc.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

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
  const struct mallinfo2 mi = mallinfo2();
  m.heap_in_use = mi.uordblks + mi.hblkhd;
  m.heap_held = mi.arena + mi.hblkhd;
  return m;
}

}  // namespace tools
}  // namespace splam_mm
