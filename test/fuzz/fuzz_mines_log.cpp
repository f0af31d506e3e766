// libFuzzer target: the Mines URG-04LX log reader (readMinesLog, default kinematics). An error
// Status is a pass; a crash, a sanitizer report, a hang or an allocation beyond -rss_limit_mb is a
// finding, and so is a non-finite scan point (the header promises valid readings only). Built and
// run by scripts/fuzz.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "fuzz_util.h"
#include "splam_mm/core/laser/mines_log.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace splam_mm::core;
  static const splam_mm_fuzz::TempInput input("mines", ".dat");
  if (!input.write(data, size)) return 0;
  std::vector<MinesRecord> records;
  const Status st = readMinesLog(input.path(), MinesKinematics(), &records);
  if (!st.ok() && st.message().empty()) std::abort();  // every error names its cause
  for (const MinesRecord& r : records) {
    for (const auto& p : r.scan.points) {
      if (!std::isfinite(p.x()) || !std::isfinite(p.y())) std::abort();
    }
  }
  return 0;
}
