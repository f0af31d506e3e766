// Engine::globalMapSnapshot (the part taken under the caller's lock) and Engine::globalMap: the
// snapshot carries the local map's current poses and no temporary link; below optimize_max_nodes
// globalMap is optimizeGlobalMap of the snapshot, above it the snapshot's assembled poses.
#include <gtest/gtest.h>

#include <cmath>

#include "splam_mm/core/engine.h"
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

}  // namespace
}  // namespace core
}  // namespace splam_mm
