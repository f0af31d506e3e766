# The map graph: the local map (WM) or the global map (WM + LTM).
std_msgs/Header header                # frame_id: the map frame; stamp: time of the last iteration
int64 root_id                         # the newest node, root of the optimization
GraphNode[] nodes                     # poses in the map frame (see GraphNode)
GraphLink[] links                     # transforms between the nodes (see GraphLink)
