# One edge of the map graph.
uint8 NEIGHBOR=0
uint8 NEIGHBOR_MERGED=1
uint8 LOOP_CLOSURE=2
uint8 VISUAL_PROXIMITY=3
uint8 PROXIMITY=4
uint8 TEMPORARY=5

int64 from_id                         # node id of the link's origin
int64 to_id                           # node id of the link's end
uint8 type                            # one of the constants above
geometry_msgs/Pose2D transform        # pose of to_id in the frame of from_id (m, rad)
float64[9] information                # inverse covariance of (x, y, theta), row-major (1/m^2, 1/(m rad), 1/rad^2)
