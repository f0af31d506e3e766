// Node mode of splam_mm/Simulator: loads the nodelet into this process (remappings and private
// parameters are passed through).
#include <string>

#include <nodelet/loader.h>
#include <ros/ros.h>

#include "../tools/cli_usage.h"

namespace {
const char kUsage[] =
    "usage: rosrun splam_mm simulator_node [NAME:=REMAPPED ...] [_PARAM:=VALUE ...] [__name:=NODE]\n"
    "  node mode of the splam_mm/Simulator nodelet (the built-in robot and office world): cmd_vel in;\n"
    "  odom, tf, scan, rgb/image, depth/image, rgb/camera_info, ground_truth, /clock out.\n"
    "  Topics, services and parameters: docs/ros_api.md of the splam_mm package. Needs a roscore.\n";
}  // namespace

int main(int argc, char** argv) {
  if (splam_mm::tools::helpRequested(argc, argv)) return splam_mm::tools::printHelp(kUsage);
  ros::init(argc, argv, "simulator");  // removes the remapping arguments from argv
  if (argc > 1) return splam_mm::tools::usageError("simulator_node", std::string("unknown argument ") + argv[1], kUsage);
  nodelet::Loader loader;
  nodelet::M_string remap(ros::names::getRemappings());
  nodelet::V_string nargv;
  if (!loader.load(ros::this_node::getName(), "splam_mm/Simulator", remap, nargv)) {
    ROS_ERROR("simulator: cannot load the splam_mm/Simulator nodelet");
    return 1;
  }
  ros::spin();
  return 0;
}
