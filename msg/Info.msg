# Statistics of one SLAM iteration.
std_msgs/Header header                # stamp: the frame's time; frame_id: the map frame
int64 iteration                       # the engine's iteration number (count)
int64 node_id                         # node created by this iteration
int32 stm_size                        # nodes in STM (count)
int32 wm_size                         # nodes in WM (count)
int32 ltm_size                        # nodes in LTM (count)
int32 local_map_size                  # nodes in the local map
int64 loop_closure_id                 # accepted loop closure (0: none)
int64 highest_hypothesis              # highest loop-closure hypothesis (0: none)
float64 highest_value                 # its value, compared with loop_closure/threshold
string loop_rejection                 # why a proposed closure was refused (empty otherwise)
int32 proximity_links                 # proximity links added
int32 rejected_links                  # links removed by the optimizer's safety check
int32 retrieved                       # nodes brought back from LTM
int32 transferred                     # nodes moved to LTM
float64 time_total                    # s, all modules of this iteration
float64 time_limit                    # s, T
string[] time_names                   # per-module times: names ...
float64[] time_values                 # ... and values (s)
geometry_msgs/Pose2D map_to_odom      # correction, odom frame in the map frame (m, rad)
int64 map_3d_builds                   # times cloud_map / octomap_occupied were built (lazy: unchanged while
                                      # nobody subscribes to them and no save_octomap is asked)
int64 frames_dropped                  # frames replaced in the one-slot mailbox before the engine took them
                                      # (count since start; 0 when the engine keeps up, e.g. in lockstep)
