<?xml version="1.0"?>
<package format="2">
  <name>splam_mm</name>
  <version>0.1.0</version>
  <description>
    SPLAM-MM: long-term, online, multi-session graph-based simultaneous planning, localization and
    mapping with memory management (short-term, working and long-term memory in SQLite), after
    Labbé and Michaud, Autonomous Robots 2018.
  </description>
  <maintainer email="splam_mm@example.org">splam_mm developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>

  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>move_base_msgs</depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>tf2_sensor_msgs</depend>
  <depend>message_filters</depend>
  <depend>laser_geometry</depend>
  <depend>cv_bridge</depend>
  <depend>image_transport</depend>
  <depend>pcl_conversions</depend>
  <depend>rosbag</depend>
  <depend>eigen</depend>
  <depend>libopencv-dev</depend>
  <depend>libpcl-all-dev</depend>
  <depend>flann</depend>
  <depend>sqlite3</depend>
  <depend>octomap</depend>
  <depend>boost</depend>
  <depend>yaml-cpp</depend>
  <depend>zlib</depend>          <!-- CARMEN .log.gz reader -->
  <depend>lz4</depend>           <!-- FLANN's compressed indexes -->
  <depend>suitesparse</depend>   <!-- CHOLMOD: the exact optimizer's factorization -->
  <exec_depend>message_runtime</exec_depend>
  <!-- launch files and scripts/ -->
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>rviz</exec_depend>                <!-- sim_rviz.launch, replay.launch rviz:=true -->
  <exec_depend>python3-matplotlib</exec_depend>  <!-- scripts/report, scripts/sim_topview -->
  <exec_depend>python3-yaml</exec_depend>        <!-- scripts/sim_topview -->
  <!-- The real robot only (launch/azimut3.launch with drivers:=true): the Hokuyo and Xtion drivers.
       Not packaged on Debian 12; on Ubuntu/Noetic they come from packages.ros.org. -->
  <exec_depend>urg_node</exec_depend>
  <exec_depend>openni2_launch</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>rosgraph_msgs</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelets.xml"/>
  </export>
</package>
