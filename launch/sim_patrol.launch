<!-- The built-in simulator and every splam_mm nodelet (launch/include/splam_mm_nodelets.launch,
     the same include as azimut3.launch) in one manager: map with scripts/teleop or a route, label
     waypoints (rosservice call /label_waypoint wp1), then patrol (set_waypoints with start: true). -->
<launch>
  <arg name="route" default=""
       doc="scripted route of the world file (e.g. corridor), cmd_vel being ignored while it runs; default empty (ros-args lists empty defaults as required): the robot obeys cmd_vel"/>
  <arg name="world" default="$(find splam_mm)/config/worlds/office.yaml" doc="simulator world file"/>
  <arg name="clock_mode" default="scaled"
       doc="simulator clock: real | scaled | lockstep (as fast as the SLAM keeps up, at most speed x real time: the Slam nodelet acknowledges on sim_ack)"/>
  <arg name="speed" default="1.0" doc="simulated seconds per wall second (clock_mode scaled; lockstep: the ceiling)"/>
  <arg name="seed" default="1" doc="simulator noise seed"/>
  <arg name="database_path" default="/tmp/splam_sim_patrol.db" doc="LTM database (SQLite)"/>
  <arg name="delete_database_on_start" default="true" doc="true: start with an empty memory; false: continue the database's map (a new session)"/>
  <arg name="resume_time" default="0.0" doc="simulated seconds already run: the simulator's clock, door schedules and people continue from there"/>
  <arg name="resume_session" default="0" doc="simulator sessions already begun (their people and exposure)"/>
  <arg name="start_pose" default="" doc="the robot's start pose [x, y, theta] (world frame, m, m, rad); default empty: the world's start_pose"/>
  <arg name="subscribe_rgbd" default="true" doc="true: the Slam nodelet uses the RGB-D camera (loop closure); false: laser only"/>
  <arg name="obstacle_detection" default="true"
       doc="the depth camera's obstacles below the laser plane in the MetricPlanner's local costmap"/>
  <arg name="camera_width" default="320" doc="simulated camera image width (pixels)"/>
  <arg name="camera_height" default="240" doc="simulated camera image height (pixels)"/>
  <arg name="camera_rate" default="15.0" doc="simulated RGB-D frames per simulated second (the Slam nodelet takes one per acquisition_period)"/>
  <arg name="waypoints" default="[]" doc="patrol waypoints (node ids or labels), e.g. &quot;[wp1, wp2]&quot;; not checked at start-up"/>
  <arg name="autostart_patrol" default="false" doc="true: patrol the waypoints arg from the start"/>
  <arg name="slam_config" default="$(find splam_mm)/config/slam.yaml" doc="the Slam nodelet's parameters"/>
  <arg name="obstacle_period" default="0.0" doc="ObstacleDetection ~obstacles/period: s between two depth images processed (0: every image)"/>
  <include file="$(find splam_mm)/launch/sim_only.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="route" value="$(arg route)"/>
    <arg name="clock_mode" value="$(arg clock_mode)"/>
    <arg name="speed" value="$(arg speed)"/>
    <arg name="seed" value="$(arg seed)"/>
  </include>
  <param name="simulator/camera/width" value="$(arg camera_width)"/>
  <param name="simulator/camera/height" value="$(arg camera_height)"/>
  <param name="simulator/camera/rate" value="$(arg camera_rate)"/>
  <param name="simulator/resume_time" value="$(arg resume_time)"/>
  <param name="simulator/resume_session" value="$(arg resume_session)"/>
  <rosparam if="$(eval start_pose != '')" param="simulator/start_pose" subst_value="true">$(arg start_pose)</rosparam>
  <!-- lockstep: a SLAM silent for 10 s wall (crashed, or shut down) does not freeze the clock -->
  <param if="$(eval clock_mode == 'lockstep')" name="simulator/lockstep_timeout" value="10.0"/>
  <include file="$(find splam_mm)/launch/include/splam_mm_nodelets.launch">
    <arg name="manager" value="sim_manager"/>
    <arg name="database_path" value="$(arg database_path)"/>
    <arg name="delete_database_on_start" value="$(arg delete_database_on_start)"/>
    <arg name="subscribe_rgbd" value="$(arg subscribe_rgbd)"/>
    <arg name="obstacle_detection" value="$(arg obstacle_detection)"/>
    <arg name="waypoints" value="$(arg waypoints)"/>
    <arg name="autostart_patrol" value="$(arg autostart_patrol)"/>
    <arg name="sim_ack" value="$(eval clock_mode == 'lockstep')"/>
    <arg name="slam_config" value="$(arg slam_config)"/>
    <arg name="obstacle_period" value="$(arg obstacle_period)"/>
  </include>
</launch>
