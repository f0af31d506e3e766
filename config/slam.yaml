# Parameters of the splam_mm/Slam nodelet (private namespace), loaded by slam.launch and
# launch/include/splam_mm_nodelets.launch. Every value is the code's default (the core's Config
# structs, the paper's Table 1, DESIGN.md §2; the nodelet's own parameters: bridge::SlamNodeletParams);
# test_bridge's ConfigYaml test fails when a value here drifts from the code or a key is not read.
# A bad value is refused at start-up with a clear error and the nodelet stays idle.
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
sim_ack: false                   # publish sim_ack for the simulator's lockstep clock (the sim launch files set it)

acquisition_period: 1.0          # A (s): frames closer than this to the last processed one are dropped
heap_trim_period: 10.0           # s: malloc's free memory back to the kernel at most this often (0: glibc's defaults)
odometry:
  linear_variance: 0.01          # m^2, neighbor link before ICP refinement
  angular_variance: 0.005        # rad^2
  linear_sigma_per_m: 0.0        # m of sigma per m travelled (each axis), accumulated frame by frame and
  angular_sigma_per_rad: 0.0     #   added to the variances above; rad per rad turned,
  angular_sigma_per_m: 0.0       #   rad per m travelled (0 = constant variances)
  fuse_with_icp: true            # an accepted ICP neighbor link is fused with the odometry link (information-weighted)
laser:
  enabled: true                  # ICP refinement of links, proximity detection
  max_points: 1081               # a scan keeps at most this many points (evenly) before registration
vision:
  enabled: true                  # appearance loop closure, when subscribe_rgbd is true
memory:
  stm_size: 20                   # S
  time_limit: 0.2                # T (s)
  max_retrieved: 2               # M
  path_immunization_ratio: 0.25  # O
  similarity_threshold: 0.3      # Y
  graph_reduction: false
  transfer_rule: proportional    # WM nodes an iteration over T moves to LTM: proportional (a share of WM
                                 # proportional to the overshoot) | reference (RTAB-Map: those that entered WM + 1)
  min_translation: 0.0           # m
  min_rotation: 0.0              # rad
icp:
  correspondence_ratio: 0.3      # C
  max_correspondence_distance: 0.1   # m
  initial_correspondence_distance: 1.0  # m (annealed down to the maximum above)
  iterations: 50                 # maximum ICP iterations
  information_scale: 1.0         # multiplies the ICP information (calibration)
  neighbor_map_nodes: 6          # neighbor link ICP against the merged scans of this many previous nodes
                                 # (at their optimized poses; scan to local map); 0 or 1: the previous scan only
  neighbor_translation_sigma: 0.0  # m, each axis: added in quadrature to the neighbor ICP's covariance before fusion (0: off)
  neighbor_rotation_sigma: 0.0   # rad, the same for the rotation
proximity:
  radius: 4.0                    # R (m): local-map nodes within this distance are candidates (STM excluded); also Heuristic 2's radius
  close_radius: 0.5              # L (m): a group counts only if its nearest node is this close; merged scans keep one node per L cluster
  retrieve_from_ltm: true        # retrieval also brings back the current map's LTM nodes within R of the robot (proximity links where the map went to LTM)
  icp:                           # override icp/* for the proximity links (default: the same values)
    correspondence_ratio: 0.3    # C of the proximity ICP (splam_replay uses 0.5 on the CARMEN logs)
    initial_correspondence_distance: 1.0  # m (splam_replay: 3.0, long-range lasers, drift before a loop)
    max_translation: 1.0         # m: larger corrections of the graph's guess are rejected (splam_replay: 2.5)
    information_scale: 1.0       # multiplies the proximity links' ICP information
  correlative:                   # capture-range search (Olson 2009 correlative matching) before the proximity ICP
    mode: 1                      # 0 off, 1 when ICP from the graph's guess is not accepted, 2 always
    window_translation: 1.0      # m: +- x and y searched around the guess
    window_rotation: 0.35        # rad: +- theta searched (20 deg)
    resolution: 0.05             # m: likelihood grid cell and translation step
    angular_step: 0.0175         # rad: rotation step (1 deg; the ICP refines it)
    sigma: 0.05                  # m: standard deviation of the likelihood field around the group's points
    max_points: 100              # new-scan points scored (evenly subsampled)
    min_score: 0.3               # best mean likelihood (0..1) below which there is no candidate
    ambiguity_radius: 0.3        # m: translations farther than this from the best one are "elsewhere"
    max_ambiguity: 0.9           # no match if elsewhere scores above this fraction of the best (corridors)
    icp_initial_distance: 0.3    # m: initial matching distance of the ICP that refines the correlative pose
    max_searches: 1              # correlative searches per new node at most (nearest groups first)
  verify:                        # ambiguity check of poorly constrained proximity ICPs (corridors)
    max_translation_constraint: 0.3  # an accepted ICP whose weakest translation direction holds less than this share
                                 # of the normal matrix (0..0.5; corridor ~0.01, room ~0.45) and that moved
                                 # farther than correlative/ambiguity_radius from its start pose is kept only
                                 # if a correlative search around it finds a unique peak at its pose (0 disables)
    window_translation: 1.0      # m: +- x and y of that search around the ICP pose
    window_rotation: 0.035       # rad: +- theta of that search (2 deg)
loop_closure:
  threshold: 0.11                # H
  icp_refinement: true           # a visual closure must also pass ICP when both nodes have scans
