# Parameters of the splam_mm/TopologicalPlanner, MetricPlanner, ObstacleDetection and Patrol
# nodelets (private namespaces; launch/include/splam_mm_nodelets.launch loads this file into each).
# Every value is the code's default (the core's Config structs in include/splam_mm/core/planning/,
# the paper's Table 1 for D, F, R, U, Z; the nodelets' own: bridge::*NodeletParams); test_bridge's
# ConfigYaml test fails when a value here drifts from the code or a key is read by none of them.
# A bad value is refused at start-up by Config::validate().

# ---- Frames (each nodelet reads those it needs; the launch include sets base_frame and camera_frame) ----
map_frame: map
odom_frame: odom                 # MetricPlanner: scans and clouds placed with the odometry at their stamp
base_frame: base_link
camera_frame: camera_rgb_optical_frame  # MetricPlanner: the depth image's frame (line-of-sight clearing)

# ---- TopologicalPlanner: TopologicalPlannerConfig + PathFollowerConfig ----
planner:
  goal_radius: 0.5               # D (m): success when the robot is this close to the goal node
  stuck_iterations: 10           # F: iterations without progress before another upcoming node is tried
  reverse_penalty: 3.14159       # rad: extra cost of a neighbor link traversed against its mapped direction
  distance_weight: 0.01          # rad per m: tie break between paths with the same turns
  min_segment_length: 0.05       # m: shorter links keep the incoming heading
  progress_distance: 0.1         # m: a shrink of the distance to the target that counts as progress
  temporary_link_variance: 1.0   # m^2, rad^2: the temporary link's information is 1 / this
proximity:
  radius: 4.0                    # R (m): upcoming nodes (Heuristic 2) are those within R of the robot

# ---- MetricPlanner: CostmapConfig, GridPlannerConfig, LocalCostmapConfig, DwaConfig ----
costmap:
  robot_radius: 0.3              # m: the robot's footprint (a disc)
  footprint_padding: 0.07        # m: cells closer than robot_radius + this to an obstacle are inscribed (not
                                 # traversable); 0.07 covers two 0.05 m cells' discretization (the robot's, the hit's)
  inflation_radius: 0.6          # m: the cost decays to 0 here
  cost_scaling: 5.0              # 1/m: cost = 252 exp(-scaling (d - robot_radius - footprint_padding))
  allow_unknown: true            # unknown cells can be crossed, at unknown_cost
  unknown_cost: 100              # 1..252
global_planner:
  cost_weight: 3.0               # step cost = length (1 + cost_weight * cell cost / 252)
  goal_tolerance: 0.3            # m: a blocked goal moves to the nearest free cell within this
local_costmap:
  width: 6.0                     # m, rolling window centred on the robot
  height: 6.0                    # m
  resolution: 0.05               # m per cell
  obstacle_range: 4.0            # m: farther laser hits do not mark
  raytrace_range: 4.5            # m: laser beams clear up to this
  clearing_height: 0.05          # m: a depth ground point clears the cells where the camera's line of sight
                                 # to it is below this (like obstacles/min_obstacle_height; 0: its own cell only)
local_planner:
  max_vel_x: 0.5                 # m/s
  min_vel_x: 0.0                 # m/s (negative: backing up allowed)
  max_vel_theta: 1.0             # rad/s
  acc_lim_x: 0.5                 # m/s^2
  acc_lim_theta: 1.5             # rad/s^2
  control_period: 0.1            # s between commands
  sim_time: 2.0                  # s, roll-out horizon
  sim_step: 0.1                  # s
  v_samples: 7
  w_samples: 21
  goal_weight: 1.0               # per m, distance from the roll-out's end to the lookahead point
  heading_weight: 0.3            # per rad, heading error at the end
  clearance_weight: 0.5          # per unit of normalized cell cost
  velocity_weight: 0.2           # per m/s (bonus)
  goal_tolerance: 0.1            # m: arrived (brakes to zero)

# ---- ObstacleDetection: GroundSegmentationConfig ----
obstacles:
  ground_max_angle: 0.1          # Z (rad): ground normals are within this of the z axis
  max_height: 0.4                # U (m): points above are ignored
  max_ground_height: 0.05        # m: horizontal surfaces higher than this are obstacles
  min_obstacle_height: 0.05      # m: lower points are never obstacles (a far floor point whose normal the
                                 # depth noise tilts is dropped); <= max_ground_height
  normal_step: 4                 # px: the depth image's normals are least-squares planes of the pixels
                                 # within this many pixels (organized grid, (2 step + 1)^2 window)
  max_depth_jump: 0.05           # a neighbour whose depth differs by more than this fraction is across an edge
  period: 0.0                    # s (ROS time): ObstacleDetection skips depth images closer than this to the last one (0: every image)
  normal_radius: 0.08            # m, PCA neighbourhood of segmentGround (unorganized points only)
  min_neighbors: 5               # fewer neighbours (radius or window): no reliable normal
  decimation: 4                  # one depth pixel per 4 x 4 block
  max_depth: 4.0                 # m

# ---- MetricPlanner: MetricControllerConfig (the control loop around A* and DWA) ----
stale_timeout: 1.0               # s: a scan or robot pose older than this stops the robot (zero cmd_vel)
feedback_period: 0.2             # s (ROS time) between two move_base feedbacks (base_position) while a goal is active
controller:
  lookahead: 1.0                 # m along the global path: the DWA's goal point
  goal_tolerance: 0.2            # m: the move_base goal is reached
  replan_period: 2.0             # s: the global path is re-planned at least this often
  stuck_time: 8.0                # s without progress_distance closer to the goal: recovery
  progress_distance: 0.2         # m
  blocked_time: 1.5              # s without an admissible DWA velocity: recovery
recovery:
  rotate_time: 3.0               # s of rotation in place ...
  rotate_speed: 0.8              # ... at this rad/s
  backup_distance: 0.3           # m backed up (only when the cells behind are free) ...
  backup_speed: 0.15             # ... at this m/s
  max_recoveries: 3              # then the goal fails (move_base result ABORTED)

# ---- TopologicalPlanner (nodelet) ----
set_goal_timeout: 30.0           # s: set_goal waits this long for the global map and the plan
use_move_base: true              # send the targets to the move_base action (MetricPlanner)

# ---- Patrol (nodelet) ----
dwell_time: 1.0                  # s spent at a reached (or failed) waypoint before the next
retry_delay: 2.0                 # s after a goal the planner refused
# waypoints: [wp1, wp2]          # ids or labels, set by the launch arg `waypoints` or set_waypoints (persist: true)
# autostart: false               # patrol the stored waypoints at start-up
update_period: 1.0               # s (ROS time): the path follower also steps this often without a new local map
