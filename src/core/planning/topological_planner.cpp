#include "splam_mm/core/planning/topological_planner.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <utility>

namespace splam_mm {
namespace core {

namespace {

// Directed traversals of the links, grouped by origin node (CSR layout, indices into `nodes`).
struct SearchGraph {
  std::vector<NodeId> ids;
  std::vector<Pose2D> poses;
  std::vector<int32_t> first_out;  // ids.size() + 1 offsets into the edge arrays
  std::vector<int32_t> head;       // node index the edge arrives at
  std::vector<double> heading;     // rad, NaN for a short segment
  std::vector<double> base_cost;   // reverse penalty + distance term
  std::vector<uint8_t> reverse;    // 1 if a neighbor link traversed backwards
};

struct DirectedEdge {
  int32_t from, to;
  bool reverse;
};

SearchGraph buildSearchGraph(const GraphSnapshot& graph, const std::map<NodeId, Pose2D>& poses,
                             const TopologicalPlannerConfig& config) {
  SearchGraph g;
  std::map<NodeId, int32_t> index;
  for (const auto& kv : graph.nodes) {
    auto it = poses.find(kv.first);
    if (it == poses.end() || !it->second.isFinite()) continue;
    index.emplace(kv.first, static_cast<int32_t>(g.ids.size()));
    g.ids.push_back(kv.first);
    g.poses.push_back(it->second);
  }
  std::vector<DirectedEdge> edges;
  edges.reserve(graph.links.size() * 2);
  for (const Link& l : graph.links) {
    auto a = index.find(l.from), b = index.find(l.to);
    if (a == index.end() || b == index.end() || a->second == b->second) continue;
    const bool mapped = l.type == LinkType::kNeighbor;
    edges.push_back({a->second, b->second, false});
    edges.push_back({b->second, a->second, mapped});
  }
  std::stable_sort(edges.begin(), edges.end(), [](const DirectedEdge& x, const DirectedEdge& y) {
    return x.from != y.from ? x.from < y.from : x.to < y.to;
  });
  g.first_out.assign(g.ids.size() + 1, 0);
  for (const DirectedEdge& e : edges) ++g.first_out[e.from + 1];
  for (size_t i = 0; i < g.ids.size(); ++i) g.first_out[i + 1] += g.first_out[i];
  for (const DirectedEdge& e : edges) {
    const Pose2D& p = g.poses[e.from];
    const Pose2D& q = g.poses[e.to];
    const double dx = q.x - p.x, dy = q.y - p.y, length = std::hypot(dx, dy);
    g.head.push_back(e.to);
    g.heading.push_back(length < config.min_segment_length ? std::nan("") : std::atan2(dy, dx));
    g.base_cost.push_back(config.distance_weight * length + (e.reverse ? config.reverse_penalty : 0.0));
    g.reverse.push_back(e.reverse ? 1 : 0);
  }
  return g;
}

struct SearchResult {
  int32_t goal_edge = -1;  // last edge of the best path; -1 if not reached
  std::vector<int32_t> pred;
  std::vector<double> cost;
};

// Dijkstra over edge states. A short segment inherits the heading of the state it was reached from.
SearchResult search(const SearchGraph& g, int32_t start, int32_t goal, double start_heading) {
  const size_t m = g.head.size();
  SearchResult r;
  r.pred.assign(m, -1);
  r.cost.assign(m, std::numeric_limits<double>::infinity());
  std::vector<double> state_heading(m, 0.0);
  std::vector<uint8_t> done(m, 0);
  using Item = std::pair<double, int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  auto relax = [&](int32_t node, double cost, double heading, int32_t pred) {
    for (int32_t e = g.first_out[node]; e < g.first_out[node + 1]; ++e) {
      if (done[e]) continue;
      const double h = std::isnan(g.heading[e]) ? heading : g.heading[e];
      const double c = cost + g.base_cost[e] + std::fabs(normalizeAngle(h - heading));
      if (c < r.cost[e]) {
        r.cost[e] = c;
        r.pred[e] = pred;
        state_heading[e] = h;
        open.emplace(c, e);
      }
    }
  };
  relax(start, 0.0, start_heading, -1);
  while (!open.empty()) {
    const auto [c, e] = open.top();
    open.pop();
    if (done[e] || c > r.cost[e]) continue;
    done[e] = 1;
    if (g.head[e] == goal) {
      r.goal_edge = e;
      break;
    }
    relax(g.head[e], c, state_heading[e], e);
  }
  return r;
}

}  // namespace

Status TopologicalPlannerConfig::validate() const {
  if (!(reverse_penalty >= 0.0 && std::isfinite(reverse_penalty))) {
    return Status(StatusCode::kInvalidArgument, "planner/reverse_penalty must be finite and >= 0");
  }
  if (!(distance_weight >= 0.0 && std::isfinite(distance_weight))) {
    return Status(StatusCode::kInvalidArgument, "planner/distance_weight must be finite and >= 0");
  }
  if (!(min_segment_length >= 0.0 && std::isfinite(min_segment_length))) {
    return Status(StatusCode::kInvalidArgument, "planner/min_segment_length must be finite and >= 0");
  }
  return Status::Ok();
}

Status resolveGoal(const GraphSnapshot& graph, const TopologicalGoal& goal, NodeId* id) {
  if (goal.id != kNoNode) {
    if (!graph.nodes.count(goal.id)) {
      return Status(StatusCode::kNotFound, "goal node " + std::to_string(goal.id) + " is not in the map");
    }
    *id = goal.id;
    return Status::Ok();
  }
  if (goal.label.empty()) return Status(StatusCode::kInvalidArgument, "goal has neither a node id nor a label");
  NodeId found = kNoNode;
  for (const auto& kv : graph.nodes) {
    if (kv.second.label == goal.label) found = kv.first;  // map order: the largest id wins
  }
  if (found == kNoNode) return Status(StatusCode::kNotFound, "no node is labeled \"" + goal.label + "\"");
  *id = found;
  return Status::Ok();
}

TopologicalPlanner::TopologicalPlanner(const TopologicalPlannerConfig& config) : config_(config) {}

Status TopologicalPlanner::plan(const GraphSnapshot& graph, const std::map<NodeId, Pose2D>& poses,
                                NodeId start, const TopologicalGoal& goal, TopologicalPath* path,
                                double start_heading) const {
  *path = TopologicalPath();
  Status st = config_.validate();
  if (!st.ok()) return st;
  if (graph.nodes.empty()) return Status(StatusCode::kInvalidArgument, "the map is empty");
  NodeId goal_id = kNoNode;
  st = resolveGoal(graph, goal, &goal_id);
  if (!st.ok()) return st;
  if (!graph.nodes.count(start)) {
    return Status(StatusCode::kNotFound, "start node " + std::to_string(start) + " is not in the map");
  }
  const SearchGraph g = buildSearchGraph(graph, poses, config_);
  auto find = [&](NodeId id) {
    auto it = std::lower_bound(g.ids.begin(), g.ids.end(), id);
    return it != g.ids.end() && *it == id ? static_cast<int32_t>(it - g.ids.begin()) : -1;
  };
  const int32_t s = find(start), t = find(goal_id);
  if (s < 0 || t < 0) {
    return Status(StatusCode::kInvalidArgument, "node " + std::to_string(s < 0 ? start : goal_id) +
                                                    " has no finite optimized pose");
  }
  if (s == t) {
    path->ids = {start};
    path->poses = {g.poses[s]};
    return Status::Ok();
  }
  const double h0 = std::isfinite(start_heading) ? start_heading : g.poses[s].theta;
  const SearchResult r = search(g, s, t, h0);
  if (r.goal_edge < 0) {
    return Status(StatusCode::kNotFound,
                  "goal node " + std::to_string(goal_id) + " (map " + std::to_string(graph.nodes.at(goal_id).map_id) +
                      ") is not connected to start node " + std::to_string(start) + " (map " +
                      std::to_string(graph.nodes.at(start).map_id) + ")");
  }
  std::vector<int32_t> nodes;
  for (int32_t e = r.goal_edge; e >= 0; e = r.pred[e]) {
    nodes.push_back(g.head[e]);
    path->reverse_links += g.reverse[e];
  }
  nodes.push_back(s);
  std::reverse(nodes.begin(), nodes.end());
  for (int32_t n : nodes) {
    path->ids.push_back(g.ids[n]);
    path->poses.push_back(g.poses[n]);
  }
  path->cost = r.cost[r.goal_edge];
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
