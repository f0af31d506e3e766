<!-- Nodelet plugins of splam_mm (DESIGN.md §4). The plugin library splam_mm_ros is built from
     src/nodelets and src/bridge; classes are declared here as they are added. -->
<library path="lib/libsplam_mm_ros">
  <class name="splam_mm/Simulator" type="splam_mm::nodelets::SimulatorNodelet" base_class_type="nodelet::Nodelet">
    <description>The built-in robot and office world (DESIGN.md §6): cmd_vel in; odom, tf, scan,
      rgb/image, depth/image, rgb/camera_info, ground_truth, /clock out.</description>
  </class>
</library>
