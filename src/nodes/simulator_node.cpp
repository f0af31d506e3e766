// Node mode of splam_mm/Simulator: loads the nodelet into this process (remappings and private
// parameters are passed through).
#include <ros/ros.h>

#include <nodelet/loader.h>

int main(int argc, char** argv) {
  ros::init(argc, argv, "simulator");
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
