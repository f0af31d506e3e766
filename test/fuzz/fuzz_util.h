// Shared by the libFuzzer targets of test/fuzz (built by scripts/fuzz, not by catkin): the bytes of
// one input written to a per-process temporary file, for the readers that take a path.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace splam_mm_fuzz {

/** A file in $TMPDIR (default /tmp) named after the target and the process id; rewritten for every
 *  input and removed at exit. `suffix` is kept (a reader may look at the extension). */
class TempInput {
 public:
  TempInput(const std::string& name, const std::string& suffix) {
    const char* dir = std::getenv("TMPDIR");
    path_ = std::string(dir && *dir ? dir : "/tmp") + "/splam_fuzz_" + name + "_" +
            std::to_string(static_cast<long>(getpid())) + suffix;
  }
  ~TempInput() { std::remove(path_.c_str()); }

  /** Writes the input; false (input skipped) if the file cannot be written. */
  bool write(const uint8_t* data, size_t size) const {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (!f) return false;
    const bool ok = std::fwrite(data, 1, size, f) == size;
    return std::fclose(f) == 0 && ok;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace splam_mm_fuzz
