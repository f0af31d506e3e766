<!-- The built-in simulator and the Slam nodelet in one manager (DESIGN.md §6). -->
<launch>
  <arg name="route" default="mapping"/>
  <arg name="clock_mode" default="scaled"/>
  <arg name="speed" default="2.0"/>
  <arg name="database_path" default="/tmp/splam_sim.db"/>
  <include file="$(find splam_mm)/launch/sim_only.launch">
    <arg name="route" value="$(arg route)"/>
    <arg name="clock_mode" value="$(arg clock_mode)"/>
    <arg name="speed" value="$(arg speed)"/>
  </include>
  <include file="$(find splam_mm)/launch/slam.launch">
    <arg name="manager" value="sim_manager"/>
    <arg name="standalone_manager" value="false"/>
    <arg name="database_path" value="$(arg database_path)"/>
    <arg name="delete_database_on_start" value="true"/>
    <arg name="subscribe_rgbd" value="true"/>
  </include>
</launch>
