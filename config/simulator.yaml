# Private parameters of the splam_mm/Simulator nodelet with their defaults (the core
# SimulatorConfig / RouteConfig in-class values; rosparam load into the nodelet's namespace).
# world: required, a world file (config/worlds/office.yaml).
clock_mode: real          # real | scaled (x speed) | lockstep (wait for sim_ack after camera frames)
speed: 1.0                # scaled mode: x real time
lockstep_period: 0.0      # s of sim time between waited frames (0: every camera frame)
lockstep_timeout: 0.0     # wall s to wait for sim_ack (0: forever, with a warning every 10 s)
start_time: 1.0           # s, sim time of the first step when /use_sim_time is true
odom_rate: 50.0           # Hz, odom + tf odom->base_link + ground_truth
# ~route (string, default ""): name of a route of the world file to drive (cmd_vel ignored
# meanwhile); its follower's parameters are ~route_follower/* (below).
odom_frame: odom
base_frame: base_link
laser_frame: laser
camera_link_frame: camera_link   # tf base_link -> camera_link (the mount) -> camera_frame
camera_frame: camera_rgb_optical_frame  # optical frame of the images (z forward, x right, y down)
world_frame: world        # frame of ground_truth (no tf is published for it)
seed: 1
physics_rate: 100.0       # Hz
exposure: 1.0             # camera gain
exposure_variation: 0.2   # new sessions: exposure x (1 + U(-v, v))
robot:
  footprint_radius: 0.3   # m
  height: 0.8             # m, obstacles starting below collide
  max_linear_speed: 1.0   # m/s
  max_angular_speed: 1.5  # rad/s
  max_linear_accel: 0.8   # m/s^2
  max_angular_accel: 2.5  # rad/s^2
  cmd_timeout: 0.5        # s
  absurd_factor: 10.0     # commands beyond this x the max speed are ignored (warning)
odometry:                 # measured = true * (1 + bias) + N(0, var_per_unit * |motion|)
  linear_bias: 0.01
  angular_bias: 0.005
  curvature_bias: 0.002   # rad per m
  var_lin_per_m: 1.0e-4   # m^2 per m
  var_lin_per_rad: 1.0e-5 # m^2 per rad
  var_ang_per_rad: 2.5e-4 # rad^2 per rad
  var_ang_per_m: 1.0e-4   # rad^2 per m
laser:
  fov_deg: 240.0
  beams: 683
  range_min: 0.02         # m
  range_max: 4.0          # m (5.6 for the URG-04LX extended mode)
  rate: 10.0              # Hz
  noise_std: 0.01         # m
  x: 0.15                 # mount in base_link (m, rad); z = scan plane height
  y: 0.0
  z: 0.4
  yaw: 0.0
camera:
  width: 640
  height: 480
  hfov_deg: 62.0          # fx = fy = (width / 2) / tan(hfov / 2) unless fx > 0
  fx: 0.0
  fy: 0.0
  cx: -1.0                # < 0: (width - 1) / 2
  cy: -1.0
  x: 0.1                  # mount of camera_link in base_link (m, rad)
  y: 0.0
  z: 1.0                  # height of the optical centre
  yaw: 0.0
  pitch: 0.2              # rad, > 0 looks down (0.2: the floor from 1.4 m ahead of the camera, 0.15 m obstacles from 1.2 m)
  rate: 15.0              # Hz
  depth_min: 0.5          # m
  depth_max: 4.5          # m
  depth_noise_a: 0.001    # m; depth std = a + b z^2
  depth_noise_b: 0.0019   # m / m^2
  rgb_noise: 2.0          # levels
  render_distance: 40.0   # m
route_follower:           # only read when ~route names a route (RouteConfig)
  reach_radius: 0.3       # m
  linear_speed: 0.5       # m/s
  angular_speed: 1.0      # rad/s
  heading_gain: 2.0       # rad/s per rad
  turn_in_place_angle: 0.6  # rad
  loop: false
  final_heading: true
