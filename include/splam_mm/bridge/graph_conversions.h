// Pure conversions between the core's graph types and splam_mm messages (no node handle needed).
#pragma once

#include <map>

#include <splam_mm/MapGraph.h>

#include "splam_mm/core/memory/graph.h"

namespace splam_mm {
namespace bridge {

enum class MemoryPlace { kStm, kWm, kLtm };

/** Graph -> message. `optimized` gives map-frame poses (absent ids keep their odometry pose);
 *  `place` says where each node lives (absent ids: LTM). */
MapGraph toMsg(const core::GraphSnapshot& graph, const std::map<core::NodeId, core::Pose2D>& optimized,
               const std::map<core::NodeId, MemoryPlace>& place, core::NodeId root,
               const std::string& frame_id);

/** Message -> graph (odometry poses). Links with a non-finite field are dropped and counted. */
core::GraphSnapshot fromMsg(const MapGraph& msg, size_t* dropped_links = nullptr);

GraphLink toMsg(const core::Link& link);
bool fromMsg(const GraphLink& msg, core::Link* link);

}  // namespace bridge
}  // namespace splam_mm

#include <visualization_msgs/MarkerArray.h>

namespace splam_mm {
namespace bridge {

/** rviz markers of a graph at the given map-frame poses (nodes without one are skipped): namespace
 *  "nodes" (a sphere list, STM orange, WM green, LTM grey) and "links" (a line list coloured by
 *  link type: neighbor blue, merged cyan, loop closure red, visual proximity orange, proximity
 *  green, temporary grey). Units: metres, in `frame_id`. */
visualization_msgs::MarkerArray toMarkers(const core::GraphSnapshot& graph,
                                          const std::map<core::NodeId, core::Pose2D>& poses,
                                          const std::map<core::NodeId, MemoryPlace>& place,
                                          const std::string& frame_id);

}  // namespace bridge
}  // namespace splam_mm
