# Status of the topological path planner (splam_mm/TopologicalPlanner), on `status` (latched) and in
# SetGoal. At start-up the planner publishes IDLE with goal_seq 0 (no goal yet).
uint8 IDLE=0
uint8 ACCEPTED=1
uint8 EXECUTING=2
uint8 REACHED=3
uint8 FAILED=4
uint8 CANCELED=5

std_msgs/Header header                # stamp: time of the update; frame_id: the map frame
uint8 state                           # one of the constants above
string reason                         # why it failed (or was canceled); empty otherwise
uint32 goal_seq                       # increases with each goal accepted by set_goal (0: none yet)
int64 goal_id                         # goal node id (0 until resolved)
string goal_label                     # goal label as requested (empty for a goal by id)
int64 target_id                       # path node currently sent to the metric planner (0: none)
geometry_msgs/Pose2D target_pose      # its pose in the map frame (m, rad)
int64[] upcoming_ids                  # upcoming path node ids sent to the Slam nodelet (Heuristic 2)
int32 path_length                     # nodes in the planned path
int32 last_reached_index              # index in the path of the last reached node
float64 distance_to_goal              # m, robot to goal node in the map frame (NaN if unknown)
float64 planning_time                 # s, wall time of the last Dijkstra search (global map excluded)
float64 map_time                      # s, wall time to get the global map from the Slam nodelet
int32 global_map_size                 # nodes in the global map the last plan used
