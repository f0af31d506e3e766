#include "splam_mm/core/planning/topological_planner.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <utility>

namespace splam_mm {
namespace core {

namespace {

// Directed traversals of the links, grouped by origin node (CSR layout, indices into `ids`).
// Floats keep the hot arrays small (12 + 16 bytes per traversal); costs add up in double.
struct Edge {
  int32_t head = 0;       // node index the edge arrives at
  float heading = 0.0f;   // rad, NaN for a short segment
  float base_cost = 0.0f; // reverse penalty + distance term
};

struct SearchGraph {
  std::vector<NodeId> ids;
  std::vector<Pose2D> poses;
  std::vector<int32_t> first_out;  // ids.size() + 1 offsets into `edges`
  std::vector<Edge> edges;
  std::vector<uint8_t> reverse;    // per edge: 1 if a neighbor link traversed backwards
};

// |a - b| wrapped to [0, pi] for a, b in [-pi, pi] (the hot loop: no fmod).
inline double turn(double a, double b) {
  const double d = std::fabs(a - b);
  return d > M_PI ? 2.0 * M_PI - d : d;
}

int32_t indexOf(const std::vector<NodeId>& ids, NodeId id) {
  auto it = std::lower_bound(ids.begin(), ids.end(), id);
  return it != ids.end() && *it == id ? static_cast<int32_t>(it - ids.begin()) : -1;
}

// Two passes over the links (count, then fill): out-edges of a node in link order, no sorting.
SearchGraph buildSearchGraph(const GraphSnapshot& graph, const std::map<NodeId, Pose2D>& poses,
                             const TopologicalPlannerConfig& config) {
  SearchGraph g;
  g.ids.reserve(graph.nodes.size());
  g.poses.reserve(graph.nodes.size());
  auto p = poses.begin();
  for (const auto& kv : graph.nodes) {  // both maps are sorted by id: merge
    while (p != poses.end() && p->first < kv.first) ++p;
    if (p == poses.end() || p->first != kv.first || !p->second.isFinite()) continue;
    g.ids.push_back(kv.first);
    g.poses.push_back(p->second);
  }
  // Node ids are increasing and mostly dense: a direct table when it is small, else binary search.
  std::vector<int32_t> dense;
  const NodeId min_id = g.ids.empty() ? 0 : g.ids.front();
  if (!g.ids.empty() && g.ids.back() - min_id < 4 * static_cast<NodeId>(g.ids.size()) + 1024) {
    dense.assign(static_cast<size_t>(g.ids.back() - min_id + 1), -1);
    for (size_t i = 0; i < g.ids.size(); ++i) dense[static_cast<size_t>(g.ids[i] - min_id)] = static_cast<int32_t>(i);
  }
  auto lookup = [&](NodeId id) {
    if (dense.empty()) return indexOf(g.ids, id);
    return id < min_id || id - min_id >= static_cast<NodeId>(dense.size()) ? -1 : dense[static_cast<size_t>(id - min_id)];
  };
  std::vector<std::pair<int32_t, int32_t>> ends(graph.links.size(), {-1, -1});
  g.first_out.assign(g.ids.size() + 1, 0);
  for (size_t i = 0; i < graph.links.size(); ++i) {
    const int32_t a = lookup(graph.links[i].from), b = lookup(graph.links[i].to);
    if (a < 0 || b < 0 || a == b) continue;
    ends[i] = {a, b};
    ++g.first_out[a + 1];
    ++g.first_out[b + 1];
  }
  for (size_t i = 0; i < g.ids.size(); ++i) g.first_out[i + 1] += g.first_out[i];
  const size_t m = static_cast<size_t>(g.first_out.back());
  g.edges.resize(m);
  g.reverse.resize(m);
  std::vector<int32_t> fill(g.first_out.begin(), g.first_out.end() - 1);
  auto add = [&](int32_t from, int32_t to, double heading, double length, bool reverse) {
    const int32_t i = fill[from]++;
    Edge& e = g.edges[i];
    e.head = to;
    e.heading = static_cast<float>(heading);
    e.base_cost = static_cast<float>(config.distance_weight * length + (reverse ? config.reverse_penalty : 0.0));
    g.reverse[i] = reverse ? 1 : 0;
  };
  for (size_t i = 0; i < graph.links.size(); ++i) {
    const auto [a, b] = ends[i];
    if (a < 0) continue;
    const double dx = g.poses[b].x - g.poses[a].x, dy = g.poses[b].y - g.poses[a].y, length = std::hypot(dx, dy);
    const bool short_segment = length < config.min_segment_length;
    const double h = short_segment ? std::nan("") : std::atan2(dy, dx);
    add(a, b, h, length, false);
    add(b, a, short_segment ? h : normalizeAngle(h + M_PI), length, graph.links[i].type == LinkType::kNeighbor);
  }
  return g;
}

struct State {
  double cost = std::numeric_limits<double>::infinity();
  float heading = 0.0f;  // rad, the direction of travel on arrival
  int32_t pred = -1;     // previous edge state, -1 at the start
};

struct SearchResult {
  int32_t goal_edge = -1;  // last edge of the best path; -1 if not reached
  std::vector<State> states;
  size_t expanded = 0;
};

// The states settled (expanded) at each node, a list through the edge states, for the dominance
// test: a state (c, h) at node v is dominated by a settled (c', h') at v when c' + turn(h', h) <= c,
// since by the triangle inequality of turn() every continuation costs at most as much from the
// settled one. The U-turn rule keeps this exact: the dominated state's U-turn back along the
// settled state's last edge is no cheaper than that state's predecessor going on directly
// (turn(a, b) + turn(a + pi, b) = pi). Neither expanded nor queued, dominated states cost nothing.
class SettledStates {
 public:
  SettledStates(size_t nodes, size_t edges) : first_(nodes, -1), next_(edges, -1) {}
  void add(int32_t node, int32_t edge) {
    next_[edge] = first_[node];
    first_[node] = edge;
  }
  bool dominated(int32_t node, double cost, double heading, const std::vector<State>& st) const {
    for (int32_t e = first_[node]; e >= 0; e = next_[e]) {
      if (st[e].cost + turn(st[e].heading, heading) <= cost) return true;
    }
    return false;
  }

