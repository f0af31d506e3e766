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
  <class name="splam_mm/TopologicalPlanner" type="splam_mm::nodelets::TopologicalPlannerNodelet" base_class_type="nodelet::Nodelet">
    <description>Topological path planner (TPP): set_goal/cancel_goal by node id or label, angular-cost
      Dijkstra over the global map (get_map), path following over the local map: move_base goals,
      upcoming_nodes (Heuristic 2), temporary links, global_path, status.</description>
  </class>
  <class name="splam_mm/MetricPlanner" type="splam_mm::nodelets::MetricPlannerNodelet" base_class_type="nodelet::Nodelet">
    <description>Metrical path planner (MPP), move_base-like: global costmap from grid_map, local costmap
      from scan and obstacle clouds, A* + DWA -> cmd_vel, recovery; serves the move_base action and
      move_base_simple/goal.</description>
  </class>
  <class name="splam_mm/ObstacleDetection" type="splam_mm::nodelets::ObstacleDetectionNodelet" base_class_type="nodelet::Nodelet">
    <description>Depth image -> ground segmentation -> obstacles and ground clouds (PointCloud2).</description>
  </class>
  <class name="splam_mm/Patrol" type="splam_mm::nodelets::PatrolNodelet" base_class_type="nodelet::Nodelet">
    <description>Patrols waypoints (node ids or labels) through the TopologicalPlanner forever; counts
      cycles, successes, failures (patrol_status); label_waypoint labels the current node.</description>
  </class>
</library>
