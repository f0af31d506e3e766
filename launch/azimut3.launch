<!-- The real robot (AZIMUT-3 class): URG-04LX laser (urg_node) and OpenNI2 RGB-D camera
     (openni2_launch), both from the user's ROS distribution (not packaged on Debian: install them
     from source or your distribution), the robot's fixed tf, and every splam_mm nodelet in one
     manager through the same include as sim_patrol.launch. Wheel odometry (tf odom_frame ->
     base_frame) and the execution of cmd_vel come from the robot base driver, which is not started
     here. Every arg has a doc: roslaunch's ros-args option lists them. -->
<launch>
  <arg name="manager" default="splam_manager" doc="name of the nodelet manager started here"/>
  <arg name="database_path" default="$(env HOME)/.ros/splam_mm.db" doc="LTM database (SQLite), kept across runs (multi-session)"/>
  <arg name="drivers" default="true"
       doc="true: start urg_node and openni2_launch; false: start the drivers yourself (this also lets roslaunch list the nodes of this file without them)"/>
  <arg name="laser_port" default="/dev/ttyACM0" doc="urg_node's serial port"/>
  <arg name="laser_frame" default="laser" doc="the laser's tf frame (urg_node's frame_id)"/>
  <arg name="scan_topic" default="scan" doc="the laser's sensor_msgs/LaserScan topic (urg_node publishes it there)"/>
  <arg name="camera" default="camera"
       doc="openni2 camera namespace: topics CAMERA/rgb/image_rect_color, CAMERA/depth_registered/image_raw, CAMERA/rgb/camera_info; frames CAMERA_link, CAMERA_rgb_optical_frame"/>
  <arg name="map_frame" default="map" doc="the map frame, published by the Slam nodelet (map -> odom_frame)"/>
  <arg name="odom_frame" default="odom" doc="the wheel odometry frame (odom_frame -> base_frame from the base driver)"/>
  <arg name="base_frame" default="base_link" doc="the robot's base frame"/>
  <arg name="cmd_vel_topic" default="cmd_vel" doc="geometry_msgs/Twist the base driver executes (the MetricPlanner's output)"/>
  <arg name="waypoints" default="[]" doc="patrol waypoints (node ids or labels), e.g. &quot;[wp1, wp2]&quot;; not checked at start-up"/>
  <arg name="autostart_patrol" default="false" doc="true: patrol the waypoints arg from the start"/>
  <arg name="laser_mount" default="0.15 0 0.4 0 0 0"
       doc="laser_frame in base_frame: x y z (m) yaw pitch roll (rad); the simulator's default"/>
  <arg name="camera_mount" default="0.1 0 1.0 0 0.2 0"
       doc="CAMERA_link in base_frame: x y z (m) yaw pitch roll (rad), pitch > 0 looks down; the simulator's default (pitch 0.2)"/>

  <!-- A manager stalled for seconds (CPU starvation, a disk stall) must not unload its nodelets:
       the loaders' bonds break on a clean exit only, not on a missed heartbeat. -->
  <param name="/bond_disable_heartbeat_timeout" value="true"/>
  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>

  <node if="$(arg drivers)" pkg="urg_node" type="urg_node" name="urg_node" output="screen">
    <param name="serial_port" value="$(arg laser_port)"/>
    <param name="frame_id" value="$(arg laser_frame)"/>
    <param name="angle_min" value="-2.0944"/>
    <param name="angle_max" value="2.0944"/>
    <remap from="scan" to="$(arg scan_topic)"/>
  </node>

  <include if="$(arg drivers)" file="$(find openni2_launch)/launch/openni2.launch">
    <arg name="camera" value="$(arg camera)"/>
    <arg name="depth_registration" value="true"/>
  </include>

  <!-- tf2_ros's static_transform_publisher is packaged on ROS distributions (not on Debian here) -->
  <node pkg="tf2_ros" type="static_transform_publisher" name="laser_tf"
        args="$(arg laser_mount) $(arg base_frame) $(arg laser_frame)"/>
  <node pkg="tf2_ros" type="static_transform_publisher" name="camera_tf"
        args="$(arg camera_mount) $(arg base_frame) $(arg camera)_link"/>

  <include file="$(find splam_mm)/launch/include/splam_mm_nodelets.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="database_path" value="$(arg database_path)"/>
    <arg name="map_frame" value="$(arg map_frame)"/>
    <arg name="odom_frame" value="$(arg odom_frame)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
    <arg name="scan_topic" value="$(arg scan_topic)"/>
    <arg name="rgb_topic" value="$(arg camera)/rgb/image_rect_color"/>
    <arg name="depth_topic" value="$(arg camera)/depth_registered/image_raw"/>
    <arg name="camera_info_topic" value="$(arg camera)/rgb/camera_info"/>
    <arg name="camera_frame" value="$(arg camera)_rgb_optical_frame"/>
    <arg name="cmd_vel_topic" value="$(arg cmd_vel_topic)"/>
    <arg name="waypoints" value="$(arg waypoints)"/>
    <arg name="autostart_patrol" value="$(arg autostart_patrol)"/>
  </include>
</launch>
