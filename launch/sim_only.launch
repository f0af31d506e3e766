<!-- The built-in simulator alone, in a nodelet manager (no SLAM). Other nodelets can join the
     manager "sim_manager". Args: world, clock_mode (real | scaled | lockstep), speed, route, seed. -->
<launch>
  <arg name="world" default="$(find splam_mm)/config/worlds/office.yaml"/>
  <arg name="clock_mode" default="real"/>
  <arg name="speed" default="1.0"/>
  <arg name="route" default=""/>
  <arg name="seed" default="1"/>
  <arg name="use_sim_time" default="true"/>
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <!-- A manager stalled for seconds (CPU starvation, a disk stall) must not unload its nodelets:
       the loaders' bonds break on a clean exit only, not on a missed heartbeat. -->
  <param name="/bond_disable_heartbeat_timeout" value="true"/>
  <node pkg="nodelet" type="nodelet" name="sim_manager" args="manager" output="screen"/>
  <node pkg="nodelet" type="nodelet" name="simulator" args="load splam_mm/Simulator sim_manager"
        output="screen">
    <param name="world" value="$(arg world)"/>
    <param name="clock_mode" value="$(arg clock_mode)"/>
    <param name="speed" value="$(arg speed)"/>
    <param name="route" value="$(arg route)"/>
    <param name="seed" value="$(arg seed)"/>
  </node>
</launch>
