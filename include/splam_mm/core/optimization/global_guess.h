// The initial guess of the global map (WM + LTM): only the local map has current optimized poses,
// and optimizing a patrol's global graph from chained links costs seconds at the paper's 24,002
// nodes (splam_bench_planning). Each node stored in LTM keeps the pose the local map's optimizer
// gave it when it left WM (GraphNode::map_pose); between two such nodes of one session the stored
// relative pose carries every correction made while they were in WM, where chaining the link
// measurements would re-accumulate odometry drift.
#pragma once

#include <map>

#include "splam_mm/core/geometry/pose2d.h"
#include "splam_mm/core/memory/graph.h"

namespace splam_mm {
namespace core {

struct GlobalGuessStats {
  size_t known = 0;            // nodes given a current pose
  size_t from_map_poses = 0;   // placed by the stored relative pose to their tree parent
  size_t from_links = 0;       // placed by composing a link measurement
  size_t unreached = 0;        // not connected to any known node (left without a pose)
};

/** Poses for every node of `graph` connected to a node of `known` (current map-frame poses, e.g.
 *  the optimized local map). The others are placed along a shortest-path tree grown from the known
 *  nodes, where an edge between two unknown nodes of one map id that both have a stored map pose
 *  costs 1 and places the child by the stored relative pose, and any other edge costs 3 and
 *  composes its link transform. When `known` holds no node of the graph, the newest node seeds
 *  the tree at its stored map pose (identity if it has none). */
std::map<NodeId, Pose2D> assembleGlobalPoses(const GraphSnapshot& graph, const std::map<NodeId, Pose2D>& known,
                                             GlobalGuessStats* stats = nullptr);

}  // namespace core
}  // namespace splam_mm
