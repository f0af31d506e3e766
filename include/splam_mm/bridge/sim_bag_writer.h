// Records a simulator run as a rosbag with the topics and frames of the Simulator nodelet (and of
// the real robot), so that `roslaunch splam_mm replay.launch` replays it through the Slam nodelet:
//   /scan (sensor_msgs/LaserScan, laser), /rgb/image (rgb8), /depth/image (16UC1 mm),
//   /rgb/camera_info (all three in the optical frame, same stamp per frame), /odom
//   (nav_msgs/Odometry odom -> base_link), /tf (odom -> base_link, with every /odom),
//   /tf_static (base_link -> laser, base_link -> camera_link -> optical; latched), /ground_truth
//   (nav_msgs/Odometry world -> base_link, no tf).
// Stamps are start_time + simulation time (s), as the nodelet publishes with /use_sim_time.
#pragma once

#include <memory>
#include <string>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/sim/simulator.h"

namespace rosbag {
class Bag;
}

namespace splam_mm {
namespace bridge {

struct SimBagFrames {
  std::string odom = "odom", base = "base_link", laser = "laser", camera_link = "camera_link",
              camera = "camera_rgb_optical_frame", world = "world";
  double start_time = 1.0;  // s, stamp of simulation time 0 (ros::Time 0 is invalid)
};

class SimBagWriter {
 public:
  SimBagWriter();
  ~SimBagWriter();
  /** Creates the bag (overwrites) and writes /tf_static from the simulator's mounts. */
  core::Status open(const std::string& path, const core::sim::Simulator& sim,
                    const SimBagFrames& frames = SimBagFrames());
  /** /odom, /tf and /ground_truth at simulation time t. */
  void odometry(double t);
  void scan(double t, const core::sim::LaserScanData& scan);
  /** /rgb/image, /depth/image, /rgb/camera_info at t. */
  void frame(double t, const core::sim::RgbdImage& image);
  /** Closes the bag; an error during writing (disk full) is reported here. */
  core::Status close();

 private:
  std::unique_ptr<rosbag::Bag> bag_;
  const core::sim::Simulator* sim_ = nullptr;
  SimBagFrames frames_;
  std::string error_;
};

}  // namespace bridge
}  // namespace splam_mm