 private:
  std::vector<int32_t> first_, next_;
};

// A* over edge states (a state = the edge just traversed). A short segment inherits the heading of
// the state it was reached from. Queue keys are floats (8-byte entries); the exact costs stay in
// `states`, and a state's first pop reads them.
SearchResult search(const SearchGraph& g, int32_t start, int32_t goal, double start_heading, double distance_weight) {
  SearchResult r;
  r.states.resize(g.edges.size());
  std::vector<uint8_t> done(g.edges.size(), 0);
  std::vector<State>& st = r.states;
  SettledStates settled(g.ids.size(), g.edges.size());
  // Heuristic: the distance term's lower bound (distance_weight * straight line to the goal), which
  // is consistent since every edge costs at least distance_weight * its length.
  std::vector<double> to_goal(g.ids.size());
  for (size_t i = 0; i < g.ids.size(); ++i) {
    to_goal[i] = distance_weight * std::hypot(g.poses[i].x - g.poses[goal].x, g.poses[i].y - g.poses[goal].y);
  }
  using Item = std::pair<float, int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  double best_goal = std::numeric_limits<double>::infinity();  // upper bound: prunes useless pushes
  // A U-turn back to the previous node never beats turning there, so it is not expanded.
  auto relax = [&](int32_t node, double cost, double heading, int32_t pred) {
    const int32_t back = pred >= 0 ? (st[pred].pred >= 0 ? g.edges[st[pred].pred].head : start) : -1;
    for (int32_t e = g.first_out[node]; e < g.first_out[node + 1]; ++e) {
      const Edge& edge = g.edges[e];
      State& s = st[e];
      if (done[e] || edge.head == back) continue;
      const double h = std::isnan(edge.heading) ? heading : edge.heading;
      const double c = cost + edge.base_cost + turn(h, heading);
      const double f = c + to_goal[edge.head];
      if (c < s.cost && f <= best_goal && !settled.dominated(edge.head, c, h, st)) {
        s.cost = c;
        s.pred = pred;
        s.heading = static_cast<float>(h);
        open.emplace(static_cast<float>(f), e);
        if (edge.head == goal) best_goal = std::min(best_goal, c);
      }
    }
  };
  relax(start, 0.0, start_heading, -1);
  while (!open.empty()) {
    const int32_t e = open.top().second;
    open.pop();
    if (done[e]) continue;
    done[e] = 1;
    const int32_t node = g.edges[e].head;
    if (node == goal) {
      r.goal_edge = e;
      ++r.expanded;
      break;
    }
    if (settled.dominated(node, st[e].cost, st[e].heading, st)) continue;
    settled.add(node, e);
    ++r.expanded;
    relax(node, st[e].cost, st[e].heading, e);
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
  const int32_t s = indexOf(g.ids, start), t = indexOf(g.ids, goal_id);
  if (s < 0 || t < 0) {
    return Status(StatusCode::kInvalidArgument, "node " + std::to_string(s < 0 ? start : goal_id) +
                                                    " has no finite optimized pose");
  }
  if (s == t) {
    path->ids = {start};
    path->poses = {g.poses[s]};
    return Status::Ok();
  }
  const double h0 = std::isfinite(start_heading) ? normalizeAngle(start_heading) : g.poses[s].theta;
  const SearchResult r = search(g, s, t, h0, config_.distance_weight);
  if (r.goal_edge < 0) {
    return Status(StatusCode::kNotFound,
                  "goal node " + std::to_string(goal_id) + " (map " + std::to_string(graph.nodes.at(goal_id).map_id) +
                      ") is not connected to start node " + std::to_string(start) + " (map " +
                      std::to_string(graph.nodes.at(start).map_id) + ")");
  }
  std::vector<int32_t> nodes;
  for (int32_t e = r.goal_edge; e >= 0; e = r.states[e].pred) {
    nodes.push_back(g.edges[e].head);
    path->reverse_links += g.reverse[e];
  }
  nodes.push_back(s);
  std::reverse(nodes.begin(), nodes.end());
  for (int32_t n : nodes) {
    path->ids.push_back(g.ids[n]);
    path->poses.push_back(g.poses[n]);
  }
  path->cost = r.states[r.goal_edge].cost;
  path->expanded_states = r.expanded;
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
