# Upcoming nodes of the planned path for Heuristic 2 (TopologicalPlanner -> Slam, `upcoming_nodes`):
# from the last reached node to the farthest path node within R of the robot, in path order.
# An empty list clears the planned path (goal reached, failed or canceled).
std_msgs/Header header                # frame_id: the map frame of the poses
geometry_msgs/Pose2D robot            # robot pose in the map frame (m, rad)
int64[] ids                           # upcoming node ids, in path order
geometry_msgs/Pose2D[] poses          # their poses in the map frame (m, rad), same order
