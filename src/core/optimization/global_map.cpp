#include "splam_mm/core/optimization/global_map.h"

#include <algorithm>
#include <cmath>

namespace splam_mm {
namespace core {
namespace {

constexpr double kHeadingWeight = 1.0;  // m^2: a 1 rad heading difference weighs as 1 m

// (cached, reference) pose pairs of the nodes in both maps.
std::vector<std::pair<Pose2D, Pose2D>> commonPairs(const std::map<NodeId, Pose2D>& cached,
                                                   const std::map<NodeId, Pose2D>& reference) {
  std::vector<std::pair<Pose2D, Pose2D>> pairs;
  for (const auto& kv : reference) {
    auto c = cached.find(kv.first);
    if (c != cached.end()) pairs.emplace_back(c->second, kv.second);
  }
  return pairs;
}

// The pairs of the newest `count` nodes in both: the LTM nodes nearest to the local map in time,
// whose assembled poses are the fewest stored relative poses away from it.
std::vector<std::pair<Pose2D, Pose2D>> newestCommonPairs(const std::map<NodeId, Pose2D>& cached,
                                                         const std::map<NodeId, Pose2D>& assembled, size_t count) {
  std::vector<std::pair<Pose2D, Pose2D>> pairs;
  for (auto it = assembled.rbegin(); it != assembled.rend() && pairs.size() < count; ++it) {
    auto c = cached.find(it->first);
    if (c != cached.end()) pairs.emplace_back(c->second, it->second);
  }
  return pairs;
}

}  // namespace

Status optimizeGlobalMap(const GlobalMapSnapshot& snapshot, const OptimizerConfig& optimizer,
                         OptimizerBackend backend, std::map<NodeId, Pose2D>* poses,
                         const std::map<NodeId, Pose2D>* previous, const std::set<LinkKey>* leave_out,
                         std::set<LinkKey>* rejected) {
  GlobalWarmStart warm;
  warm.poses = previous;
  warm.leave_out = leave_out;
  warm.poses_are_optimum = previous != nullptr;  // the caller's earlier result
  GlobalMapResult r;
  poses->clear();
  if (rejected) rejected->clear();
  const Status s = optimizeGlobalMap(snapshot, optimizer, backend, warm, &r);
  if (!s.ok()) return s;
  *poses = std::move(r.poses);
  if (rejected) *rejected = std::move(r.rejected);
  return Status::Ok();
}

namespace {

// The graph's links minus warm.leave_out (those go to *rejected), and per kept link NaN, or for a
// link the earlier result trusts, its chi2 at the guess (g's poses: the earlier optimum).
std::vector<double> applyWarmStart(const GlobalWarmStart& warm, PoseGraph2D* g, std::set<LinkKey>* rejected) {
  if (warm.leave_out && !warm.leave_out->empty()) {
    auto kept = std::remove_if(g->links.begin(), g->links.end(), [&](const Link& l) {
      if (!warm.leave_out->count(LinkKey::of(l))) return false;
      rejected->insert(LinkKey::of(l));
      return true;
    });
    g->links.erase(kept, g->links.end());
  }
  std::vector<double> trusted(g->links.size(), NAN);
  for (size_t i = 0; i < g->links.size(); ++i) {
    const Link& l = g->links[i];
    const bool stored = warm.checked_through != kNoNode && l.from <= warm.checked_through && l.to <= warm.checked_through;
    if (!stored && !(warm.kept && std::binary_search(warm.kept->begin(), warm.kept->end(), LinkKey::of(l)))) continue;
    auto a = g->poses.find(l.from), b = g->poses.find(l.to);
    if (a != g->poses.end() && b != g->poses.end()) trusted[i] = edgeCost(l, a->second, b->second, Objective::kChi2);
  }
  return trusted;
}

}  // namespace

Status optimizeGlobalMap(const GlobalMapSnapshot& snapshot, const OptimizerConfig& optimizer,
                         OptimizerBackend backend, const GlobalWarmStart& warm, GlobalMapResult* result) {
  *result = GlobalMapResult();
  if (snapshot.graph.nodes.empty()) return Status::Ok();
  PoseGraph2D g = PoseGraph2D::fromSnapshot(snapshot.graph);
  CombineStats combined;
  const std::map<NodeId, Pose2D> guess_poses =
      warm.poses ? combineGlobalMap(*warm.poses, snapshot, &combined) : std::map<NodeId, Pose2D>();
  const std::map<NodeId, Pose2D>& guess = warm.poses ? guess_poses : snapshot.assembled;
  for (auto& kv : g.poses) {
    auto p = guess.find(kv.first);
    if (p != guess.end()) kv.second = p->second;
  }
  std::set<LinkKey> rejected;
  const std::vector<double> trusted = applyWarmStart(warm, &g, &rejected);
  OptimizerConfig cfg = optimizer;
  cfg.backend = backend;
  cfg.toro_init = TreeInitialization::kGiven;  // the assembled or warm guess
  cfg.exact_from_given = warm.poses_are_optimum && combined.from_cache > 0;  // an earlier optimum (else chordal)
  // The local map applied the safety check to the links of its cycles, but a proximity link to a
  // node back from LTM (proximity/retrieve_from_ltm) closes its cycle through LTM: only the global
  // map sees it, so the check (optimizer/max_link_chi2) applies here too, to the untrusted links.
  OptimizationResult r;
  const NodeId root = snapshot.graph.nodes.rbegin()->first;
  Status s = GraphOptimizer(cfg).optimize(g, root, &r, &trusted);
  if (!s.ok()) return s;
  for (const RejectedLink& l : r.rejected) rejected.insert(LinkKey::of(l.link));
  result->kept.reserve(r.kept_links.size());
  for (const Link& l : r.kept_links) result->kept.push_back(LinkKey::of(l));
  std::sort(result->kept.begin(), result->kept.end());
  result->checked_links =
      static_cast<size_t>(std::count_if(trusted.begin(), trusted.end(), [](double b) { return std::isnan(b); }));
  result->poses = std::move(r.poses);
  result->rejected = std::move(rejected);
  result->newest = root;
  result->whole_graph = r.optimized.size() == snapshot.graph.nodes.size();
  result->runs = r.runs;
  return Status::Ok();
}

bool fitRigid2D(const std::vector<std::pair<Pose2D, Pose2D>>& pairs, double heading_weight, Pose2D* t) {
  if (pairs.empty()) return false;
  const double n = static_cast<double>(pairs.size());
  double ax = 0, ay = 0, bx = 0, by = 0;
  for (const auto& p : pairs) {
    ax += p.first.x, ay += p.first.y, bx += p.second.x, by += p.second.y;
  }
  ax /= n, ay /= n, bx /= n, by /= n;
  double dot = 0, cross = 0;  // of the centred positions, plus the heading terms
  for (const auto& p : pairs) {
    const double px = p.first.x - ax, py = p.first.y - ay, qx = p.second.x - bx, qy = p.second.y - by;
    const double d = p.second.theta - p.first.theta;
    dot += px * qx + py * qy + heading_weight * std::cos(d);
    cross += px * qy - py * qx + heading_weight * std::sin(d);
  }
  const double theta = std::atan2(cross, dot);
  const double c = std::cos(theta), s = std::sin(theta);
  *t = Pose2D(bx - (c * ax - s * ay), by - (s * ax + c * ay), theta);
  return true;
}

std::map<NodeId, Pose2D> combineGlobalMap(const std::map<NodeId, Pose2D>& cached, const GlobalMapSnapshot& snapshot,
                                          CombineStats* stats) {
  CombineStats local;
  CombineStats& st = stats ? *stats : local;
  st = CombineStats();
  std::vector<std::pair<Pose2D, Pose2D>> pairs = commonPairs(cached, snapshot.current);
  st.on_local_map = !pairs.empty();
  if (pairs.empty()) {
    pairs = newestCommonPairs(cached, snapshot.assembled, std::max<size_t>(1, snapshot.current.size()));
  }
  st.anchors = pairs.size();
  if (!fitRigid2D(pairs, kHeadingWeight, &st.anchor)) {
    st.from_snapshot = snapshot.assembled.size();
    return snapshot.assembled;
  }
  std::map<NodeId, Pose2D> out;
  auto hint = out.end();
  for (const auto& kv : snapshot.assembled) {
    auto c = cached.find(kv.first);
    if (c != cached.end()) {
      hint = out.emplace_hint(hint, kv.first, st.anchor * c->second);
      ++st.from_cache;
    } else {
      hint = out.emplace_hint(hint, kv.first, kv.second);
      ++st.from_snapshot;
    }
  }
  return out;
}

}  // namespace core
}  // namespace splam_mm
