<!-- Replays a bag through ROS (rosbag play clock, use_sim_time) into the Slam nodelet, for rviz
     inspection: roslaunch splam_mm replay.launch bag:=/path/to.bag [rviz:=true].
     A bag without odometry (icp_odometry:=true, the default) gets it from the IcpOdometry nodelet;
     base_frame:=laser (the default) when the bag has no tf: the laser is then the robot's frame.
     A bag with odometry tf and RGB-D (recorded by splam_sim_record with its bag option, or a robot's): rgbd:=true, which
     also sets icp_odometry:=false and base_frame:=base_link unless given. -->
<launch>
  <arg name="bag"/>
  <arg name="rate" default="1.0"/>
  <arg name="rviz" default="false"/>
  <arg name="database_path" default="/tmp/splam_replay.db"/>
  <arg name="rgbd" default="false"/>
  <arg name="icp_odometry" default="$(eval not arg('rgbd'))"/>
  <arg name="base_frame" default="$(eval 'base_link' if arg('rgbd') else 'laser')"/>
  <param name="/use_sim_time" value="true"/>
  <include file="$(find splam_mm)/launch/slam.launch">
    <arg name="database_path" value="$(arg database_path)"/>
    <arg name="delete_database_on_start" value="true"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
    <arg name="subscribe_rgbd" value="$(arg rgbd)"/>
  </include>
  <node if="$(arg icp_odometry)" pkg="nodelet" type="nodelet" name="icp_odometry"
        args="load splam_mm/IcpOdometry slam_manager" output="screen">
    <param name="base_frame" value="$(arg base_frame)"/>
  </node>
  <node pkg="rosbag" type="play" name="player" args="--clock -r $(arg rate) $(arg bag)" required="true"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find splam_mm)/config/splam.rviz"/>
</launch>
