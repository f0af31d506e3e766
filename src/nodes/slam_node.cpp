// Node mode: runs the splam_mm/Slam nodelet in its own process (remappings and private
// parameters are passed through).
#include <nodelet/loader.h>
#include <ros/ros.h>

int main(int argc, char** argv) {
  ros::init(argc, argv, "splam_slam");
  nodelet::Loader loader;
  nodelet::M_string remap(ros::names::getRemappings());
  nodelet::V_string args(argv + 1, argv + argc);
  if (!loader.load(ros::this_node::getName(), "splam_mm/Slam", remap, args)) {
    ROS_ERROR("splam_slam: could not load the splam_mm/Slam nodelet");
    return 1;
  }
  ros::spin();
  return 0;
}
