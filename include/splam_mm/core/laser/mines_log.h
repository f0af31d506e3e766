// Reader of the raw URG-04LX + wheel-encoder log format of ../shared/data/urg04lx_mines (BreezySLAM's
// "Mines" logs): one line per scan, `timestamp_us ? left_ticks right_ticks` then more fields, the 682
// ranges (mm, 0 = no return) starting at field 24 (0-based). Odometry from the encoder ticks with the
// robot's kinematics (wheel radius 77 mm, half axle 165 mm, 2000 ticks per turn, laser 145 mm ahead).
#pragma once

#include <string>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/memory/node.h"

namespace splam_mm {
namespace core {

struct MinesKinematics {
  double wheel_radius = 0.077;   // m
  double half_axle = 0.165;      // m
  double ticks_per_turn = 2000;
  Pose2D laser_pose = Pose2D(0.145, 0.0, 0.0);  // in the base frame
  int first_range_field = 24;
  int beams = 682;
  double fov = 240.0 * M_PI / 180.0;  // rad, centred on the laser's x axis
  double max_range = 4.0;             // m (URG-04LX)
};

struct MinesRecord {
  double stamp = 0.0;      // s
  Pose2D odom;             // integrated wheel odometry (base frame, m, rad)
  LaserScan2D scan;        // base-frame points
  int line = 0;
};

/** Reads every line; a malformed line is kCorrupt with its line number. */
Status readMinesLog(const std::string& path, const MinesKinematics& kinematics,
                    std::vector<MinesRecord>* records);

}  // namespace core
}  // namespace splam_mm
