#include "splam_mm/core/memory/graph.h"

#include <algorithm>
#include <unordered_map>

namespace splam_mm {
namespace core {

std::map<NodeId, std::vector<size_t>> GraphSnapshot::adjacency() const {
  std::map<NodeId, std::vector<size_t>> adj;
  for (size_t i = 0; i < links.size(); ++i) {
    adj[links[i].from].push_back(i);
    adj[links[i].to].push_back(i);
  }
  return adj;
}

namespace {

/** Marks, per link, whether it lies in the component of `root` (false for dangling links). */
std::vector<char> componentLinks(const std::map<NodeId, GraphNode>& nodes,
                                 const std::vector<Link>& links, NodeId root,
                                 std::vector<char>* node_seen, std::vector<NodeId>* ids) {
  // Dense indices (nodes are in id order) and a CSR adjacency: this runs on every global map.
  ids->clear();
  ids->reserve(nodes.size());
  for (const auto& kv : nodes) ids->push_back(kv.first);
  const auto index = [ids](NodeId id) -> int64_t {
    auto it = std::lower_bound(ids->begin(), ids->end(), id);
    return it != ids->end() && *it == id ? it - ids->begin() : -1;
  };
  std::vector<std::pair<int64_t, int64_t>> ends(links.size());
  std::vector<size_t> degree(ids->size() + 1, 0);
  for (size_t i = 0; i < links.size(); ++i) {
    ends[i] = {index(links[i].from), index(links[i].to)};
    if (ends[i].first < 0 || ends[i].second < 0) continue;
    ++degree[ends[i].first + 1];
    ++degree[ends[i].second + 1];
  }
  for (size_t k = 1; k < degree.size(); ++k) degree[k] += degree[k - 1];
  std::vector<size_t> fill(degree.begin(), degree.end() - 1), adj(degree.back());
  for (size_t i = 0; i < links.size(); ++i) {
    if (ends[i].first < 0 || ends[i].second < 0) continue;
    adj[fill[ends[i].first]++] = i;
    adj[fill[ends[i].second]++] = i;
  }
  std::vector<char>& seen = *node_seen;
  seen.assign(ids->size(), 0);
  std::vector<int64_t> stack{index(root)};
  seen[stack.back()] = 1;
  while (!stack.empty()) {
    const int64_t v = stack.back();
    stack.pop_back();
    for (size_t k = degree[v]; k < degree[v + 1]; ++k) {
      const auto& e = ends[adj[k]];
      const int64_t w = e.first == v ? e.second : e.first;
      if (!seen[w]) {
        seen[w] = 1;
        stack.push_back(w);
      }
    }
  }
  std::vector<char> keep(links.size(), 0);
  for (size_t i = 0; i < links.size(); ++i) {
    keep[i] = ends[i].first >= 0 && ends[i].second >= 0 && seen[ends[i].first];
  }
  return keep;
}

}  // namespace

GraphSnapshot GraphSnapshot::componentOf(NodeId root) const {
  GraphSnapshot out;
  if (!nodes.count(root)) return out;
  std::vector<char> seen;
  std::vector<NodeId> ids;
  const std::vector<char> keep = componentLinks(nodes, links, root, &seen, &ids);
  auto hint = out.nodes.end();
  size_t k = 0;
  for (const auto& kv : nodes) {
    if (seen[k++]) hint = out.nodes.emplace_hint(hint, kv.first, kv.second);
  }
  for (size_t i = 0; i < links.size(); ++i) {
    if (keep[i]) out.links.push_back(links[i]);
  }
  return out;
}

void GraphSnapshot::keepComponentOf(NodeId root) {
  if (!nodes.count(root)) {
    nodes.clear();
    links.clear();
    return;
  }
  std::vector<char> seen;
  std::vector<NodeId> ids;
  const std::vector<char> keep = componentLinks(nodes, links, root, &seen, &ids);
  size_t k = 0;
  for (auto it = nodes.begin(); it != nodes.end(); ++k) it = seen[k] ? std::next(it) : nodes.erase(it);
  size_t out = 0;
  for (size_t i = 0; i < links.size(); ++i) {
    if (keep[i]) {
      if (out != i) links[out] = links[i];
      ++out;
    }
  }
  links.resize(out);
}

}  // namespace core
}  // namespace splam_mm
