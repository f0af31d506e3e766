# Pose-graph optimization (DESIGN.md §1 step 6): every parameter of the optimizer.
# The same defaults live in splam_mm::core::OptimizerConfig (splam_optimize, the library); this file repeats them for users.
# The Slam engine's local map starts from core::warmStartToroConfig() instead (toro_init given, toro_iterations 50,
# toro_first_iteration 1, toro_refine_rate 6: config/slam.yaml); loading this file into the Slam nodelet selects the chordal start.
optimizer:
  backend: toro               # toro (tree parameterization + SGD) | exact (chordal init + sparse Levenberg-Marquardt)
  objective: chi2             # chi2 (g2o) | chi2_node_frame (translation error in node i's frame, TORO's own) | isotropic (SE-Sync; exact only)
  iterations: 50              # exact (and the safety check's robust stage): maximum LM iterations (>= 1)
  toro_iterations: 0          # toro: passes of TORO's step, then toro_refine_iterations refinement passes (together >= 1)
  epsilon: 1.0e-6             # exact: stop when an iteration's relative cost decrease is below this
  toro_constant_step: false   # toro: one step factor per dimension instead of TORO's per-constraint |path|/sum(M^-1) (unbiased; Intel better, City10000 worse)
  toro_init: chordal          # toro initial guess: given (the input poses) | tree (links composed along the BFS tree from the root)
                              #   | chordal_rotations (chordal relaxation's headings, translations composed along the tree)
                              #   | chordal (the exact back end's start: chordal headings, then translations by linear least squares).
                              # The chordal ones use only the root's input pose. Defaults chordal + 0 + 50 refinement passes from pass 100
                              # at rate 2: Intel +4.1%, Manhattan +0.9%, City10000 +18.6% over the best chi2_node_frame, local map 9.6 ms
                              # chi2 599.8; the warm start (given, 50 + 50 from pass 1, rate 6): +7.6%, +101.5%, +27.4%, 14.0 ms, 614.5.
                              # The Slam engine uses that warm start for its local map (config/slam.yaml; README "Pose-graph optimizer").
  toro_first_iteration: 100   # toro: number of the first pass of both schedules (TORO's 1/(gamma k), the refinement's c/k); > 1 = smaller first steps
  toro_refine_iterations: 50  # toro: passes of plain preconditioned SGD after toro_iterations (node step (c/k) M^-1 W r; unbiased fixed point)
  toro_refine_rate: 2.0       # toro: c of the refinement passes (warm start: 6; Intel best at 8, City10000 at 6, Manhattan at 4 at 100 + 200 passes)
  toro_recompute_preconditioner: false  # toro: rebuild M (information rotated by the current headings) before every pass, as TORO does (Manhattan better; +5 ms on a 1,000-node local map)
  toro_principal_clamp: false # toro: true = clamp each constraint's step along the principal directions of its information, then per axis (Manhattan chi2_node_frame 7,121 -> 6,410 at 50 + 50); false = TORO's per-axis clamp (CARMEN replays: lower ATE, half the iteration time; README)
  # Loop-closure safety check (only when the plain solution has a link beyond max_link_chi2):
  max_link_chi2: 50.0         # a link whose e^T Omega e exceeds this triggers the check; loop links above it are rejected (0 disables)
  robust_phi: 10.0            # DCS Phi of the robust stage (sparse LM, loop links under Dynamic Covariance Scaling); 0 = only the iterative rejection
  rejection_fraction: 0.5     # iterative rejection: per round, loop links above this fraction of the worst go
  max_rejection_rounds: 50    # maximum re-optimizations after rejections
