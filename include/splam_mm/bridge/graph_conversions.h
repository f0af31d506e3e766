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
