<!-- All splam_mm nodelets of the SPLAM job in one (existing) manager: Slam, TopologicalPlanner,
     MetricPlanner, ObstacleDetection and Patrol. Shared by azimut3.launch (the robot) and
     sim_patrol.launch (the simulator), so what is tested in simulation is what runs on the robot.
     Topic args name the sensor topics; the rest of the interface is relative (DESIGN.md §4). -->
<launch>
  <arg name="manager" doc="the existing nodelet manager to load into"/>
  <arg name="database_path" default="$(env HOME)/.ros/splam_mm.db" doc="LTM database (SQLite)"/>
  <arg name="delete_database_on_start" default="false" doc="true: start with an empty memory"/>
  <arg name="subscribe_rgbd" default="true" doc="true: the Slam nodelet uses the RGB-D camera (loop closure); false: laser only"/>
  <arg name="obstacle_detection" default="true"
       doc="the depth camera's obstacles below the laser plane in the MetricPlanner's local costmap"/>
  <arg name="patrol" default="true" doc="true: load the Patrol nodelet"/>
  <arg name="map_frame" default="map" doc="the map frame (REP-105), published by the Slam nodelet (map -> odom)"/>
  <arg name="odom_frame" default="odom" doc="the odometry frame (odom -> base_frame from the robot base or simulator)"/>
  <arg name="base_frame" default="base_link" doc="the robot's base frame"/>
  <arg name="scan_topic" default="scan" doc="sensor_msgs/LaserScan input"/>
  <arg name="rgb_topic" default="rgb/image" doc="RGB image input (registered with the depth)"/>
  <arg name="depth_topic" default="depth/image" doc="registered depth image input"/>
  <arg name="camera_info_topic" default="rgb/camera_info" doc="camera_info of the RGB image"/>
  <arg name="camera_frame" default="camera_rgb_optical_frame"
       doc="the depth image's frame (its tf gives the MetricPlanner the camera's position, for clearing along the lines of sight)"/>
  <arg name="cmd_vel_topic" default="cmd_vel" doc="geometry_msgs/Twist output of the MetricPlanner"/>
  <arg name="slam_config" default="$(find splam_mm)/config/slam.yaml" doc="the Slam nodelet's parameters"/>
  <arg name="planning_config" default="$(find splam_mm)/config/planning.yaml" doc="the planners' and the Patrol's parameters"/>
  <arg name="waypoints" default="[]" doc="patrol waypoints (node ids or labels), e.g. &quot;[wp1, wp2]&quot;; not checked at start-up"/>
  <arg name="autostart_patrol" default="false" doc="true: patrol the waypoints arg from the start"/>
  <arg name="sim_ack" default="false" doc="true: the Slam nodelet publishes sim_ack for the simulator's lockstep clock"/>
  <arg name="obstacle_period" default="0.0" doc="ObstacleDetection ~obstacles/period: s between two depth images processed (0: every image)"/>

  <node pkg="nodelet" type="nodelet" name="slam" args="load splam_mm/Slam $(arg manager)" output="screen">
    <rosparam command="load" file="$(arg slam_config)"/>
    <param name="database_path" value="$(arg database_path)"/>
    <param name="delete_database_on_start" value="$(arg delete_database_on_start)"/>
    <param name="subscribe_rgbd" value="$(arg subscribe_rgbd)"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="sim_ack" value="$(arg sim_ack)"/>
    <remap from="scan" to="$(arg scan_topic)"/>
    <remap from="rgb/image" to="$(arg rgb_topic)"/>
    <remap from="depth/image" to="$(arg depth_topic)"/>
    <remap from="rgb/camera_info" to="$(arg camera_info_topic)"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="topological_planner"
        args="load splam_mm/TopologicalPlanner $(arg manager)" output="screen">
    <rosparam command="load" file="$(arg planning_config)"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="metric_planner"
        args="load splam_mm/MetricPlanner $(arg manager)" output="screen">
    <rosparam command="load" file="$(arg planning_config)"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="camera_frame" value="$(arg camera_frame)"/>
    <remap from="scan" to="$(arg scan_topic)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel_topic)"/>
  </node>

  <node if="$(arg obstacle_detection)" pkg="nodelet" type="nodelet" name="obstacle_detection"
        args="load splam_mm/ObstacleDetection $(arg manager)" output="screen">
    <rosparam command="load" file="$(arg planning_config)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="obstacles/period" value="$(arg obstacle_period)"/>
    <remap from="depth/image" to="$(arg depth_topic)"/>
    <remap from="rgb/camera_info" to="$(arg camera_info_topic)"/>
  </node>

  <node if="$(arg patrol)" pkg="nodelet" type="nodelet" name="patrol"
        args="load splam_mm/Patrol $(arg manager)" output="screen">
    <rosparam command="load" file="$(arg planning_config)"/>
    <rosparam param="waypoints" subst_value="true">$(arg waypoints)</rosparam>
    <param name="autostart" value="$(arg autostart_patrol)"/>
  </node>
</launch>
