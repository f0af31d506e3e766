<!-- sim.launch plus rviz with config/splam.rviz (needs a display, or Xvfb). -->
<launch>
  <arg name="route" default="mapping"/>
  <arg name="speed" default="1.0"/>
  <include file="$(find splam_mm)/launch/sim.launch">
    <arg name="route" value="$(arg route)"/>
    <arg name="speed" value="$(arg speed)"/>
  </include>
  <node pkg="rviz" type="rviz" name="rviz" args="-d $(find splam_mm)/config/splam.rviz"/>
</launch>
