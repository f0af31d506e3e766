# Laser registration and proximity detection (DESIGN.md §1 steps 2, 3, 5).
# The same defaults live in splam_mm::core::IcpConfig and ProximityConfig; this file repeats them for users.
icp:
  correspondence_ratio: 0.3             # C: minimum matched / moving points to accept a registration
  max_correspondence_distance: 0.1      # m: final matching distance, also the one of the ratio
  initial_correspondence_distance: 1.0  # m: first iteration's matching distance, annealed down to the final one
  iterations: 50                        # maximum ICP iterations
  epsilon: 1.0e-4                       # convergence when the last update is below this (m and rad)
  min_points: 20                        # scans with fewer valid points are an error
  max_translation: 1.0                  # m: larger corrections of the initial guess are rejected (0 disables)
  max_rotation: 0.8                     # rad: idem for the rotation (0 disables)
  normal_neighbors: 5                   # reference neighbours used to fit each point's line
  min_sigma: 0.01                       # m: floor of the residual standard deviation in the information matrix
  information_scale: 1.0                # multiplies the ICP information (calibration, docs/carmen_replay_history.md)
  neighbor_map_nodes: 6                 # neighbor link ICP against the merged scans of this many previous nodes
                                        # (at their optimized poses; scan to local map); 0 or 1: the previous scan only
  neighbor_translation_sigma: 0.0       # m, each axis: added in quadrature to the neighbor link ICP's covariance
                                        # before fusion with odometry (0: off; no RPE gain measured, docs/carmen_replay_history.md)
  neighbor_rotation_sigma: 0.0          # rad: the same for the rotation
proximity:
  radius: 4.0                           # R (m): local-map nodes within this distance are candidates (STM excluded)
  close_radius: 0.5                     # L (m): a group counts only if its nearest node is this close; merged scans keep one node per L cluster
  icp:                                  # override icp/* for the proximity links (default: the same values)
    correspondence_ratio: 0.3           # C of the proximity ICP (0.5 on the CARMEN logs, see README)
    initial_correspondence_distance: 1.0  # m (3.0 on the CARMEN logs: long-range lasers, drift before a loop)
    max_translation: 1.0                # m (2.5 on the CARMEN logs)
    information_scale: 1.0              # multiplies the proximity links' ICP information
  correlative:                          # capture-range search (Olson 2009 correlative matching) before the proximity ICP
    mode: 1                             # 0 off, 1 when ICP from the graph's guess is not accepted, 2 always
    window_translation: 1.0             # m: +- x and y searched around the guess
    window_rotation: 0.35               # rad: +- theta searched (20 deg)
    resolution: 0.05                    # m: likelihood grid cell and translation step
    angular_step: 0.0175                # rad: rotation step (1 deg; the ICP refines it)
    sigma: 0.05                         # m: standard deviation of the likelihood field around the group's points
    max_points: 100                     # new-scan points scored (evenly subsampled)
    min_score: 0.3                      # best mean likelihood (0..1) below which there is no candidate
    ambiguity_radius: 0.3               # m: translations farther than this from the best one are "elsewhere"
    max_ambiguity: 0.9                  # no match if elsewhere scores above this fraction of the best (corridors)
    icp_initial_distance: 0.3           # m: initial matching distance of the ICP that refines the correlative pose
    max_searches: 1                     # correlative searches per new node at most (nearest groups first)
  verify:                               # ambiguity check of poorly constrained proximity ICPs (corridors)
    max_translation_constraint: 0.3     # an accepted ICP whose weakest translation direction holds less than this share
                                        # of the normal matrix (0..0.5; corridor ~0.01, room ~0.45) and that moved
                                        # farther than correlative/ambiguity_radius from its start pose is kept only
                                        # if a correlative search around it finds a unique peak at its pose (0 disables)
    window_translation: 1.0             # m: +- x and y of that search around the ICP pose
    window_rotation: 0.035              # rad: +- theta of that search (2 deg; ~1-3 ms per check on the CARMEN logs)
