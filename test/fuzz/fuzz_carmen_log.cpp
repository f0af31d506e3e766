// libFuzzer target: the CARMEN log reader (readCarmenLog, plain or gzip bytes) and the conversion
// of every scan it accepts to points (toLaserScan). An error Status is a pass; a crash, a sanitizer
// report, a hang or an allocation beyond -rss_limit_mb is a finding. Built and run by scripts/fuzz.
#include <cmath>
#include <cstdint>
#include <vector>

#include "fuzz_util.h"
#include "splam_mm/core/laser/carmen_log.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace splam_mm::core;
  static const splam_mm_fuzz::TempInput input("carmen", ".log");
  if (!input.write(data, size)) return 0;
  std::vector<CarmenScan> scans;
  const Status st = readCarmenLog(input.path(), &scans);
  if (!st.ok() && st.message().empty()) std::abort();  // every error names its cause
  for (const CarmenScan& s : scans) {
    const LaserScan2D points = toLaserScan(s);
    for (const auto& p : points.points) {
      if (!std::isfinite(p.x()) || !std::isfinite(p.y())) std::abort();  // a point off the map
    }
  }
  return 0;
}