registration:
  min_inliers: 5                 # I
  estimation: 3d3d               # 3d3d (words with depth in both nodes) | pnp (3D points vs the other node's keypoints, both directions)
  pnp_reprojection_error: 2.0    # px: max reprojection error of a PnP inlier
features:
  detector: ORB                  # ORB | SIFT | GFTT_ORB | AKAZE
  max_features: 400
  max_width: 0                   # px: wider images are downscaled for features, 0 = full size (SIFT: 320 for 640x480 at T = 0.2 s)
  sift_contrast_threshold: 0.04  # SIFT's weak-extremum filter (lower: more keypoints on low-contrast images)
  sift_edge_threshold: 10.0      # SIFT's edge-response filter
  orb_fast_threshold: 10         # ORB's FAST threshold (OpenCV's 20; lower: keypoints on low-contrast walls)
  orb_edge_threshold: 15         # px: ORB's border without keypoints (OpenCV's 31)
  orb_patch_size: 15             # px: ORB's descriptor patch (OpenCV's 31; keeps keypoints on small images)
  orb_scale_factor: 1.2          # ORB's pyramid step
  orb_levels: 8                  # ORB's pyramid levels
  upright: true                  # ORB / GFTT_ORB descriptors at angle 0 (the camera does not roll)
  gftt_quality: 0.001            # GFTT_ORB: minimal corner response, relative to the strongest
  gftt_min_distance: 7.0         # px: GFTT_ORB's minimal distance between corners
vocabulary:
  float_index: kmeans            # kmeans (deterministic for a seed) | kdtrees (FLANN randomized, faster rebuilds)
  binary_index: hierarchical     # ORB/GFTT_ORB/AKAZE words: hierarchical (FLANN clustering tree, deterministic;
                                 # 13 vs 83 ms per 640x480 ORB image at WM 450) | linear (exact) | lsh
  nndr_ratio: 0.8                # nearest-neighbour distance ratio: above it a descriptor becomes a new word
  background_rebuild: true       # rebuild the word index on its own thread when it has doubled
  rebuild_swap_after: 10         # the rebuilt index takes over when done, at least this many nodes later
  rebuild_wait: false            # true: take over exactly then, waiting for the build (reproducible runs)
# The local map's pose-graph optimizer (DESIGN.md §1 step 6). The Slam engine's toro runs from the
# local map's current poses (core::warmStartToroConfig()); splam_optimize's batch defaults
# (core::OptimizerConfig: chordal start, 0 + 50 passes from pass 100 at rate 2) differ.
optimizer:
  backend: toro                  # toro (tree parameterization + SGD) | exact (chordal init + sparse Levenberg-Marquardt)
  toro_init: given               # given (the current poses) | tree | chordal_rotations | chordal
  toro_iterations: 50            # passes of TORO's step, then toro_refine_iterations refinement passes
  toro_refine_iterations: 50     # passes of plain preconditioned SGD (node step (c/k) M^-1 W r)
  toro_first_iteration: 1        # number of the first pass of both schedules (> 1: smaller first steps)
  toro_refine_rate: 6.0          # c of the refinement passes
  toro_constant_step: false      # one step factor per dimension instead of TORO's per-constraint |path|/sum(M^-1)
  toro_recompute_preconditioner: false  # rebuild M before every pass, as TORO does (+5 ms on a 1,000-node local map)
  toro_principal_clamp: false    # true: clamp each step along its information's principal directions, then per axis
  iterations: 50                 # exact back end / robust stage: maximum LM iterations
  epsilon: 1.0e-6                # exact: stop when an iteration's relative cost decrease is below this
  # Loop-closure safety check (only when the plain solution has a link beyond max_link_chi2):
  max_link_chi2: 50.0            # a link whose e^T Omega e exceeds this triggers the check (0 disables)
  robust_phi: 10.0               # DCS Phi of the robust stage; 0 = only the iterative rejection
  rejection_fraction: 0.5        # iterative rejection: per round, loop links above this fraction of the worst go
  max_rejection_rounds: 50       # maximum re-optimizations after rejections
# The global map (get_map with global_map: true, the planner's input, the global grid): LTM nodes start at the pose
# the local map's optimizer gave them when they left WM (stored in the database, schema 3), placed
# along a tree grown from the local map; then re-optimized in the call if not larger than optimize_max_nodes.
global_map:
  optimize_max_nodes: 2000       # 0: never in the call; larger maps: the background optimization below, or as
                                 # assembled (24,002 nodes: 21 ms CPU to assemble vs 2.1 s for an exact
                                 # optimization with CHOLMOD, splam_bench_planning)
  backend: exact                 # toro | exact, for that re-optimization
  # Above optimize_max_nodes, a thread of the Slam nodelet optimizes a snapshot of the global map
  # outside the engine lock; get_map serves that result, re-anchored on the current local map, with
  # the nodes added since at their assembled poses. Both 0: no background optimization.
  background_new_nodes: 100      # re-optimize once the map has this many new nodes (0: not on growth)
  background_period: 60.0        # s (wall clock): or this long after the last one (0: not on time); both checked
                                 # at the end of an iteration. 24,002 nodes: snapshot 61-124 ms under the lock,
                                 # exact optimization ~2 s CPU outside it (splam_bench_planning --background)
  warm_start: true               # each one after the first starts from the previous result, not the stored poses
                                 # (LM from it, no chordal start; links it rejected stay out, links it kept are
                                 # trusted by the check); a session's first from the result stored at the last end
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
