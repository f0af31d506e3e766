// Pure decision functions of the memory, each tested on its own: which WM nodes go to LTM
// (Heuristic 1), which planned-path nodes are immunized (Heuristic 2), which LTM nodes come back.
#pragma once

#include <functional>
#include <set>
#include <vector>

#include "splam_mm/core/geometry/pose2d.h"
#include "splam_mm/core/memory/link.h"

namespace splam_mm {
namespace core {

struct TransferCandidate {
  NodeId id = kNoNode;
  int32_t weight = 0;
};

/** How many WM nodes to transfer after an iteration that took `iteration_time` (s) with limit
 *  `time_limit` (s), of which `fixed_time` (s) does not depend on WM size (feature extraction,
 *  neighbor ICP): the share of WM proportional to the overshoot of the WM-dependent time, assuming
 *  it grows linearly with WM size, plus the nodes retrieved this iteration so that retrieval cannot
 *  grow WM; at least one. When even an empty WM could not bring the iteration under T (the fixed
 *  time alone is too long), only retrieved + 1: WM then stays at its size instead of collapsing.
 *  0 when under the limit or when the limit is disabled (0). */
size_t transferCount(size_t wm_size, double iteration_time, double time_limit, size_t retrieved,
                     double fixed_time = 0.0);
/** TransferRule::kReference (RTAB-Map's Memory::forget()): after an iteration over `time_limit`
 *  (s), the `entered` nodes that entered WM in it (from STM, retrieved) plus one, at most WM; 0
 *  when under the limit or when the limit is disabled (0). */
size_t referenceTransferCount(size_t wm_size, double iteration_time, double time_limit, size_t entered);

/** Heuristic 1: lowest weight first, oldest (smallest id) first among equal weights, skipping the
 *  protected ids; at most `count`. */
std::vector<NodeId> selectNodesToTransfer(std::vector<TransferCandidate> candidates,
                                          const std::set<NodeId>& protected_ids, size_t count);

struct PathNode {
  NodeId id = kNoNode;
  Pose2D pose;  // in the same frame as the robot pose given with it
};

/** Heuristic 2: the upcoming path nodes (in path order) within `radius` of the robot, at most
 *  floor(ratio * wm_size). */
std::vector<NodeId> selectImmunizedPathNodes(const std::vector<PathNode>& upcoming,
                                             const Pose2D& robot, double radius, double ratio,
                                             size_t wm_size);

/** Retrieval: first the requested ids that are in LTM (path nodes), then LTM nodes nearest in the
 *  graph to `hypothesis` (breadth first over RAM nodes), then the `nearby` ids in LTM (nodes near
 *  the robot's pose, nearest first), at most `max_count` in all, each once. `in_ltm(id)` says
 *  whether a node is in LTM; `neighbors(id)` gives the link ends of a RAM node. */
std::vector<NodeId> selectNodesToRetrieve(
    const std::vector<NodeId>& requested, NodeId hypothesis, size_t max_count,
    const std::function<bool(NodeId)>& in_ltm,
    const std::function<std::vector<NodeId>(NodeId)>& neighbors, const std::vector<NodeId>& nearby = {});

}  // namespace core
}  // namespace splam_mm
