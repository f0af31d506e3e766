# Memory management (STM / WM / LTM). Defaults: the paper's Table 1 (DESIGN.md §2).
# The same defaults live in splam_mm::core::MemoryConfig; this file repeats them for users.
memory:
  stm_size: 20                  # S: nodes kept in short-term memory
  time_limit: 0.2               # T (s): iterations longer than this transfer WM nodes to LTM; 0 disables
  max_retrieved: 2              # M: nodes brought back from LTM per iteration
  path_immunization_ratio: 0.25 # O: share of WM that planned-path nodes may immunize
  similarity_threshold: 0.3     # Y: similarity with the previous node that adds 1 to its weight
  graph_reduction: false        # merge nodes with loop closures when they leave STM (DESIGN.md §5)
  min_translation: 0.0          # m: odometry change at or below this (and min_rotation) = not moving
  min_rotation: 0.0             # rad
proximity:
  radius: 4.0                   # R (m): also the radius of Heuristic 2's path immunization
database:
  path: ~/.ros/splam_mm.db      # LTM (SQLite, WAL journal); reopening it continues as a new session
