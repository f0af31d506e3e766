// CARMEN log reader: FLASER and ROBOTLASER1 lines of a CARMEN text log (plain or .gz), the format of
// the Radish / Freiburg laser datasets (../shared/data/carmen). Reused by the offline replay tool.
//
//   FLASER n r1..rn x y theta odom_x odom_y odom_theta timestamp hostname logger_timestamp
//   ROBOTLASER1 type start_angle fov resolution max_range accuracy remission_mode n r1..rn
//               m v1..vm laser_x laser_y laser_theta robot_x robot_y robot_theta tv rv fwd side
//               turn timestamp hostname logger_timestamp
// FLASER covers 180 deg starting at -90 deg (n = 180/360: step 180/n; n = 181/361: step 180/(n-1)).
// `pose` is the laser pose of the line (in the corrected logs, the corrected trajectory), `odom` the
// robot's odometry pose. Other message types are skipped.
#pragma once

#include <string>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/geometry/pose2d.h"
#include "splam_mm/core/memory/node.h"

namespace splam_mm {
namespace core {

struct CarmenScan {
  std::vector<float> ranges;   // m, as logged (max-range readings included)
  double angle_min = 0.0;      // rad, angle of ranges[0] in the laser frame
  double angle_increment = 0.0;  // rad
  double max_range = 0.0;      // m, readings >= this are "no return" (0: unknown)
  Pose2D pose;                 // laser pose (x y theta of the line)
  Pose2D odom;                 // robot odometry pose
  double stamp = 0.0;          // s (the line's timestamp)
  int line = 0;                // 1-based line number in the file
  /** Poses (x y theta) of the ODOM lines logged after the previous laser line and before this one,
   *  in file order: the odometry stream between two scans (CARMEN logs odometry at ~10 Hz). */
  std::vector<Pose2D> odom_before;
};

struct CarmenReadOptions {
  /** Stop after this many scans (0: all). */
  size_t max_scans = 0;
};

/** Reads every FLASER / ROBOTLASER1 line, with the ODOM lines before each (CarmenScan::odom_before;
 *  ODOM lines after the last laser line are dropped). A malformed laser or ODOM line is a kCorrupt
 *  error naming the line number; a missing file is kNotFound. .gz files are decompressed on the fly. */
Status readCarmenLog(const std::string& path, std::vector<CarmenScan>* scans,
                     const CarmenReadOptions& options = CarmenReadOptions());

/** Parses one FLASER / ROBOTLASER1 line (without newline). Returns kNotFound for other message types. */
Status parseCarmenLine(const std::string& line, int line_number, CarmenScan* scan);

/** Parses one ODOM line (`ODOM x y theta tv rv accel timestamp host logger_timestamp`) into its pose.
 *  Returns kNotFound for other message types, kCorrupt for a malformed or non-finite pose. */
Status parseCarmenOdom(const std::string& line, int line_number, Pose2D* pose);

/** Writes scans as a CARMEN log that readCarmenLog reads back to the same ranges, angles, poses and
 *  stamps (numbers printed to round-trip exactly): FLASER lines where the scan has FLASER's geometry
 *  (180 deg from -90 deg, no declared max range), ROBOTLASER1 lines otherwise; no ODOM lines
 *  (`odom_before` is not written). kIoError when the file cannot be written. */
Status writeCarmenLog(const std::string& path, const std::vector<CarmenScan>& scans);

/** Points of the valid readings (finite, > min_range, < max_usable_range) in the laser frame; the
 *  laser pose in the base frame is identity (CARMEN's x y theta are the laser's pose). */
LaserScan2D toLaserScan(const CarmenScan& scan, double max_usable_range = 40.0,
                        double min_range = 0.02);

}  // namespace core
}  // namespace splam_mm
