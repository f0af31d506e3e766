// Helpers shared by the laser tests: the real ACES log (read once) and rigidly moved scans.
#pragma once

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "splam_mm/core/laser/carmen_log.h"

namespace splam_mm {
namespace core {
namespace test {

inline const std::vector<CarmenScan>& acesScans() {
  static std::vector<CarmenScan> scans;
  if (scans.empty()) {
    const Status st = readCarmenLog(std::string(SPLAM_DATA_DIR) + "/carmen/aces-corrected.log.gz", &scans);
    EXPECT_TRUE(st.ok()) << st.toString();
  }
  return scans;
}

/** The same points expressed in a frame whose pose in the original frame is `t`. */
inline LaserScan2D movedBy(const LaserScan2D& scan, const Pose2D& t) {
  LaserScan2D out = scan;
  const Pose2D inv = t.inverse();
  for (auto& p : out.points) p = inv.transformPoint(p.cast<double>()).cast<float>();
  return out;
}

}  // namespace test
}  // namespace core
}  // namespace splam_mm
