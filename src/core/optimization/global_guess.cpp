#include "splam_mm/core/optimization/global_guess.h"

#include <functional>
#include <queue>
#include <unordered_map>
#include <utility>
#include <vector>

namespace splam_mm {
namespace core {
namespace {

constexpr int kMapPoseCost = 1;
constexpr int kLinkCost = 3;

// The graph in index form: nodes in id order, adjacency in compressed rows.
struct Indexed {
  std::vector<const GraphNode*> nodes;
  std::unordered_map<NodeId, int> index;
  std::vector<int> row;                       // adjacency of node i: entries row[i] .. row[i + 1]
  std::vector<std::pair<int, size_t>> entry;  // (other node index, link index)
};

Indexed indexGraph(const GraphSnapshot& g) {
  Indexed x;
  x.nodes.reserve(g.nodes.size());
  x.index.reserve(g.nodes.size());
  for (const auto& kv : g.nodes) {
    x.index.emplace(kv.first, static_cast<int>(x.nodes.size()));
    x.nodes.push_back(&kv.second);
  }
  std::vector<std::pair<int, int>> ends(g.links.size(), {-1, -1});
  std::vector<int> degree(x.nodes.size() + 1, 0);
  for (size_t i = 0; i < g.links.size(); ++i) {
    auto a = x.index.find(g.links[i].from), b = x.index.find(g.links[i].to);
    if (a == x.index.end() || b == x.index.end()) continue;
    ends[i] = {a->second, b->second};
    ++degree[a->second];
    ++degree[b->second];
  }
  x.row.assign(x.nodes.size() + 1, 0);
  for (size_t i = 0; i < x.nodes.size(); ++i) x.row[i + 1] = x.row[i] + degree[i];
  x.entry.resize(x.row.back());
  std::vector<int> fill(x.row.begin(), x.row.end() - 1);
  for (size_t i = 0; i < ends.size(); ++i) {
    if (ends[i].first < 0) continue;
    x.entry[fill[ends[i].first]++] = {ends[i].second, i};
    x.entry[fill[ends[i].second]++] = {ends[i].first, i};
  }
  return x;
}

}  // namespace

std::map<NodeId, Pose2D> assembleGlobalPoses(const GraphSnapshot& graph, const std::map<NodeId, Pose2D>& known,
                                             GlobalGuessStats* stats) {
  GlobalGuessStats local;
  GlobalGuessStats& st = stats ? *stats : local;
  st = GlobalGuessStats();
  std::map<NodeId, Pose2D> out;
  if (graph.nodes.empty()) return out;
  const Indexed x = indexGraph(graph);
  const size_t n = x.nodes.size();
  constexpr int kUnplaced = -1;
  std::vector<int> cost(n, kUnplaced);
  std::vector<char> is_known(n, 0), via_map_pose(n, 0);
  std::vector<Pose2D> pose(n);
  using Entry = std::pair<int, int>;  // (cost, node index), smallest first
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  for (const auto& kv : known) {
    auto it = x.index.find(kv.first);
    if (it == x.index.end()) continue;
    is_known[it->second] = 1;
    pose[it->second] = kv.second;
    cost[it->second] = 0;
    queue.push({0, it->second});
    ++st.known;
  }
  if (st.known == 0) {  // nothing current: seed the newest node where it was stored
    const int newest = static_cast<int>(n) - 1;
    pose[newest] = x.nodes[newest]->has_map_pose ? x.nodes[newest]->map_pose : Pose2D();
    cost[newest] = 0;
    queue.push({0, newest});
  }
  while (!queue.empty()) {
    const Entry e = queue.top();
    queue.pop();
    if (e.first != cost[e.second]) continue;  // stale entry: settled with a smaller cost
    const int u = e.second;
    const GraphNode& gu = *x.nodes[u];
    for (int k = x.row[u]; k < x.row[u + 1]; ++k) {
      const int v = x.entry[k].first;
      if (is_known[v]) continue;
      const GraphNode& gv = *x.nodes[v];
      const bool by_map_pose = !is_known[u] && gu.has_map_pose && gv.has_map_pose && gu.map_id == gv.map_id;
      const int c = e.first + (by_map_pose ? kMapPoseCost : kLinkCost);
      if (cost[v] != kUnplaced && cost[v] <= c) continue;
      cost[v] = c;
      const Link& l = graph.links[x.entry[k].second];
      const Pose2D rel = by_map_pose ? gu.map_pose.inverse() * gv.map_pose
                                     : (l.from == gu.id ? l.transform : l.transform.inverse());
      pose[v] = pose[u] * rel;  // u is settled: its pose is final
      via_map_pose[v] = by_map_pose;
      queue.push({c, v});
    }
  }
  auto hint = out.end();
  for (size_t i = 0; i < n; ++i) {
    if (cost[i] == kUnplaced) {
      ++st.unreached;
      continue;
    }
    hint = out.emplace_hint(hint, x.nodes[i]->id, pose[i]);
    if (!is_known[i] && cost[i] > 0) ++(via_map_pose[i] ? st.from_map_poses : st.from_links);
  }
  return out;
}

}  // namespace core
}  // namespace splam_mm
