// Graph snapshots: the graph part of the map (no sensor data), as the planners and the optimizer
// see it. Used for the local map (WM) and the global map (WM + LTM).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "splam_mm/core/memory/link.h"

namespace splam_mm {
namespace core {

struct GraphNode {
  NodeId id = kNoNode;
  MapId map_id = 0;
  int32_t weight = 0;
  double stamp = 0.0;  // s
  std::string label;
  Pose2D pose;  // odometry pose in its session's odom frame (m, rad)
  /** Last optimized pose in the map frame (m, rad), as the local map had it when the node left
   *  WM (or when the map was closed); `has_map_pose` false for nodes never stored with one. */
  bool has_map_pose = false;
  Pose2D map_pose;
};

struct GraphSnapshot {
  std::map<NodeId, GraphNode> nodes;
  /** Each link once, in the direction it was created. */
  std::vector<Link> links;

  /** Adjacency: for each node, the indices into `links` of the links touching it. */
  std::map<NodeId, std::vector<size_t>> adjacency() const;
  /** The connected component containing `root` (nodes and the links between them). */
  GraphSnapshot componentOf(NodeId root) const;
  /** The same in place: drops every node and link outside the component of `root` (no copy). */
  void keepComponentOf(NodeId root);
};

}  // namespace core
}  // namespace splam_mm
