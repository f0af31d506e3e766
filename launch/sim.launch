<!-- The built-in simulator and the SPLAM job in one manager (DESIGN.md §6). With planners:=true
     (the default) the TopologicalPlanner, MetricPlanner and ObstacleDetection run too, through the
     same include as sim_patrol.launch (minus the Patrol): the simulated robot is driven by cmd_vel,
     so rviz's "2D Nav Goal" (move_base_simple/goal) or a move_base action client drives it, and
     set_goal sends it to a node. planners:=false runs the Slam nodelet alone (slam.launch).
     Every arg has a doc: roslaunch's ros-args option lists them. -->
<launch>
  <arg name="route" default=""
       doc="scripted route of the world file (e.g. mapping, corridor), cmd_vel being ignored while it runs; default empty (ros-args lists empty defaults as required): the robot obeys cmd_vel"/>
  <arg name="clock_mode" default="scaled" doc="simulator clock: real | scaled | lockstep (as fast as the SLAM keeps up, at most speed x real time)"/>
  <arg name="speed" default="2.0" doc="simulated seconds per wall second (clock_mode scaled; lockstep: the ceiling)"/>
  <arg name="seed" default="1" doc="simulator noise seed"/>
  <arg name="database_path" default="/tmp/splam_sim.db" doc="LTM database (SQLite), deleted on start"/>
  <arg name="subscribe_rgbd" default="true" doc="true: the Slam nodelet uses the RGB-D camera (loop closure); false: laser only"/>
  <arg name="planners" default="true"
       doc="true: also TopologicalPlanner, MetricPlanner, ObstacleDetection (2D Nav Goal works); false: the Slam nodelet only"/>
  <arg name="obstacle_detection" default="true" doc="with planners: the depth camera's obstacles in the MetricPlanner's local costmap"/>
  <include file="$(find splam_mm)/launch/sim_only.launch">
    <arg name="route" value="$(arg route)"/>
    <arg name="clock_mode" value="$(arg clock_mode)"/>
    <arg name="speed" value="$(arg speed)"/>
    <arg name="seed" value="$(arg seed)"/>
  </include>
  <!-- lockstep: the Slam nodelet acknowledges each frame (sim_ack); a SLAM silent for 10 s wall does not freeze the clock -->
  <param unless="$(arg planners)" name="slam/sim_ack" value="$(eval clock_mode == 'lockstep')"/>
  <param if="$(eval clock_mode == 'lockstep')" name="simulator/lockstep_timeout" value="10.0"/>
  <include if="$(arg planners)" file="$(find splam_mm)/launch/include/splam_mm_nodelets.launch">
    <arg name="manager" value="sim_manager"/>
    <arg name="database_path" value="$(arg database_path)"/>
    <arg name="delete_database_on_start" value="true"/>
    <arg name="subscribe_rgbd" value="$(arg subscribe_rgbd)"/>
    <arg name="obstacle_detection" value="$(arg obstacle_detection)"/>
    <arg name="patrol" value="false"/>
    <arg name="sim_ack" value="$(eval clock_mode == 'lockstep')"/>
  </include>
  <include unless="$(arg planners)" file="$(find splam_mm)/launch/slam.launch">
    <arg name="manager" value="sim_manager"/>
    <arg name="standalone_manager" value="false"/>
    <arg name="database_path" value="$(arg database_path)"/>
    <arg name="delete_database_on_start" value="true"/>
    <arg name="subscribe_rgbd" value="$(arg subscribe_rgbd)"/>
  </include>
</launch>
