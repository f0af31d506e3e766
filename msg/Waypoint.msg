# A patrol waypoint or planner goal: a node id, or (id 0) a node label.
int64 id                              # node id; 0 means "use label"
string label                          # node label (see label_current_node); used when id is 0
