# One node (location) of the map graph.
uint8 STM=0
uint8 WM=1
uint8 LTM=2

int64 id                              # unique, increasing node id
int32 map_id                          # session (map) the node was created in
int32 weight                          # memory weight (Heuristic 1)
float64 stamp                         # acquisition time (s)
string label                          # user label, empty if none
uint8 memory                          # STM, WM or LTM
geometry_msgs/Pose2D odom_pose        # odometry pose in its session's odom frame (m, rad)
geometry_msgs/Pose2D pose             # optimized pose in the map frame (m, rad)
