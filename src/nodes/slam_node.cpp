// Node mode: runs the splam_mm/Slam nodelet in its own process (remappings and private
// parameters are passed through).
#include <string>

#include <nodelet/loader.h>
#include <ros/ros.h>

#include "../tools/cli_usage.h"

namespace {
const char kUsage[] =
    "usage: rosrun splam_mm slam_node [NAME:=REMAPPED ...] [_PARAM:=VALUE ...] [__name:=NODE]\n"
    "  node mode of the splam_mm/Slam nodelet (graph SLAM with STM/WM/LTM memory management): scan and\n"
    "  odometry from tf in, optionally RGB-D; tf map->odom, grid_map, local_graph, info and services out.\n"
    "  Topics, services and parameters: docs/ros_api.md of the splam_mm package. Needs a roscore.\n";
}  // namespace

int main(int argc, char** argv) {
  if (splam_mm::tools::helpRequested(argc, argv)) return splam_mm::tools::printHelp(kUsage);
  ros::init(argc, argv, "splam_slam");  // removes the remapping arguments from argv
  if (argc > 1) return splam_mm::tools::usageError("slam_node", std::string("unknown argument ") + argv[1], kUsage);
  nodelet::Loader loader;
  nodelet::M_string remap(ros::names::getRemappings());
  nodelet::V_string args;
  if (!loader.load(ros::this_node::getName(), "splam_mm/Slam", remap, args)) {
    ROS_ERROR("splam_slam: could not load the splam_mm/Slam nodelet");
    return 1;
  }
  ros::spin();
  return 0;
}
