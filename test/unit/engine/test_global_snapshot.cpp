// Engine::globalMapSnapshot (the part taken under the caller's lock) and Engine::globalMap: the
// snapshot carries the local map's current poses and no temporary link; below optimize_max_nodes
// globalMap is optimizeGlobalMap of the snapshot, above it the snapshot's assembled poses.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <string>

#include "engine/carmen_fixture.h"
#include "splam_mm/core/engine.h"
#include "splam_mm/core/memory/sqlite_store.h"
#include "splam_mm/core/optimization/global_map.h"

namespace splam_mm {
namespace core {
namespace {

EngineConfig odometryOnly(int optimize_max_nodes) {
  EngineConfig c;
  c.use_vision = false;
  c.use_laser = false;
  c.acquisition_period = 0.0;
  c.global_map.optimize_max_nodes = optimize_max_nodes;
  return c;
}

// 20 nodes along a circle of radius 3 m.
void drive(Engine* e) {
  for (int i = 0; i < 20; ++i) {
    Frame f;
    f.stamp = i;
    const double a = 0.3 * i;
    f.odom = Pose2D(3 * std::sin(a), 3 - 3 * std::cos(a), a);
    ASSERT_TRUE(e->process(f).processed) << "frame " << i;
  }
}

TEST(EngineGlobalSnapshot, HoldsTheLocalMapPosesAndNoTemporaryLink) {
  Engine e(odometryOnly(2000), nullptr);
  ASSERT_TRUE(e.init(0.0).ok());
  drive(&e);
  ASSERT_TRUE(e.addTemporaryLink(20, 3).ok());
  GlobalMapSnapshot snap;
  ASSERT_TRUE(e.globalMapSnapshot(&snap).ok());
  ASSERT_EQ(snap.graph.nodes.size(), 20u);
  ASSERT_EQ(snap.current.size(), 20u);  // no LTM without a store: the whole map is the local map
  for (const auto& kv : e.poses()) {
    EXPECT_EQ(snap.current.at(kv.first).x, kv.second.x);
    EXPECT_EQ(snap.assembled.at(kv.first).y, kv.second.y);  // known nodes keep their poses
  }
  for (const Link& l : snap.graph.links) EXPECT_NE(l.type, LinkType::kTemporary);
  EXPECT_EQ(snap.graph.links.size(), 19u);  // the neighbor links
}

TEST(EngineGlobalSnapshot, GlobalMapIsTheSnapshotOptimizedBelowTheSizeAndAssembledAbove) {
  for (int max_nodes : {2000, 10}) {
    Engine e(odometryOnly(max_nodes), nullptr);
    ASSERT_TRUE(e.init(0.0).ok());
    drive(&e);
    GlobalMapSnapshot snap;
    ASSERT_TRUE(e.globalMapSnapshot(&snap).ok());
    std::map<NodeId, Pose2D> expected = snap.assembled;
    if (max_nodes >= 20) {
      ASSERT_TRUE(optimizeGlobalMap(snap, e.config().optimizer, e.config().global_map.backend, &expected).ok());
    }
    GraphSnapshot g;
    std::map<NodeId, Pose2D> poses;
    ASSERT_TRUE(e.globalMap(&g, &poses).ok());
    ASSERT_EQ(poses.size(), expected.size());
    for (const auto& kv : expected) {
      EXPECT_EQ(poses.at(kv.first).x, kv.second.x) << max_nodes << " node " << kv.first;
      EXPECT_EQ(poses.at(kv.first).theta, kv.second.theta) << max_nodes << " node " << kv.first;
    }
  }
}

TEST(EngineGlobalSnapshot, BackgroundParametersAreValidated) {
  EngineConfig c = odometryOnly(2000);
  EXPECT_TRUE(c.validate().ok());
  c.global_map.background_new_nodes = 0;
  c.global_map.background_period = 0.0;  // both 0: no background optimization, a valid choice
  EXPECT_TRUE(c.validate().ok());
  c.global_map.background_new_nodes = -1;
  Status s = c.validate();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("global_map/background_new_nodes"), std::string::npos) << s.message();
  for (double bad : {-1.0, std::nan(""), HUGE_VAL}) {
    c = odometryOnly(2000);
    c.global_map.background_period = bad;
    s = c.validate();
    EXPECT_FALSE(s.ok()) << bad;
    EXPECT_NE(s.message().find("global_map/background_period"), std::string::npos) << s.message();
  }
}

// Engine::storeGlobalMapPoses: a background result, in the map frame of its (older) snapshot, becomes
// the LTM nodes' stored map poses in today's frame. The "result" here is known poses Q_i for the LTM
// nodes and the local map's current poses, all moved by a rigid T (the map frame's motion since):
// the re-anchoring undoes T, so each LTM node is stored at Q_i.
TEST(EngineGlobalSnapshot, StoredGlobalResultBecomesTheLtmMapPosesInTodaysFrame) {
  const std::string db = "/tmp/splam_store_global_" + std::to_string(::getpid()) + ".db";
  std::shared_ptr<SqliteStore> store = test::freshStore(db);
  ASSERT_TRUE(store);
  EngineConfig c = odometryOnly(0);
  c.memory.time_limit = 1e-6;  // every iteration over T: the older nodes go to LTM
  c.memory.stm_size = 2;
  Engine e(c, store);
  ASSERT_TRUE(e.init(0.0).ok());
  drive(&e);
  ASSERT_GT(e.memory().ltmSize(), 5u);
  GlobalMapSnapshot snap;
  ASSERT_TRUE(e.globalMapSnapshot(&snap).ok());
  ASSERT_FALSE(snap.current.empty());
  const Pose2D t(1.5, -2.0, 0.4);
  std::map<NodeId, Pose2D> result, wanted;
  for (const auto& kv : snap.graph.nodes) {
    const NodeId id = kv.first;
    const auto cur = snap.current.find(id);
    const Pose2D q = cur != snap.current.end() ? cur->second : Pose2D(0.1 * id, 5.0 + 0.2 * id, 0.05 * id);
    result[id] = t * q;
    if (e.memory().inLtm(id)) wanted[id] = q;
  }
  size_t stored = 0;
  GlobalCheckRecord check, back;
  check.checked_through = snap.graph.nodes.rbegin()->first;
  check.rejected = {LinkKey{3, 1, LinkType::kProximity}};
  bool found = true;
  ASSERT_TRUE(e.storedGlobalCheck(&back, &found).ok());
  EXPECT_FALSE(found);  // none before the first store
  ASSERT_TRUE(e.storeGlobalMapPoses(result, &stored, &check).ok());
  EXPECT_EQ(stored, wanted.size());
  ASSERT_TRUE(e.storedGlobalCheck(&back, &found).ok());
  ASSERT_TRUE(found);
  EXPECT_EQ(back.checked_through, check.checked_through);
  ASSERT_EQ(back.rejected.size(), 1u);
  EXPECT_TRUE(back.rejected[0] == check.rejected[0]);
  GraphSnapshot g;
  ASSERT_TRUE(store->loadGraph(&g).ok());
  for (const auto& kv : wanted) {
    ASSERT_TRUE(g.nodes.at(kv.first).has_map_pose) << kv.first;
    const Pose2D& p = g.nodes.at(kv.first).map_pose;
    EXPECT_NEAR(p.x, kv.second.x, 1e-9) << kv.first;
    EXPECT_NEAR(p.y, kv.second.y, 1e-9) << kv.first;
    EXPECT_NEAR(normalizeAngle(p.theta - kv.second.theta), 0.0, 1e-9) << kv.first;
  }
  EXPECT_TRUE(e.storeGlobalMapPoses({}, &stored).ok());  // no result: nothing stored
  EXPECT_EQ(stored, 0u);
  store.reset();
  test::removeDatabase(db);
}

}  // namespace
}  // namespace core
}  // namespace splam_mm
