# Status of splam_mm/Patrol, on `patrol_status`.
std_msgs/Header header                # stamp: time of the update
bool active                           # true while patrolling
int32 cycles                          # completed passes over the whole waypoint list
int32 successes                       # waypoints reached (planner REACHED)
int32 failures                        # waypoints given up (planner FAILED or set_goal refused)
int32 current_index                   # index of the waypoint being visited (-1: none)
Waypoint current                      # the waypoint being visited
string last_result                    # "reached", "failed: <reason>" for the last waypoint, or ""
