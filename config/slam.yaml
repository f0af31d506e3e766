# Parameters of the splam_mm/Slam nodelet (private namespace). Defaults: the core's Config structs
# (the paper's Table 1, DESIGN.md §2); this file repeats them with comments. A bad value is refused
# at start-up with a clear error and the nodelet stays idle.
map_frame: map
odom_frame: odom
base_frame: base_link
tf_rate: 20.0                    # Hz, map -> odom republication
tf_tolerance: 0.1                # s, wait for odom/sensor tf at a scan's stamp
database_path: splam_mm.db       # LTM; an existing database continues as a new session
delete_database_on_start: false
subscribe_scan: true             # scan (sensor_msgs/LaserScan)
subscribe_rgbd: false            # rgb/image, depth/image, rgb/camera_info (message_filters sync)
approx_sync: true                # approximate time synchronisation of the RGB-D topics
rgbd_tolerance: 0.2              # s, an RGB-D frame joins a scan this close in time

acquisition_period: 1.0          # A (s): frames closer than this to the last processed one are dropped
odometry:
  linear_variance: 0.01          # m^2, neighbor link before ICP refinement
  angular_variance: 0.005        # rad^2
  linear_sigma_per_m: 0.0        # m of sigma per m travelled (each axis), accumulated frame by frame and
  angular_sigma_per_rad: 0.0     #   added to the variances above; rad per rad turned,
  angular_sigma_per_m: 0.0       #   rad per m travelled (0 = constant variances)
  fuse_with_icp: true            # an accepted ICP neighbor link is fused with the odometry link (information-weighted)
laser:
  enabled: true                  # ICP refinement of links, proximity detection
vision:
  enabled: true                  # appearance loop closure, when subscribe_rgbd is true
memory:
  stm_size: 20                   # S
  time_limit: 0.2                # T (s)
  max_retrieved: 2               # M
  path_immunization_ratio: 0.25  # O
  similarity_threshold: 0.3      # Y
  graph_reduction: false
  min_translation: 0.0           # m
  min_rotation: 0.0              # rad
icp:
  correspondence_ratio: 0.3      # C
  max_correspondence_distance: 0.1   # m
  initial_correspondence_distance: 1.0  # m (annealed down to the maximum above)
  iterations: 50
  neighbor_map_nodes: 6          # scan-to-local-map neighbor links over this many previous nodes (0: scan to scan; config/laser.yaml)
  neighbor_translation_sigma: 0.0  # m, each axis: added in quadrature to the neighbor ICP's covariance before fusion (0: off)
  neighbor_rotation_sigma: 0.0   # rad, the same for the rotation (docs/carmen_replay_history.md: no RPE gain measured)
proximity:
  radius: 4.0                    # R (m), also Heuristic 2's radius
  close_radius: 0.5              # L (m)
  correlative:
    mode: 1                      # capture-range search when the proximity ICP is refused (0 off, 2 always; config/laser.yaml)
  verify:
    max_translation_constraint: 0.3  # corridor-like proximity ICPs that slid from the guess must pass the ambiguity test (0 off; config/laser.yaml)
loop_closure:
  threshold: 0.11                # H
  icp_refinement: true           # a visual closure must also pass ICP when both nodes have scans
registration:
  min_inliers: 5                 # I
  estimation: 3d3d               # 3d3d (words with depth in both nodes) | pnp (3D points vs the other node's keypoints, both directions)
  pnp_reprojection_error: 2.0    # px: max reprojection error of a PnP inlier
features:
  detector: SIFT                 # SIFT | ORB | GFTT_ORB | AKAZE
  max_features: 400
  max_width: 0                   # px: wider images are downscaled for features, 0 = full size (320 for 640x480 at T = 0.2 s)
  sift_contrast_threshold: 0.04  # SIFT's weak-extremum filter (lower: more keypoints on low-contrast images, README)
  sift_edge_threshold: 10.0      # SIFT's edge-response filter
vocabulary:
  float_index: kmeans            # kmeans (deterministic for a seed) | kdtrees (FLANN randomized, faster rebuilds)
  nndr_ratio: 0.8                # nearest-neighbour distance ratio: above it a descriptor becomes a new word
  background_rebuild: true       # rebuild the word index on its own thread when it has doubled
  rebuild_swap_after: 10         # the rebuilt index takes over when done, at least this many nodes later
  rebuild_wait: false            # true: take over exactly then, waiting for the build (reproducible runs)
optimizer:
  backend: toro                  # toro | exact (all optimizer parameters: config/optimizer.yaml)
  # The local map's toro runs from its current poses (core::warmStartToroConfig; config/optimizer.yaml has the batch defaults):
  toro_init: given               # warm start: the local map's current optimized poses
  toro_iterations: 50            # passes of TORO's step, then toro_refine_iterations (50) refinement passes
  toro_first_iteration: 1        # TORO's schedule from pass 1
  toro_refine_rate: 6.0          # c of the refinement passes
  iterations: 50                 # exact back end / robust stage: maximum LM iterations
  toro_principal_clamp: false    # toro: TORO's per-axis clamp (true: principal directions, then per axis; config/optimizer.yaml)
  max_link_chi2: 50.0            # loop-closure safety threshold (0 disables)
# The global map (get_map global, the planner's input, the global grid): LTM nodes start at the pose
# the local map's optimizer gave them when they left WM (stored in the database, schema 3), placed
# along a tree grown from the local map; then re-optimized if not larger than optimize_max_nodes.
global_map:
  optimize_max_nodes: 2000       # 0: never; larger maps are served as assembled (24,002 nodes: 10 ms CPU
                                 # to assemble vs 9 s for an exact optimization, splam_bench_planning)
  backend: exact                 # toro | exact, for that re-optimization
grid:
  resolution: 0.05               # m per cell
# 3D outputs, built lazily on their own thread only while cloud_map / octomap_occupied have a
# subscriber (or save_octomap is called), from the local map's RGB-D data at the optimized poses.
map_3d_period: 2.0               # s (wall clock): rebuilt at most this often
cloud:
  decimation: 8                  # one depth pixel of every 8 x 8 block
  max_depth: 4.0                 # m, farther depth is ignored; OctoMap rays are cut at max_depth + 1 m
  voxel_size: 0.05               # m, cloud_map keeps one point (mean position and colour) per voxel; 0: all
octomap:
  resolution: 0.05               # m, finest OctoMap cell (ray casting dominates: splam_bench_cloud_map measured
                                 # CPU per rebuild, 640x480 nodes: 50 nodes 2.07 s at 0.05 m, 0.22 s at 0.1 m;
                                 # 100 nodes 2.29 s at 0.05 m, 0.35 s at 0.1 m)
  path: splam_mm.bt              # save_octomap's file when its request gives none (relative: the node's cwd)
