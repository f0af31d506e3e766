// Command-line conventions of every program in src/tools and src/nodes (scripts/check_programs
// runs each with --help): -h or --help anywhere prints the usage on stdout and exits 0 before
// anything else runs (no file read or written); a bad or unknown option prints the reason and the
// usage on stderr and exits 2.
#pragma once

#include <cstdio>
#include <cstring>
#include <string>

namespace splam_mm::tools {

/** True when one of the arguments is -h or --help. */
inline bool helpRequested(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) return true;
  }
  return false;
}

/** Prints the usage on stdout; returns the exit status of --help (0). */
inline int printHelp(const char* usage) {
  std::fputs(usage, stdout);
  return 0;
}

/** Prints "PROGRAM: WHY" and the usage on stderr; returns the exit status of bad usage (2). */
inline int usageError(const char* program, const std::string& why, const char* usage) {
  std::fprintf(stderr, "%s: %s\n", program, why.c_str());
  std::fputs(usage, stderr);
  return 2;
}

}  // namespace splam_mm::tools
