<!-- The splam_mm/Slam nodelet in its own manager (or in an existing one: manager:=NAME
     standalone_manager:=false). Topics are relative and remappable: scan in; tf map->odom,
     map (grid_map: deprecated alias), local_graph, info out; services get_map, new_session, label_current_node,
     set_paused, save_database. -->
<launch>
  <arg name="manager" default="slam_manager"/>
  <arg name="standalone_manager" default="true"/>
  <arg name="database_path" default="$(env HOME)/.ros/splam_mm.db"/>
  <arg name="delete_database_on_start" default="false"/>
  <arg name="scan" default="scan"/>
  <arg name="subscribe_rgbd" default="false"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="config" default="$(find splam_mm)/config/slam.yaml"/>
  <!-- A manager stalled for seconds (CPU starvation, a disk stall) must not unload its nodelets:
       the loaders' bonds break on a clean exit only, not on a missed heartbeat. -->
  <param name="/bond_disable_heartbeat_timeout" value="true"/>
  <node if="$(arg standalone_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)"
        args="manager" output="screen"/>
  <node pkg="nodelet" type="nodelet" name="slam" args="load splam_mm/Slam $(arg manager)" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param name="database_path" value="$(arg database_path)"/>
    <param name="delete_database_on_start" value="$(arg delete_database_on_start)"/>
    <param name="subscribe_rgbd" value="$(arg subscribe_rgbd)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <remap from="scan" to="$(arg scan)"/>
  </node>
</launch>
