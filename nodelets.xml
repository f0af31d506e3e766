<!-- Nodelet plugins of splam_mm (DESIGN.md §4), built into lib/libsplam_mm_ros. -->
<library path="lib/libsplam_mm_ros">
  <class name="splam_mm/Slam" type="splam_mm::nodelets::SlamNodelet" base_class_type="nodelet::Nodelet">
    <description>Graph SLAM with STM/WM/LTM memory management (SPLAM-MM): laser scans and odometry
      from tf in, optionally RGB-D; tf map->odom, grid_map, local_graph, graph_markers, info and services out.</description>
  </class>
  <class name="splam_mm/Simulator" type="splam_mm::nodelets::SimulatorNodelet" base_class_type="nodelet::Nodelet">
    <description>The built-in robot and office world (DESIGN.md §6): cmd_vel in; odom, tf, scan,
      rgb/image, depth/image, rgb/camera_info, ground_truth, /clock out.</description>
  </class>
  <class name="splam_mm/IcpOdometry" type="splam_mm::nodelets::IcpOdometryNodelet" base_class_type="nodelet::Nodelet">
    <description>Odometry from scan-to-scan ICP for robots and bags without wheel odometry: scan in;
      tf odom->base_link and odom (nav_msgs/Odometry) out.</description>
  </class>
</library>
