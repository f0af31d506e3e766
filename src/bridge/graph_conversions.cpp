#include "splam_mm/bridge/graph_conversions.h"

#include <cmath>

namespace splam_mm {
namespace bridge {
namespace {

geometry_msgs::Pose2D toPose2DMsg(const core::Pose2D& p) {
  geometry_msgs::Pose2D m;
  m.x = p.x;
  m.y = p.y;
  m.theta = p.theta;
  return m;
}

uint8_t toPlace(MemoryPlace p) {
  switch (p) {
    case MemoryPlace::kStm: return GraphNode::STM;
    case MemoryPlace::kWm: return GraphNode::WM;
    case MemoryPlace::kLtm: return GraphNode::LTM;
  }
  return GraphNode::LTM;
}

}  // namespace

GraphLink toMsg(const core::Link& link) {
  GraphLink m;
  m.from_id = link.from;
  m.to_id = link.to;
  m.type = static_cast<uint8_t>(link.type);
  m.transform = toPose2DMsg(link.transform);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m.information[r * 3 + c] = link.information(r, c);
  }
  return m;
}

bool fromMsg(const GraphLink& m, core::Link* link) {
  if (m.type >= core::kLinkTypeCount) return false;
  link->from = m.from_id;
  link->to = m.to_id;
  link->type = static_cast<core::LinkType>(m.type);
  link->transform = core::Pose2D(m.transform.x, m.transform.y, m.transform.theta);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) link->information(r, c) = m.information[r * 3 + c];
  }
  return link->transform.isFinite() && link->information.allFinite();
}

MapGraph toMsg(const core::GraphSnapshot& graph, const std::map<core::NodeId, core::Pose2D>& optimized,
               const std::map<core::NodeId, MemoryPlace>& place, core::NodeId root,
               const std::string& frame_id) {
  MapGraph msg;
  msg.header.frame_id = frame_id;
  msg.root_id = root;
  msg.nodes.reserve(graph.nodes.size());
  for (const auto& kv : graph.nodes) {
    const core::GraphNode& n = kv.second;
    GraphNode m;
    m.id = n.id;
    m.map_id = n.map_id;
    m.weight = n.weight;
    m.stamp = n.stamp;
    m.label = n.label;
    auto p = place.find(n.id);
    m.memory = toPlace(p == place.end() ? MemoryPlace::kLtm : p->second);
    m.odom_pose = toPose2DMsg(n.pose);
    auto o = optimized.find(n.id);
    m.pose = toPose2DMsg(o == optimized.end() ? n.pose : o->second);
    msg.nodes.push_back(m);
  }
  msg.links.reserve(graph.links.size());
  for (const core::Link& l : graph.links) msg.links.push_back(toMsg(l));
  return msg;
}

core::GraphSnapshot fromMsg(const MapGraph& msg, size_t* dropped_links) {
  core::GraphSnapshot g;
  for (const GraphNode& m : msg.nodes) {
    core::GraphNode n;
    n.id = m.id;
    n.map_id = m.map_id;
    n.weight = m.weight;
    n.stamp = m.stamp;
    n.label = m.label;
    n.pose = core::Pose2D(m.odom_pose.x, m.odom_pose.y, m.odom_pose.theta);
    g.nodes[n.id] = n;
  }
  size_t dropped = 0;
  for (const GraphLink& m : msg.links) {
    core::Link l;
    if (fromMsg(m, &l)) g.links.push_back(l); else ++dropped;
  }
  if (dropped_links) *dropped_links = dropped;
  return g;
}

}  // namespace bridge
}  // namespace splam_mm

namespace splam_mm {
namespace bridge {
namespace {

std_msgs::ColorRGBA rgba(float r, float g, float b) {
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = 1.0f;
  return c;
}

std_msgs::ColorRGBA linkColor(core::LinkType t) {
  switch (t) {
    case core::LinkType::kNeighbor: return rgba(0.12f, 0.47f, 0.71f);
    case core::LinkType::kNeighborMerged: return rgba(0.09f, 0.75f, 0.81f);
    case core::LinkType::kLoopClosure: return rgba(0.84f, 0.15f, 0.16f);
    case core::LinkType::kVisualProximity: return rgba(1.0f, 0.5f, 0.05f);
    case core::LinkType::kProximity: return rgba(0.17f, 0.63f, 0.17f);
    case core::LinkType::kTemporary: return rgba(0.5f, 0.5f, 0.5f);
  }
  return rgba(0, 0, 0);
}

geometry_msgs::Point point(const core::Pose2D& p) {
  geometry_msgs::Point q;
  q.x = p.x;
  q.y = p.y;
  return q;
}

}  // namespace

visualization_msgs::MarkerArray toMarkers(const core::GraphSnapshot& graph,
                                          const std::map<core::NodeId, core::Pose2D>& poses,
                                          const std::map<core::NodeId, MemoryPlace>& place,
                                          const std::string& frame_id) {
  visualization_msgs::Marker nodes, links;
  nodes.header.frame_id = links.header.frame_id = frame_id;
  nodes.ns = "nodes";
  links.ns = "links";
  nodes.type = visualization_msgs::Marker::SPHERE_LIST;
  links.type = visualization_msgs::Marker::LINE_LIST;
  nodes.action = links.action = visualization_msgs::Marker::ADD;
  nodes.pose.orientation.w = links.pose.orientation.w = 1.0;
  nodes.scale.x = nodes.scale.y = nodes.scale.z = 0.1;
  links.scale.x = 0.02;
  nodes.color = links.color = rgba(1, 1, 1);
  for (const auto& kv : graph.nodes) {
    auto p = poses.find(kv.first);
    if (p == poses.end()) continue;
    auto pl = place.find(kv.first);
    const MemoryPlace where = pl == place.end() ? MemoryPlace::kLtm : pl->second;
    nodes.points.push_back(point(p->second));
    nodes.colors.push_back(where == MemoryPlace::kStm ? rgba(1.0f, 0.6f, 0.0f)
                           : where == MemoryPlace::kWm ? rgba(0.2f, 0.8f, 0.2f) : rgba(0.6f, 0.6f, 0.6f));
  }
  for (const core::Link& l : graph.links) {
    auto a = poses.find(l.from), b = poses.find(l.to);
    if (a == poses.end() || b == poses.end()) continue;
    links.points.push_back(point(a->second));
    links.points.push_back(point(b->second));
    links.colors.push_back(linkColor(l.type));
    links.colors.push_back(linkColor(l.type));
  }
  visualization_msgs::MarkerArray out;
  out.markers = {nodes, links};
  return out;
}

}  // namespace bridge
}  // namespace splam_mm
