// The map frame of the local map's optimization (Engine::optimizeLocalMap; issue 16). The optimizer
// holds the newest node fixed (DESIGN.md), so each correction moves the past. The map frame must
// not move with it: map poses are stored with nodes as they leave WM at different times and are
// read back (retrieval, proximity from LTM, the global map's guess) as poses of one frame. A frame
// that followed each correction put session 1's nodes, retrieved and stored again in later
// sessions (whose local maps start in the new session's frame), metres from their neighbours in
// the long-term run. So the result is expressed in the frame of the oldest map in the local map:
// the oldest of its nodes optimized in the last iteration keeps that pose; when that map has just
// come back from LTM (a session's first loop closure to an older map), the oldest of its nodes
// goes to its stored map pose, which brings the new session into the older map's frame. The
// correction moves the robot (map_to_odom), not the map.
#pragma once

#include <map>
#include <set>

#include "splam_mm/core/memory/link.h"

namespace splam_mm {
namespace core {

/** What the frame rule needs of a node of the optimization. */
struct FrameNode {
  MapId map_id = 0;
  bool has_map_pose = false;
  /** Its pose after the last optimization, or the one stored with it in LTM if it just came back. */
  Pose2D map_pose;
};

/** The transform F to apply to every optimized pose (F * pose): `optimized` holds the result's
 *  poses (the newest node's fixed), `nodes` the same ids' FrameNode, `last_optimized` the ids of
 *  the previous optimization. Identity when no node of the result but the newest has a map pose. */
inline Pose2D stableMapFrame(const std::map<NodeId, Pose2D>& optimized, const std::map<NodeId, FrameNode>& nodes,
                             const std::set<NodeId>& last_optimized, NodeId newest) {
  MapId oldest_map = -1;
  for (const auto& kv : nodes) {
    if (kv.first != newest && kv.second.has_map_pose && (oldest_map < 0 || kv.second.map_id < oldest_map))
      oldest_map = kv.second.map_id;
  }
  for (int pass = 0; pass < 2 && oldest_map >= 0; ++pass) {
    for (const auto& kv : nodes) {  // ascending ids: the oldest first
      const auto after = optimized.find(kv.first);
      if (kv.first == newest || !kv.second.has_map_pose || kv.second.map_id != oldest_map ||
          after == optimized.end() || (pass == 0 && !last_optimized.count(kv.first)))
        continue;
      return kv.second.map_pose * after->second.inverse();
    }
  }
  return Pose2D();
}

}  // namespace core
}  // namespace splam_mm
