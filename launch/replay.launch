<!-- Replays a bag through ROS (rosbag play clock, use_sim_time) into the Slam nodelet, for rviz
     inspection: roslaunch splam_mm replay.launch bag:=/path/to.bag [rviz:=true].
     The bag needs tf odom->base_link; without odometry use the offline splam_replay tool, which
     computes ICP odometry. -->
<launch>
  <arg name="bag"/>
  <arg name="rate" default="1.0"/>
  <arg name="rviz" default="false"/>
  <arg name="database_path" default="/tmp/splam_replay.db"/>
  <param name="/use_sim_time" value="true"/>
  <include file="$(find splam_mm)/launch/slam.launch">
    <arg name="database_path" value="$(arg database_path)"/>
    <arg name="delete_database_on_start" value="true"/>
  </include>
  <node pkg="rosbag" type="play" name="player" args="--clock -r $(arg rate) $(arg bag)" required="true"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find splam_mm)/config/splam.rviz"/>
</launch>
