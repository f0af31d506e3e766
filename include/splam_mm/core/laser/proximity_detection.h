// Proximity detection (DESIGN.md §1 step 5): links the new node to nearby nodes of the local map
// that appearance loop closure did not link, by visual registration or by laser ICP.
//
// 1. Candidates: local-map nodes within R (`proximity/radius`) of the new node's pose, STM nodes
//    and the new node excluded.
// 2. Groups: candidates connected by neighbor links (neighbor, neighbor_merged) between candidates.
// 3. A group counts only if its nearest node is within L (`proximity/close_radius`), and is skipped
//    if one of its nodes already has a loop_closure / visual_proximity / proximity link with the
//    new node.
// 4. Visual proximity first: the caller's visual registration against the nearest node; if it
//    returns a link, it becomes a visual_proximity link.
// 5. Otherwise the group's scans are merged in the nearest node's frame, keeping one node per
//    L-radius cluster (the most recent, i.e. the largest id, wins), and registered by ICP against
//    the new scan from the graph's guess; an accepted ICP gives a proximity link. With
//    `correlative.mode` 1, a group whose ICP is not accepted gets a second chance: a correlative
//    search (CorrelativeMatcher, +- window around the guess) then ICP from its best pose; with
//    mode 2 every group is initialized that way.
// 6. Verification: an accepted ICP whose translation is poorly constrained (IcpResult::
//    translation_constraint below `verify_max_translation_constraint`: a corridor) and that moved
//    farther than `correlative.ambiguity_radius` from the pose it started from (the graph's guess,
//    or the correlative pose) is kept only if a correlative search centred on its pose (+- verify
//    window) finds that pose to be the unique peak: the best translation within the ambiguity
//    radius of it and nothing farther scoring above `correlative.max_ambiguity` of the best.
//    Otherwise it counts as not accepted (mode 1 then tries the correlative search). Along a
//    corridor the scans cannot move the guess: a far correction there is ICP sliding (git history of README.md).
// The information of a proximity link is the proximity ICP's (`icp.information_scale` calibrates it).
// Links go from the new node to the group's nearest node (transform: pose of the nearest node in
// the new node's frame). Plain data in, proposed links out: nothing is modified.
#pragma once

#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/laser/correlative_matcher.h"
#include "splam_mm/core/laser/icp2d.h"
#include "splam_mm/core/memory/link.h"
#include "splam_mm/core/memory/node.h"

namespace splam_mm {
namespace core {

struct ProximityConfig {
  /** R (`proximity/radius`, m). */
  double radius = 4.0;
  /** L (`proximity/close_radius`, m). */
  double close_radius = 0.5;
  /** ICP of the merged scans against the new scan (C and the ICP parameters). */
  IcpConfig icp;
  /** Capture-range search for the proximity ICP (`proximity/correlative/...`). */
  CorrelativeConfig correlative;
  /** `proximity/correlative/icp_initial_distance` (m): initial matching distance of the ICP that
   *  refines the correlative pose (it is within a grid cell or two of the optimum). */
  double correlative_icp_initial_distance = 0.3;
  /** `proximity/correlative/max_searches`: correlative searches per new node at most (nearest
   *  groups first; each costs ~10-40 ms). */
  int correlative_max_searches = 1;
  /** `proximity/verify/max_translation_constraint`: accepted proximity ICPs below this translation
   *  constraint (0..0.5, IcpResult) are verified by the correlative ambiguity test (0 disables). */
  double verify_max_translation_constraint = 0.3;
  /** `proximity/verify/window_translation` (m) and `window_rotation` (rad): +- window of that
   *  search around the ICP pose (~1-3 ms per verification on the CARMEN logs). */
  double verify_window_translation = 1.0;
  double verify_window_rotation = 0.035;

  Status validate() const;
};

struct ProximityInput {
  NodeId new_id = kNoNode;
  Pose2D new_pose;                    // in the frame of `poses` (the optimized local map)
  LaserScan2D new_scan;
  std::map<NodeId, Pose2D> poses;     // local-map node poses (the new node may be included)
  std::vector<Link> links;            // local-map links, each once
  std::set<NodeId> stm;               // short-term memory ids: never candidates
};

/** Scan of a node (nullptr when it has none). */
using ScanProvider = std::function<const LaserScan2D*(NodeId)>;
/** Visual registration of the new node against `candidate`: true and `link` (from new_id to
 *  candidate) on success. May be empty (no camera). */
using VisualRegistration = std::function<bool(NodeId new_id, NodeId candidate, Link* link)>;

struct ProximityGroup {
  std::vector<NodeId> nodes;  // sorted ids
  NodeId nearest = kNoNode;
  double distance = 0.0;      // m, of the nearest node
};

struct ProximityResult {
  std::vector<Link> links;                 // proposed links (from the new node)
  std::vector<ProximityGroup> groups;      // every group within R
  int too_far = 0;                         // groups whose nearest node is beyond L
  int already_linked = 0;
  int icp_rejected = 0;
  int correlative_links = 0;               // links whose ICP started from the correlative pose
  int ambiguous = 0;                       // accepted ICPs refused by the verification (step 6)
  std::vector<std::string> rejections;     // why ICP links were not proposed
};

/** Steps 1-2: the groups of candidates within R, nearest first. */
std::vector<ProximityGroup> proximityGroups(const ProximityInput& input, const ProximityConfig& config);

/** Merged points (in `frame`'s base frame) of the group's nodes, one per L-radius cluster
 *  (close_radius < 0: every node with a scan). */
LaserScan2D mergeGroupScans(const std::vector<NodeId>& nodes, NodeId frame, const std::map<NodeId, Pose2D>& poses,
                            double close_radius, const ScanProvider& scans);

/** Scan-to-local-map registration: `scan` against the scans of `nodes` (at `poses`, merged in
 *  `frame`'s base frame, every node kept) by `icp` from `guess` (pose of the scan's base in `frame`).
 *  The engine's neighbor links with `icp/neighbor_map_nodes` > 0. */
Status alignToLocalMap(const Icp2D& icp, const std::vector<NodeId>& nodes, NodeId frame,
                       const std::map<NodeId, Pose2D>& poses, const ScanProvider& scans, const LaserScan2D& scan,
                       const Pose2D& guess, IcpResult* result);

Status detectProximity(const ProximityInput& input, const ProximityConfig& config, const ScanProvider& scans,
                       const VisualRegistration& visual, ProximityResult* result);

}  // namespace core
}  // namespace splam_mm
