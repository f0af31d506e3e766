// The background global-map optimization's pure parts (issue 16): optimizeGlobalMap on a snapshot,
// fitRigid2D, and combineGlobalMap of a cached optimization with a newer snapshot. Expected values
// come from the construction (a known rigid transform applied to known poses) or by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "splam_mm/core/geometry/trajectory.h"
#include "splam_mm/core/optimization/global_guess.h"
#include "splam_mm/core/optimization/global_map.h"

namespace splam_mm {
namespace core {
namespace {

void expectPose(const Pose2D& p, const Pose2D& q, double tol, const std::string& what) {
  EXPECT_NEAR(p.x, q.x, tol) << what;
  EXPECT_NEAR(p.y, q.y, tol) << what;
  EXPECT_NEAR(normalizeAngle(p.theta - q.theta), 0.0, tol) << what;
}

GraphNode node(NodeId id) {
  GraphNode n;
  n.id = id;
  n.map_id = 1;
  return n;
}

// A 4 m square, 4 nodes a side (1 m apart, turning 90 degrees at each corner node): truth pose of
// node i (1..16). The odometry links between consecutive nodes drift by 0.05 m and 0.03 rad each,
// and a loop closure links node 16 back to node 1 with the true relative pose.
Pose2D squareTruth(NodeId i) {
  const int side = static_cast<int>((i - 1) / 4), k = static_cast<int>((i - 1) % 4);
  const Pose2D corner[4] = {Pose2D(0, 0, 0), Pose2D(4, 0, M_PI / 2), Pose2D(4, 4, M_PI), Pose2D(0, 4, -M_PI / 2)};
  return corner[side] * Pose2D(k, 0, 0);
}

GraphSnapshot squareLoop(NodeId last) {
  GraphSnapshot g;
  const Pose2D drift(0.05, 0.0, 0.03);
  for (NodeId i = 1; i <= last; ++i) {
    g.nodes[i] = node(i);
    if (i > 1) {
      g.links.emplace_back(i - 1, i, LinkType::kNeighbor, squareTruth(i - 1).inverse() * squareTruth(i) * drift);
    }
  }
  if (last >= 16) g.links.emplace_back(16, 1, LinkType::kLoopClosure, squareTruth(16).inverse() * squareTruth(1));
  return g;
}

// The snapshot of `graph` whose local map is `current` (map-frame poses), assembled as the engine does.
GlobalMapSnapshot snapshotOf(const GraphSnapshot& graph, const std::map<NodeId, Pose2D>& current) {
  GlobalMapSnapshot s;
  s.graph = graph;
  s.current = current;
  s.assembled = assembleGlobalPoses(graph, current);
  return s;
}

// The square's newest 4 nodes as the local map, at their odometry-chained poses from node 1 at the origin.
GlobalMapSnapshot squareSnapshot() {
  const GraphSnapshot g = squareLoop(16);
  std::map<NodeId, Pose2D> chained{{1, Pose2D()}};
  for (NodeId i = 2; i <= 16; ++i) chained[i] = chained[i - 1] * g.links[i - 2].transform;
  std::map<NodeId, Pose2D> current;
  for (NodeId i = 13; i <= 16; ++i) current[i] = chained[i];
  return snapshotOf(g, current);
}

// The largest position residual of a link (m): how far `to` is from where `from` and the link put it.
double maxLinkMiss(const GraphSnapshot& g, const std::map<NodeId, Pose2D>& poses) {
  double worst = 0.0;
  for (const Link& l : g.links) {
    const Pose2D e = l.transform.inverse() * poses.at(l.from).inverse() * poses.at(l.to);
    worst = std::max(worst, std::hypot(e.x, e.y));
  }
  return worst;
}

TEST(FitRigid2D, RecoversAKnownTransform) {
  const Pose2D t(3.0, -2.0, 0.7);
  std::vector<std::pair<Pose2D, Pose2D>> pairs;
  for (const Pose2D& a : {Pose2D(0, 0, 0), Pose2D(1, 2, 0.3), Pose2D(-4, 1, -2.0), Pose2D(5, 5, 3.0)}) {
    pairs.emplace_back(a, t * a);
  }
  Pose2D fit;
  ASSERT_TRUE(fitRigid2D(pairs, 1.0, &fit));
  expectPose(fit, t, 1e-9, "fit");
  ASSERT_TRUE(fitRigid2D({pairs[1]}, 1.0, &fit));  // one pair: its heading fixes the rotation
  expectPose(fit, t, 1e-9, "one pair");
  EXPECT_FALSE(fitRigid2D({}, 1.0, &fit));
}

// Two nodes 2 m apart, seen again 0.1 m to either side: centred, a = (-1, 0), (1, 0) and
// b = (-1, 0.1), (1, -0.1); sum of dots 2, of crosses -0.2, headings equal (+ 2 x weight 1 on the
// dots): theta = atan2(-0.2, 4), and the centroid (1, 0) maps onto itself.
TEST(FitRigid2D, LeastSquaresAngleWorkedByHand) {
  Pose2D fit;
  ASSERT_TRUE(fitRigid2D({{Pose2D(0, 0, 0), Pose2D(0, 0.1, 0)}, {Pose2D(2, 0, 0), Pose2D(2, -0.1, 0)}}, 1.0, &fit));
  const double theta = std::atan2(-0.2, 4.0);
  expectPose(fit, Pose2D(1.0 - std::cos(theta), -std::sin(theta), theta), 1e-12, "fit");
}

TEST(GlobalMap, OptimizationOfASnapshotClosesTheLoop) {
  const GlobalMapSnapshot snap = squareSnapshot();
  std::map<NodeId, Pose2D> opt;
  ASSERT_TRUE(optimizeGlobalMap(snap, OptimizerConfig(), OptimizerBackend::kExact, &opt).ok());
  ASSERT_EQ(opt.size(), 16u);
  expectPose(opt.at(16), snap.assembled.at(16), 1e-9, "the newest node is held");
  // Assembled along a tree, one link takes the drift of the 15 others; optimized, it is shared.
  EXPECT_GT(maxLinkMiss(snap.graph, snap.assembled), 0.5);
  EXPECT_LT(maxLinkMiss(snap.graph, opt), 0.1);
  std::map<NodeId, Pose2D> none;
  EXPECT_TRUE(optimizeGlobalMap(GlobalMapSnapshot(), OptimizerConfig(), OptimizerBackend::kExact, &none).ok());
  EXPECT_TRUE(none.empty());
}

// The map frame moved by a known T since the optimization: the local map's current poses are T
// times their optimized ones. Every node is served at T times its optimized pose.
TEST(GlobalMap, CombinedEqualsTheCacheUpToTheMapFramesMotion) {
  const GlobalMapSnapshot old_snap = squareSnapshot();
  std::map<NodeId, Pose2D> cache;
  ASSERT_TRUE(optimizeGlobalMap(old_snap, OptimizerConfig(), OptimizerBackend::kExact, &cache).ok());
  const Pose2D t(0.4, -0.3, 0.05);
  std::map<NodeId, Pose2D> current;
  for (NodeId i = 13; i <= 16; ++i) current[i] = t * cache.at(i);
  const GlobalMapSnapshot snap = snapshotOf(old_snap.graph, current);
  CombineStats st;
  const auto served = combineGlobalMap(cache, snap, &st);
  ASSERT_EQ(served.size(), 16u);
  for (NodeId i = 1; i <= 16; ++i) expectPose(served.at(i), t * cache.at(i), 1e-9, "node " + std::to_string(i));
  expectPose(st.anchor, t, 1e-9, "anchor");
  EXPECT_EQ(st.from_cache, 16u);
  EXPECT_EQ(st.from_snapshot, 0u);
  EXPECT_EQ(st.anchors, 4u);
  EXPECT_TRUE(st.on_local_map);
  EXPECT_GT(maxLinkMiss(snap.graph, snap.assembled), 0.5);  // the assembled map is the drifted one
  EXPECT_LT(maxLinkMiss(snap.graph, served), 0.1);
}

// Three nodes were added after the optimization (17..19, in the local map with 14..16): the cached
// nodes are re-anchored on 14..16, the new ones keep their current (assembled) poses.
TEST(GlobalMap, CacheOlderThanTheSnapshotByThreeNodes) {
  const GlobalMapSnapshot old_snap = squareSnapshot();
  std::map<NodeId, Pose2D> cache;
  ASSERT_TRUE(optimizeGlobalMap(old_snap, OptimizerConfig(), OptimizerBackend::kExact, &cache).ok());
  cache[99] = Pose2D(7, 7, 0);  // a node since removed from the graph (graph reduction): dropped
  const Pose2D t(-1.0, 2.0, -0.2);
  GraphSnapshot g = old_snap.graph;
  std::map<NodeId, Pose2D> current;
  for (NodeId i = 14; i <= 16; ++i) current[i] = t * cache.at(i);
  for (NodeId i = 17; i <= 19; ++i) {
    g.nodes[i] = node(i);
    g.links.emplace_back(i - 1, i, LinkType::kNeighbor, Pose2D(1.0, 0.0, 0.0));
    current[i] = current[i - 1] * Pose2D(1.0, 0.1, 0.0);  // the local map's own correction of the link
  }
  CombineStats st;
  const auto served = combineGlobalMap(cache, snapshotOf(g, current), &st);
  ASSERT_EQ(served.size(), 19u);
  for (NodeId i = 1; i <= 16; ++i) expectPose(served.at(i), t * cache.at(i), 1e-9, "node " + std::to_string(i));
  for (NodeId i = 17; i <= 19; ++i) expectPose(served.at(i), current.at(i), 1e-12, "node " + std::to_string(i));
  EXPECT_EQ(st.from_cache, 16u);
  EXPECT_EQ(st.from_snapshot, 3u);
  EXPECT_EQ(st.anchors, 3u);
  EXPECT_EQ(served.count(99), 0u);
}

TEST(GlobalMap, EmptyCacheServesTheAssembledMap) {
  const GlobalMapSnapshot snap = squareSnapshot();
  CombineStats st;
  const auto served = combineGlobalMap({}, snap, &st);
  ASSERT_EQ(served.size(), snap.assembled.size());
  for (const auto& kv : snap.assembled) expectPose(served.at(kv.first), kv.second, 0.0, "node");
  EXPECT_EQ(st.from_snapshot, 16u);
  EXPECT_EQ(st.from_cache, 0u);
  EXPECT_TRUE(combineGlobalMap({}, GlobalMapSnapshot()).empty());
}

// The local map has moved on past every cached node (a new session linked to node 16 only): the
// anchor is fitted on the assembled pose of the newest cached node (one: the local map's size).
// LTM nodes 1..16 stored the cached poses as their map poses, so the assembled map is the cache moved rigidly, and the served one equals it.
TEST(GlobalMap, NoLocalMapNodeInTheCacheFitsOnTheAssembledPoses) {
  const GlobalMapSnapshot old_snap = squareSnapshot();
  std::map<NodeId, Pose2D> cache;
  ASSERT_TRUE(optimizeGlobalMap(old_snap, OptimizerConfig(), OptimizerBackend::kExact, &cache).ok());
  GraphSnapshot g = old_snap.graph;
  for (auto& kv : g.nodes) kv.second.has_map_pose = true, kv.second.map_pose = cache.at(kv.first);
  g.nodes[17] = node(17);
  g.nodes[17].map_id = 2;
  g.links.emplace_back(16, 17, LinkType::kLoopClosure, Pose2D(0.5, 0.5, 1.0));
  const GlobalMapSnapshot snap = snapshotOf(g, {{17, Pose2D(10, -3, 2.0)}});
  CombineStats st;
  const auto served = combineGlobalMap(cache, snap, &st);
  EXPECT_FALSE(st.on_local_map);
  EXPECT_EQ(st.anchors, 1u);
  ASSERT_EQ(served.size(), 17u);
  for (const auto& kv : snap.assembled) expectPose(served.at(kv.first), kv.second, 1e-9, "node");
}

// --- The served map above optimize_max_nodes: cached optimization + newer snapshot, against the
// assembled map, on a drifting multi-lap graph (ATE after the best rigid alignment).
double ate(const std::map<NodeId, Pose2D>& est, const std::map<NodeId, Pose2D>& truth) {
  std::vector<Pose2D> e, t;
  for (const auto& kv : truth) e.push_back(est.at(kv.first)), t.push_back(kv.second);
  return absoluteTrajectoryError(e, t);
}

// Laps of a 10 m x 5 m rectangle, a node every 0.5 m (60 a lap). Neighbor links and a loop closure
// to the same place one lap earlier, all measured from the truth with 1 cm / 0.005 rad noise. The
// LTM nodes' stored map poses are the drifting odometry (0.01 rad of heading bias per node), what a
// small local map leaves behind without the closures; the newest 30 nodes are the local map at
// their true poses moved by the map frame's offset.
struct Laps {
  GraphSnapshot graph;
  std::map<NodeId, Pose2D> truth;
};

Laps laps(int nodes, const Eigen::Matrix3d& information = Eigen::Matrix3d::Identity()) {
  Laps m;
  std::mt19937 rng(5);
  std::normal_distribution<double> n1(0.0, 0.01), n2(0.0, 0.005);
  auto noisy = [&](const Pose2D& p) { return Pose2D(p.x + n1(rng), p.y + n1(rng), p.theta + n2(rng)); };
  Pose2D drifted;
  for (NodeId i = 1; i <= nodes; ++i) {
    const double s = std::fmod(0.5 * (i - 1), 30.0);
    Pose2D t = s < 10 ? Pose2D(s, 0, 0) : s < 15 ? Pose2D(10, s - 10, M_PI / 2)
             : s < 25 ? Pose2D(25 - s, 5, M_PI) : Pose2D(0, 30 - s, -M_PI / 2);
    m.truth[i] = t;
    GraphNode g = node(i);
    if (i > 1) {
      const Pose2D rel = m.truth[i - 1].inverse() * t;
      m.graph.links.emplace_back(i - 1, i, LinkType::kNeighbor, noisy(rel), information);
      drifted = drifted * rel * Pose2D(0, 0, 0.01);
    }
    g.has_map_pose = true;
    g.map_pose = drifted;
    m.graph.nodes[i] = g;
    if (i > 60) {
      m.graph.links.emplace_back(i, i - 60, LinkType::kLoopClosure, noisy(t.inverse() * m.truth[i - 60]), information);
    }
  }
  return m;
}

GlobalMapSnapshot lapsSnapshot(const Laps& m, const Pose2D& frame, NodeId local_map = 60) {
  std::map<NodeId, Pose2D> current;
  const NodeId last = m.graph.nodes.rbegin()->first;
  for (NodeId i = last - local_map + 1; i <= last; ++i) current[i] = frame * m.truth.at(i);
  return snapshotOf(m.graph, current);
}

// The cache is 40 nodes behind; the local map is the newest 60 nodes (20 of them in the cache), or
// the newest 30 (none in the cache: the anchor is fitted on the newest assembled ones).
TEST(GlobalMap, ServedMapAboveTheThresholdBeatsTheAssembledOne) {
  const Laps older = laps(600), now = laps(640);
  std::map<NodeId, Pose2D> cache;
  ASSERT_TRUE(optimizeGlobalMap(lapsSnapshot(older, Pose2D(0.2, 0.1, 0.02)), OptimizerConfig(),
                                OptimizerBackend::kExact, &cache).ok());
  for (NodeId local_map : {60, 30}) {
    const GlobalMapSnapshot snap = lapsSnapshot(now, Pose2D(-0.3, 0.4, -0.05), local_map);
    CombineStats st;
    const auto served = combineGlobalMap(cache, snap, &st);
    EXPECT_EQ(st.on_local_map, local_map == 60);
    const double assembled_ate = ate(snap.assembled, now.truth), served_ate = ate(served, now.truth);
    std::printf("local map %d: ATE assembled %.3f m, served %.3f m\n", static_cast<int>(local_map), assembled_ate,
                served_ate);
    EXPECT_GT(assembled_ate, 1.0);  // the drift the issue is about
    EXPECT_LT(served_ate, 0.1) << "local map " << local_map;
  }
}

// global_map/warm_start. The links carry their noise's information (1 cm, 0.005 rad), so the
// optimizer's safety check (max_link_chi2 50) applies, and the newest node brings a false loop
// closure (4.5 m off), which triggers it. The robust stage starts from the guess: from the
// assembled poses (the drifting stored poses, meters off), every true loop link starts far off too;
// from the previous result (40 nodes older, no false link) only the new nodes and the false link do.
TEST(GlobalMap, WarmStartFromThePreviousResultKeepsTheTrueLoops) {
  const Eigen::Matrix3d info = Eigen::Vector3d(1e4, 1e4, 4e4).asDiagonal();
  const Laps older = laps(600, info);
  Laps now = laps(640, info);
  // Node 640 is at (9.5, 0) on the lap; the false closure puts it onto node 329 at (10, 4.5).
  now.graph.links.emplace_back(640, 329, LinkType::kLoopClosure, Pose2D(0, 0, M_PI / 2), info);
  const OptimizerConfig cfg;  // the safety check on (max_link_chi2 50, DCS robust stage)
  std::map<NodeId, Pose2D> previous;
  ASSERT_TRUE(optimizeGlobalMap(lapsSnapshot(older, Pose2D(0.2, 0.1, 0.02)), cfg, OptimizerBackend::kExact,
                                &previous).ok());
  EXPECT_LT(ate(previous, older.truth), 0.1);
  const GlobalMapSnapshot snap = lapsSnapshot(now, Pose2D(-0.3, 0.4, -0.05));
  std::map<NodeId, Pose2D> cold, warm;
  ASSERT_TRUE(optimizeGlobalMap(snap, cfg, OptimizerBackend::kExact, &cold).ok());
  ASSERT_TRUE(optimizeGlobalMap(snap, cfg, OptimizerBackend::kExact, &warm, &previous).ok());
  const double cold_ate = ate(cold, now.truth), warm_ate = ate(warm, now.truth);
  std::printf("ATE assembled %.3f m; optimized cold %.3f m, warm %.3f m\n", ate(snap.assembled, now.truth), cold_ate,
              warm_ate);
  EXPECT_LT(warm_ate, 0.1);
  expectPose(warm.at(640), snap.assembled.at(640), 1e-9, "the newest node is held");
  const std::map<NodeId, Pose2D> unrelated{{9999, Pose2D(1, 2, 3)}};  // no common node: the cold start
  std::map<NodeId, Pose2D> same_as_cold;
  ASSERT_TRUE(optimizeGlobalMap(snap, cfg, OptimizerBackend::kExact, &same_as_cold, &unrelated).ok());
  for (const auto& kv : cold) expectPose(same_as_cold.at(kv.first), kv.second, 1e-9, "no common node");
}

// The links a warm-started run's safety check rejected are left out of the next one (leave_out):
// that run equals one on the graph without them, and reports them again as rejected.
TEST(GlobalMap, RejectedLinksAreLeftOutOfTheNextWarmStart) {
  const Eigen::Matrix3d info = Eigen::Vector3d(1e4, 1e4, 4e4).asDiagonal();
  const Link wrong(640, 329, LinkType::kLoopClosure, Pose2D(0, 0, M_PI / 2), info);  // 4.5 m off
  const LinkKey wrong_key = LinkKey::of(wrong);
  const OptimizerConfig cfg;
  std::map<NodeId, Pose2D> first;
  ASSERT_TRUE(optimizeGlobalMap(lapsSnapshot(laps(600, info), Pose2D(0.2, 0.1, 0.02)), cfg, OptimizerBackend::kExact,
                                &first).ok());
  Laps now = laps(640, info);
  now.graph.links.push_back(wrong);
  std::map<NodeId, Pose2D> second;
  std::set<LinkKey> rejected;
  ASSERT_TRUE(optimizeGlobalMap(lapsSnapshot(now, Pose2D(-0.3, 0.4, -0.05)), cfg, OptimizerBackend::kExact, &second,
                                &first, nullptr, &rejected).ok());
  EXPECT_EQ(rejected.count(wrong_key), 1u);
  EXPECT_LE(rejected.size(), 3u);  // the false closure, not the laps' true ones (580 of them)
  Laps later = laps(680, info);
  later.graph.links.push_back(wrong);
  const GlobalMapSnapshot with_wrong = lapsSnapshot(later, Pose2D(0.1, -0.2, 0.03));
  GlobalMapSnapshot without_wrong = with_wrong;
  for (const LinkKey& k : rejected) {
    auto& links = without_wrong.graph.links;
    links.erase(std::remove_if(links.begin(), links.end(), [&](const Link& l) {
                  return LinkKey::of(l) == k;
                }), links.end());
  }
  ASSERT_EQ(without_wrong.graph.links.size() + rejected.size(), with_wrong.graph.links.size());
  // the check off from here: only leave_out keeps the false closure out
  OptimizerConfig unchecked = cfg;
  unchecked.max_link_chi2 = 0.0;
  std::map<NodeId, Pose2D> left_out, reference, kept_in;
  std::set<LinkKey> again;
  ASSERT_TRUE(optimizeGlobalMap(with_wrong, unchecked, OptimizerBackend::kExact, &left_out, &second, &rejected, &again)
                  .ok());
  ASSERT_TRUE(optimizeGlobalMap(without_wrong, unchecked, OptimizerBackend::kExact, &reference, &second).ok());
  ASSERT_TRUE(optimizeGlobalMap(with_wrong, unchecked, OptimizerBackend::kExact, &kept_in, &second).ok());
  EXPECT_GT(ate(kept_in, later.truth), 0.1);  // what the false closure does when it stays
  EXPECT_EQ(again, rejected);
  for (const auto& kv : reference) expectPose(left_out.at(kv.first), kv.second, 1e-9, "as without the links");
  EXPECT_LT(ate(left_out, later.truth), 0.1);
}

// A warm start's check weighs only the links the earlier result did not keep (warm.kept), or
// whose ends are not both up to warm.checked_through (a result stored in the database): a false
// closure among the kept links stays, a new one goes; the counts of checked links come from the
// construction (the links of 640 laps' nodes that 600 laps' did not have).
TEST(GlobalMap, AWarmCheckWeighsOnlyTheLinksTheEarlierResultDidNotKeep) {
  const Eigen::Matrix3d info = Eigen::Vector3d(1e4, 1e4, 4e4).asDiagonal();
  const OptimizerConfig cfg;
  const Link old_wrong(590, 300, LinkType::kLoopClosure, Pose2D(0, 0, M_PI / 2), info);
  const Link new_wrong(640, 329, LinkType::kLoopClosure, Pose2D(0, 0, M_PI / 2), info);
  Laps older = laps(600, info);
  GlobalMapResult first;
  ASSERT_TRUE(optimizeGlobalMap(lapsSnapshot(older, Pose2D(0.2, 0.1, 0.02)), cfg, OptimizerBackend::kExact,
                                GlobalWarmStart(), &first).ok());
  EXPECT_EQ(first.checked_links, older.graph.links.size());  // cold: all of them
  EXPECT_EQ(first.kept.size(), older.graph.links.size());    // clean: all kept
  EXPECT_TRUE(std::is_sorted(first.kept.begin(), first.kept.end()));
  EXPECT_EQ(first.newest, 600);
  std::vector<LinkKey> kept = first.kept;  // as if the earlier check had kept the false closure
  kept.insert(std::lower_bound(kept.begin(), kept.end(), LinkKey::of(old_wrong)), LinkKey::of(old_wrong));
  Laps now = laps(640, info);
  const size_t added = now.graph.links.size() - older.graph.links.size() + 1;  // + new_wrong
  now.graph.links.push_back(old_wrong);
  now.graph.links.push_back(new_wrong);
  const GlobalMapSnapshot snap = lapsSnapshot(now, Pose2D(-0.3, 0.4, -0.05));
  GlobalWarmStart warm;
  warm.poses = &first.poses;
  warm.kept = &kept;
  GlobalMapResult second;
  ASSERT_TRUE(optimizeGlobalMap(snap, cfg, OptimizerBackend::kExact, warm, &second).ok());
  EXPECT_EQ(second.checked_links, added);
  EXPECT_EQ(second.rejected.count(LinkKey::of(new_wrong)), 1u);
  EXPECT_EQ(second.rejected.count(LinkKey::of(old_wrong)), 0u);
  EXPECT_TRUE(std::binary_search(second.kept.begin(), second.kept.end(), LinkKey::of(old_wrong)));
  // The old links expressed from their other end (as a link back from LTM can be): the same.
  GlobalMapSnapshot flipped = snap;
  for (Link& l : flipped.graph.links) {
    if (l.from <= 600 && l.to <= 600) l = l.inverse();
  }
  GlobalMapResult again;
  ASSERT_TRUE(optimizeGlobalMap(flipped, cfg, OptimizerBackend::kExact, warm, &again).ok());
  EXPECT_EQ(again.checked_links, added);
  EXPECT_EQ(again.rejected.count(LinkKey::of(new_wrong)), 1u);
  EXPECT_EQ(again.rejected.count(LinkKey::of(old_wrong)), 0u);
  // The stored form: every link between nodes up to 600 trusted, the same outcome.
  GlobalWarmStart stored;
  stored.poses = &first.poses;
  stored.checked_through = 600;
  GlobalMapResult third;
  ASSERT_TRUE(optimizeGlobalMap(snap, cfg, OptimizerBackend::kExact, stored, &third).ok());
  size_t beyond = 0;
  for (const Link& l : snap.graph.links) beyond += l.from > 600 || l.to > 600 ? 1 : 0;
  EXPECT_EQ(third.checked_links, beyond);
  EXPECT_EQ(third.rejected.count(LinkKey::of(new_wrong)), 1u);
  EXPECT_EQ(third.rejected.count(LinkKey::of(old_wrong)), 0u);
}

// A warm guess not marked as an optimum (a session's first run from stored poses, a result from
// before the sessions joined) does not steer LM: the chordal start, the cold result exactly.
TEST(GlobalMap, AGuessThatIsNoOptimumGetsTheChordalStart) {
  const Laps m = laps(600);
  const GlobalMapSnapshot snap = lapsSnapshot(m, Pose2D(0.2, 0.1, 0.02));
  const OptimizerConfig cfg;
  GlobalMapResult cold, warmed;
  ASSERT_TRUE(optimizeGlobalMap(snap, cfg, OptimizerBackend::kExact, GlobalWarmStart(), &cold).ok());
  EXPECT_TRUE(cold.whole_graph);
  GlobalWarmStart warm;
  warm.poses = &snap.assembled;  // the stored, drifting poses
  ASSERT_TRUE(optimizeGlobalMap(snap, cfg, OptimizerBackend::kExact, warm, &warmed).ok());
  for (const auto& kv : cold.poses) expectPose(warmed.poses.at(kv.first), kv.second, 1e-9, "as cold");
}

}  // namespace
}  // namespace core
}  // namespace splam_mm
