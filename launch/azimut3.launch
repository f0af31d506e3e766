<!-- The real robot (AZIMUT-3 class): URG-04LX laser (urg_node) and OpenNI2 RGB-D camera
     (openni2_launch), both from the user's ROS distribution (not packaged on Debian: install them
     from source or your distribution), the robot's fixed tf, and every splam_mm nodelet in one
     manager through the same include as sim_patrol.launch. Wheel odometry (tf odom -> base_link)
     and cmd_vel come from the robot base driver, which is not started here.
     Args: laser_port, laser_frame; camera (openni2 namespace); sensor mounts (m, rad). -->
<launch>
  <arg name="manager" default="splam_manager"/>
  <arg name="database_path" default="$(env HOME)/.ros/splam_mm.db"/>
  <arg name="laser_port" default="/dev/ttyACM0"/>
  <arg name="laser_frame" default="laser"/>
  <arg name="camera" default="camera"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="cmd_vel_topic" default="cmd_vel"/>
  <arg name="waypoints" default="[]"/>
  <arg name="autostart_patrol" default="false"/>
  <!-- sensor mounts in base_link: x y z yaw pitch roll (the simulator's defaults) -->
  <arg name="laser_mount" default="0.15 0 0.4 0 0 0"/>
  <arg name="camera_mount" default="0.1 0 1.0 0 0 0"/>
  <!-- false: start the drivers yourself (this also lets roslaunch list the nodes of this file without them) -->
  <arg name="drivers" default="true"/>

  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>

  <node if="$(arg drivers)" pkg="urg_node" type="urg_node" name="urg_node" output="screen">
    <param name="serial_port" value="$(arg laser_port)"/>
    <param name="frame_id" value="$(arg laser_frame)"/>
    <param name="angle_min" value="-2.0944"/>
    <param name="angle_max" value="2.0944"/>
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
    <arg name="base_frame" value="$(arg base_frame)"/>
    <arg name="scan_topic" value="scan"/>
    <arg name="rgb_topic" value="$(arg camera)/rgb/image_rect_color"/>
    <arg name="depth_topic" value="$(arg camera)/depth_registered/image_raw"/>
    <arg name="camera_info_topic" value="$(arg camera)/rgb/camera_info"/>
    <arg name="camera_frame" value="$(arg camera)_rgb_optical_frame"/>
    <arg name="cmd_vel_topic" value="$(arg cmd_vel_topic)"/>
    <arg name="waypoints" value="$(arg waypoints)"/>
    <arg name="autostart_patrol" value="$(arg autostart_patrol)"/>
  </include>
</launch>
