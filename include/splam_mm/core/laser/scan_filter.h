// Sanitizing a 2D scan before it reaches registration: non-finite points, beams beyond the
// sensor's physical range and more points than the configured budget never get to ICP or the point
// index (a beam of 1e20 m overflows the index's squared distances; 200,000 beams cost ICP seconds).
#pragma once

#include <cstddef>

#include "splam_mm/core/memory/node.h"

namespace splam_mm {
namespace core {

/** Longest laser range this system accepts (m). A scan that declares a longer (or no finite)
 *  range_max is clamped to it: 2D lasers of the URG/UTM/LMS class measure 4-80 m. */
constexpr float kMaxLaserRange = 100.f;

/** The range_max to use for a scan that declares `declared` (m): clamped to kMaxLaserRange, which
 *  also replaces a non-finite or non-positive value. */
float clampLaserRange(float declared);

struct ScanFilterCounts {
  size_t non_finite = 0;    // points with a NaN/Inf coordinate
  size_t out_of_range = 0;  // farther from the laser than the scan's (clamped) max_range
  size_t decimated = 0;     // dropped to stay within the point budget
};

/** Copies `in` to `out` without non-finite points and without points farther than
 *  clampLaserRange(in.max_range) from the laser (1 mm of tolerance), then keeps at most
 *  `max_points` of them, evenly spaced in beam order (max_points <= 0: no cap). `out->max_range` is
 *  the clamped range. `out` may not alias `in`. */
ScanFilterCounts filterScan(const LaserScan2D& in, int max_points, LaserScan2D* out);

}  // namespace core
}  // namespace splam_mm
