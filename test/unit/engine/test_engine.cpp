#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/carmen_fixture.h"
#include "splam_mm/core/engine.h"
#include "splam_mm/core/geometry/trajectory.h"
#include "splam_mm/core/laser/carmen_log.h"
#include "splam_mm/core/laser/scan_filter.h"
#include "splam_mm/core/memory/sqlite_store.h"

namespace splam_mm {
namespace core {
namespace {

EngineConfig laserOnly() {
  EngineConfig c;
  c.use_vision = false;
  c.acquisition_period = 0.0;
  return c;
}

Frame frameAt(double stamp, const Pose2D& odom) {
  Frame f;
  f.stamp = stamp;
  f.odom = odom;
  return f;
}

TEST(Engine, DropsFramesAsSpecified) {
  EngineConfig c = laserOnly();
  c.acquisition_period = 1.0;
  Engine e(c, nullptr);
  ASSERT_TRUE(e.init(0.0).ok());
  EXPECT_TRUE(e.process(frameAt(0.0, Pose2D(0, 0, 0))).processed);
  EXPECT_EQ(e.process(frameAt(0.5, Pose2D(1, 0, 0))).dropped_reason, "faster than the acquisition period");
  EXPECT_FALSE(e.process(frameAt(2.0, Pose2D(0, 0, 0))).processed);  // not moving
  EXPECT_FALSE(e.process(frameAt(3.0, Pose2D(NAN, 0, 0))).processed);
  const EngineStatistics st = e.process(frameAt(4.0, Pose2D(1, 0, 0)));
  EXPECT_TRUE(st.processed);
  const EngineStatistics back = e.process(frameAt(1.0, Pose2D(2, 0, 0)));  // time went backwards
  EXPECT_TRUE(back.processed);
  ASSERT_FALSE(back.warnings.empty());
  EXPECT_NE(back.warnings[0].find("backwards"), std::string::npos);
  EXPECT_EQ(e.memory().totalNodes(), 3u);
}

TEST(Engine, HostileScansAreFilteredAndDecimatedBeforeRegistration) {
  EngineConfig c = laserOnly();
  c.scan_max_points = 500;
  Engine e(c, nullptr);
  ASSERT_TRUE(e.init(0.0).ok());
  // A room 4 x 4 m seen from its centre, 100,000 beams; the second frame also has beams of 1e20 m
  // with a declared range of 1e21 m (the input that crashed ICP's point index).
  auto room = [](int beams, bool hostile) {
    LaserScan2D s;
    s.max_range = hostile ? 1e21f : 5.f;
    for (int i = 0; i < beams; ++i) {
      const double a = 2 * M_PI * i / beams;
      const double r = 2.0 / std::max(std::abs(std::cos(a)), std::abs(std::sin(a)));
      const double k = hostile && i % 2 ? 1e20 : r;
      s.points.emplace_back(static_cast<float>(k * std::cos(a)), static_cast<float>(k * std::sin(a)));
    }
    return s;
  };
  Frame f0 = frameAt(0.0, Pose2D(0, 0, 0));
  f0.scan = room(100000, false);
  const EngineStatistics s0 = e.process(f0);
  ASSERT_TRUE(s0.processed) << s0.dropped_reason;
  EXPECT_EQ(s0.scan_points_decimated, 100000 - 500);
  Frame f1 = frameAt(1.0, Pose2D(0.05, 0, 0));
  f1.scan = room(100000, true);
  const EngineStatistics s1 = e.process(f1);
  ASSERT_TRUE(s1.processed) << s1.dropped_reason;
  EXPECT_EQ(s1.scan_points_decimated, 50000 - 500);
  bool warned = false;
  for (const auto& w : s1.warnings) warned |= w.find("beyond the range limit") != std::string::npos;
  EXPECT_TRUE(warned);
  const Node* n = e.memory().node(s1.node_id);
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(n->data.scan.points.size(), 500u);
  EXPECT_FLOAT_EQ(n->data.scan.max_range, kMaxLaserRange);
  for (const auto& p : n->data.scan.points) EXPECT_LT(p.norm(), 3.0f);
  EXPECT_TRUE(s1.neighbor_refined);  // the room registers: same place, 5 cm apart
}

TEST(Engine, TemporaryLinksJoinRamNodesAndOnlyTemporaryOnesAreRemoved) {
  Engine e(laserOnly(), nullptr);
  ASSERT_TRUE(e.init(0.0).ok());
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(e.process(frameAt(i, Pose2D(i, 0, 0))).processed);
  // Without scans the map poses are the odometry: node 1 at x = 0, node 4 at x = 3.
  ASSERT_TRUE(e.addTemporaryLink(4, 1).ok());
  const Link& l = e.memory().node(4)->links.at(1);
  EXPECT_EQ(l.type, LinkType::kTemporary);
  EXPECT_NEAR(l.transform.x, -3.0, 1e-9);
  EXPECT_EQ(e.addTemporaryLink(4, 99).code(), StatusCode::kNotFound);
  EXPECT_FALSE(e.removeTemporaryLink(1, 2));  // a neighbor link is not the planner's to remove
  EXPECT_TRUE(e.memory().hasLink(1, 2));
  EXPECT_TRUE(e.removeTemporaryLink(1, 4));
  EXPECT_FALSE(e.memory().hasLink(1, 4));
}

TEST(Engine, NeighborLinkVarianceAccumulatesOverTheFramesBetweenNodes) {
  // Four straight 0.25 m frames, sigma 0.1 m per m: per frame (0.025 m)^2 on x, summed over the
  // four frames, plus the constant floor. The node period keeps frames 1-4 out of the graph.
  EngineConfig c = laserOnly();
  c.acquisition_period = 1.0;
  c.odometry_linear_variance = 1e-4;
  c.odometry_angular_variance = 1e-4;
  c.odometry_linear_sigma_per_m = 0.1;
  Engine e(c, nullptr);
  ASSERT_TRUE(e.init(0.0).ok());
  ASSERT_TRUE(e.process(frameAt(0.0, Pose2D(0, 0, 0))).processed);
  for (int i = 1; i <= 3; ++i) EXPECT_FALSE(e.process(frameAt(0.25 * i, Pose2D(0.25 * i, 0, 0))).processed);
  ASSERT_TRUE(e.process(frameAt(1.0, Pose2D(1.0, 0, 0))).processed);
  const Eigen::Matrix3d cov = e.memory().node(1)->links.at(2).information.inverse();
  EXPECT_NEAR(cov(0, 0), 1e-4 + 4 * 0.025 * 0.025, 1e-9);
  EXPECT_NEAR(cov(2, 2), 1e-4, 1e-9);
  EXPECT_NEAR(cov(1, 1), 1e-4 + 4 * 0.025 * 0.025, 1e-9);  // no heading noise accumulated: no swing
}

TEST(Engine, RejectsAnInvalidConfiguration) {
  EngineConfig c = laserOnly();
  c.acquisition_period = -1.0;
  EXPECT_EQ(Engine(c, nullptr).init(0.0).code(), StatusCode::kInvalidArgument);
  c = laserOnly();
  c.memory.stm_size = 0;
  EXPECT_FALSE(Engine(c, nullptr).init(0.0).ok());
  c = laserOnly();
  c.odometry_linear_sigma_per_m = -0.1;
  EXPECT_EQ(Engine(c, nullptr).init(0.0).code(), StatusCode::kInvalidArgument);
  c = laserOnly();
  c.neighbor_map_nodes = -1;
  EXPECT_EQ(Engine(c, nullptr).init(0.0).code(), StatusCode::kInvalidArgument);
  c = laserOnly();
  c.neighbor_rotation_sigma = -0.01;
  EXPECT_EQ(Engine(c, nullptr).init(0.0).code(), StatusCode::kInvalidArgument);
  c = laserOnly();
  c.neighbor_translation_sigma = NAN;
  EXPECT_EQ(Engine(c, nullptr).init(0.0).code(), StatusCode::kInvalidArgument);
}

// The covariance of the ICP neighbor link 1 -> 2 on two real consecutive ACES scans (no fusion with
// odometry, so the link is the ICP's own).
Eigen::Matrix3d neighborCovariance(double translation_sigma, double rotation_sigma) {
  std::vector<CarmenScan> scans;
  EXPECT_TRUE(readCarmenLog(std::string(SPLAM_DATA_DIR) + "/carmen/aces-corrected.log.gz", &scans).ok());
  EngineConfig c = laserOnly();
  c.fuse_odometry_with_icp = false;
  c.neighbor_translation_sigma = translation_sigma;
  c.neighbor_rotation_sigma = rotation_sigma;
  Engine e(c, nullptr);
  EXPECT_TRUE(e.init(0.0).ok());
  for (int i = 0; i < 2 && i < static_cast<int>(scans.size()); ++i) {
    Frame f = frameAt(scans[i].stamp, scans[i].odom);
    f.scan = toLaserScan(scans[i]);
    EXPECT_TRUE(e.process(f).processed);
  }
  const Node* n = e.memory().node(1);
  if (!n || !n->links.count(2)) {
    ADD_FAILURE() << "no neighbor link 1 -> 2";
    return Eigen::Matrix3d::Zero();
  }
  return n->links.at(2).information.inverse();
}

TEST(Engine, NeighborSigmasAddToTheIcpCovariance) {
  const Eigen::Matrix3d icp = neighborCovariance(0.0, 0.0);
  const Eigen::Matrix3d floored = neighborCovariance(0.02, 0.005);
  Eigen::Matrix3d expected = icp;
  expected.diagonal() += Eigen::Vector3d(0.02 * 0.02, 0.02 * 0.02, 0.005 * 0.005);
  EXPECT_LT(icp(0, 0), 0.01) << "expected the ICP link, not the odometry one (variance 0.01)";
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(floored(r, k), expected(r, k), 1e-9 + 1e-6 * std::abs(expected(r, k)));
  }
}

/** The ATE of `poses` against the ground truth is below half that of the noisy odometry. */
void expectHalfTheOdometryAte(const std::map<NodeId, Pose2D>& poses,
                              const std::map<NodeId, std::pair<Pose2D, Pose2D>>& truth_and_odom, const char* what) {
  std::vector<Pose2D> est, odo, gt;
  for (const auto& kv : truth_and_odom) {
    ASSERT_EQ(poses.count(kv.first), 1u) << "node " << kv.first;
    est.push_back(poses.at(kv.first));
    gt.push_back(kv.second.first);
    odo.push_back(kv.second.second);
  }
  const double ate = absoluteTrajectoryError(est, gt), odom_ate = absoluteTrajectoryError(odo, gt);
  EXPECT_LT(ate, 0.5 * odom_ate) << what << " " << ate << " m vs odometry " << odom_ate << " m";
}

TEST(Engine, LaserOnlyOnARealSegmentBeatsNoisyOdometry) {
  std::vector<CarmenScan> scans;
  ASSERT_TRUE(readCarmenLog(std::string(SPLAM_DATA_DIR) + "/carmen/aces-corrected.log.gz", &scans).ok());
  scans.resize(std::min<size_t>(scans.size(), 150));
  const std::string db = "/tmp/splam_engine_test_" + std::to_string(::getpid()) + ".db";
  Status s;
  std::shared_ptr<SqliteStore> store(SqliteStore::open(db, SqliteStoreOptions(), &s).release());
  ASSERT_TRUE(store) << s.toString();
  Engine e(laserOnly(), store);
  ASSERT_TRUE(e.init(0.0).ok());
  OdometryNoise noise(OdometryNoiseModel(), 3);
  std::map<NodeId, std::pair<Pose2D, Pose2D>> truth_and_odom;
  int refined = 0;
  for (const CarmenScan& c : scans) {
    Frame f = frameAt(c.stamp, noise.apply(c.odom));
    f.scan = toLaserScan(c);
    const EngineStatistics st = e.process(f);
    if (!st.processed) continue;
    EXPECT_TRUE(st.store_status.ok()) << st.store_status.toString();
    refined += st.neighbor_refined;
    truth_and_odom[st.node_id] = {c.pose, f.odom};
  }
  ASSERT_GT(truth_and_odom.size(), 100u);
  EXPECT_GT(refined, 90);  // ICP refines most consecutive links on this log
  GraphSnapshot g;
  std::map<NodeId, Pose2D> poses;
  ASSERT_TRUE(e.globalMap(&g, &poses).ok());
  expectHalfTheOdometryAte(poses, truth_and_odom, "optimized");
  StoreSummary sum;
  ASSERT_TRUE(store->summary(&sum).ok());
  EXPECT_EQ(static_cast<size_t>(sum.nodes), truth_and_odom.size());
  std::vector<IterationStatistics> stats;
  ASSERT_TRUE(store->loadStatistics(&stats).ok());
  EXPECT_EQ(stats.size(), truth_and_odom.size());  // every iteration's statistics are saved
  EXPECT_GT(stats.back().values.at("time_ms/total"), 0.0);
  OccupancyGrid grid;
  ASSERT_TRUE(e.occupancyGrid(false, &grid).ok());
  EXPECT_GT(std::count(grid.cells.begin(), grid.cells.end(), OccupancyGrid::kOccupied), 100);
  store.reset();
  for (const char* suffix : {"", "-wal", "-shm"}) std::remove((db + suffix).c_str());
}

// Proximity retrieval (issue 18). With T = 1 us every iteration is over T, so memory management
// sends WM to LTM as fast as the rules allow (WM stays at a few nodes) and the local map never
// holds the places ACES revisits. Without proximity retrieval no proximity link can form at all and
// the map is as good as the ICP-refined odometry; with it, the LTM nodes within R of the robot come
// back and the revisits are linked, so the map keeps the accuracy of a run without memory
// management (splam_replay on this log: 0.08-0.16 m at T = 0; this setup measured 0.08 m with
// retrieval, 0.57 m without).
struct AcesRun {
  int proximity_links = 0;
  size_t wm_max = 0, ltm = 0;
  double ate = 0.0, odom_ate = 0.0;
};

AcesRun runAcesWithEverythingInLtm(bool retrieval) {
  AcesRun out;
  const std::vector<CarmenScan> scans = test::carmenScans("aces");
  const std::string db = "/tmp/splam_engine_retrieval_" + std::to_string(::getpid()) + ".db";
  std::shared_ptr<SqliteStore> store = test::freshStore(db);
  if (!store) return out;
  EngineConfig c = test::carmenLaserConfig(1e-6);
  c.proximity_retrieval = retrieval;
  std::vector<Pose2D> est, gt, odo;
  {
    Engine e(c, store);
    EXPECT_TRUE(e.init(0.0).ok());
    OdometryNoise noise(OdometryNoiseModel(), 1);
    std::map<NodeId, std::pair<Pose2D, Pose2D>> truth_and_odom;
    for (const CarmenScan& sc : scans) {
      Frame f = frameAt(sc.stamp, noise.apply(sc.odom));
      f.scan = toLaserScan(sc);
      const EngineStatistics st = e.process(f);
      if (!st.processed) continue;
      out.proximity_links += st.proximity_links;
      out.wm_max = std::max(out.wm_max, st.wm_size);
      truth_and_odom[st.node_id] = {sc.pose, f.odom};
    }
    out.ltm = e.memory().ltmSize();
    GraphSnapshot g;
    std::map<NodeId, Pose2D> poses;
    EXPECT_TRUE(e.globalMap(&g, &poses).ok());
    for (const auto& kv : truth_and_odom) {
      if (!poses.count(kv.first)) continue;
      est.push_back(poses.at(kv.first));
      gt.push_back(kv.second.first);
      odo.push_back(kv.second.second);
    }
    EXPECT_EQ(est.size(), truth_and_odom.size());
  }
  out.ate = absoluteTrajectoryError(est, gt);
  out.odom_ate = absoluteTrajectoryError(odo, gt);
  store.reset();
  for (const char* suffix : {"", "-wal", "-shm"}) std::remove((db + suffix).c_str());
  return out;
}

TEST(Engine, ProximityRetrievalLinksRevisitsWhoseNodesAreInLtm) {
  const AcesRun off = runAcesWithEverythingInLtm(false);
  const AcesRun on = runAcesWithEverythingInLtm(true);
  for (const AcesRun* r : {&off, &on}) {
    EXPECT_LE(r->wm_max, 20u);  // memory management was active throughout
    EXPECT_GT(r->ltm, 300u);
    std::printf("retrieval: proximity links %d, WM max %zu, LTM %zu, ATE %.3f m (odometry %.3f m)\n",
                r->proximity_links, r->wm_max, r->ltm, r->ate, r->odom_ate);
  }
  // Without retrieval only the few nodes still in WM can be linked.
  EXPECT_GE(on.proximity_links, 3 * off.proximity_links + 10) << "with " << on.proximity_links << ", without "
                                                               << off.proximity_links;
  EXPECT_LT(on.ate, 0.5 * off.ate) << "with retrieval " << on.ate << " m, without " << off.ate << " m";
  EXPECT_LT(on.ate, 0.25) << "odometry " << on.odom_ate << " m";
}

// With a tight T most nodes go to LTM. Each leaves with the pose the local map's optimizer gave
// it, so the global map assembled from those poses (no global optimization) is as good as the
// local maps were, and every node of the run ends with a stored map pose.
TEST(Engine, GlobalMapFromStoredMapPosesWithoutGlobalOptimization) {
  std::vector<CarmenScan> scans;
  ASSERT_TRUE(readCarmenLog(std::string(SPLAM_DATA_DIR) + "/carmen/aces-corrected.log.gz", &scans).ok());
  scans.resize(std::min<size_t>(scans.size(), 150));
  const std::string db = "/tmp/splam_engine_mappose_" + std::to_string(::getpid()) + ".db";
  for (const char* suffix : {"", "-wal", "-shm"}) std::remove((db + suffix).c_str());
  Status s;
  std::shared_ptr<SqliteStore> store(SqliteStore::open(db, SqliteStoreOptions(), &s).release());
  ASSERT_TRUE(store) << s.toString();
  EngineConfig c = laserOnly();
  c.memory.time_limit = 0.001;       // every iteration is over T: WM stays small
  c.global_map.optimize_max_nodes = 0;  // served as assembled
  std::map<NodeId, std::pair<Pose2D, Pose2D>> truth_and_odom;
  {
    Engine e(c, store);
    ASSERT_TRUE(e.init(0.0).ok());
    OdometryNoise noise(OdometryNoiseModel(), 3);
    int transferred = 0;
    for (const CarmenScan& sc : scans) {
      Frame f = frameAt(sc.stamp, noise.apply(sc.odom));
      f.scan = toLaserScan(sc);
      const EngineStatistics st = e.process(f);
      if (!st.processed) continue;
      transferred += st.transferred;
      truth_and_odom[st.node_id] = {sc.pose, f.odom};
    }
    ASSERT_GT(transferred, 50);
    ASSERT_GT(e.memory().ltmSize(), 50u);
    GraphSnapshot g;
    std::map<NodeId, Pose2D> poses;
    ASSERT_TRUE(e.globalMap(&g, &poses).ok());
    ASSERT_EQ(g.nodes.size(), truth_and_odom.size());
    for (const auto& kv : e.memory().localMap().nodes) {  // the local map is served as it is
      EXPECT_EQ(poses.at(kv.first).x, e.poses().at(kv.first).x);
    }
    expectHalfTheOdometryAte(poses, truth_and_odom, "assembled");
  }  // the engine stores the map poses of its RAM nodes when it closes
  GraphSnapshot stored;
  ASSERT_TRUE(store->loadGraph(&stored).ok());
  for (const auto& kv : stored.nodes) EXPECT_TRUE(kv.second.has_map_pose) << "node " << kv.first;
  store.reset();
  for (const char* suffix : {"", "-wal", "-shm"}) std::remove((db + suffix).c_str());
}

// A second session (odometry reset, as after the robot was carried) keeps making nodes in a new map.
TEST(Engine, SecondSessionKeepsMakingNodes) {
  std::vector<CarmenScan> scans;
  ASSERT_TRUE(readCarmenLog(std::string(SPLAM_DATA_DIR) + "/carmen/aces-corrected.log.gz", &scans).ok());
  scans.resize(std::min<size_t>(scans.size(), 120));
  const std::string db = "/tmp/splam_engine_session_" + std::to_string(::getpid()) + ".db";
  for (const char* suffix : {"", "-wal", "-shm"}) std::remove((db + suffix).c_str());
  Status s;
  std::shared_ptr<SqliteStore> store(SqliteStore::open(db, SqliteStoreOptions(), &s).release());
  ASSERT_TRUE(store) << s.toString();
  Engine e(laserOnly(), store);
  ASSERT_TRUE(e.init(0.0).ok());
  std::map<MapId, int> nodes_per_map;
  for (size_t i = 0; i < scans.size(); ++i) {
    if (i == 60) e.newSession(scans[i].stamp);
    // Session 2's odometry starts again at zero (the first scan of the session is its origin).
    const Pose2D odom = i < 60 ? scans[i].odom : scans[60].odom.inverse() * scans[i].odom;
    Frame f = frameAt(scans[i].stamp, odom);
    f.scan = toLaserScan(scans[i]);
    const EngineStatistics st = e.process(f);
    if (st.processed) ++nodes_per_map[e.memory().mapId()];
  }
  ASSERT_EQ(nodes_per_map.size(), 2u);
  EXPECT_GT(nodes_per_map.begin()->second, 40);
  EXPECT_GT(nodes_per_map.rbegin()->second, 40) << "nodes in the second session";
  store.reset();
  for (const char* suffix : {"", "-wal", "-shm"}) std::remove((db + suffix).c_str());
}

/** The stored graph after a laser-only run over the first `n` ACES scans with seeded noise. */
GraphSnapshot runSegment(size_t n, const std::string& db) {
  std::vector<CarmenScan> scans;
  EXPECT_TRUE(readCarmenLog(std::string(SPLAM_DATA_DIR) + "/carmen/aces-corrected.log.gz", &scans).ok());
  scans.resize(std::min(scans.size(), n));
  for (const char* suffix : {"", "-wal", "-shm"}) std::remove((db + suffix).c_str());
  Status s;
  std::shared_ptr<SqliteStore> store(SqliteStore::open(db, SqliteStoreOptions(), &s).release());
  EngineConfig c = laserOnly();
  c.memory.time_limit = 0.0;  // transfers depend on measured time: off for a reproducible run
  Engine e(c, store);
  EXPECT_TRUE(e.init(0.0).ok());
  OdometryNoise noise(OdometryNoiseModel(), 11);
  for (const CarmenScan& sc : scans) {
    Frame f = frameAt(sc.stamp, noise.apply(sc.odom));
    f.scan = toLaserScan(sc);
    e.process(f);
  }
  GraphSnapshot g;
  EXPECT_TRUE(store->loadGraph(&g).ok());
  store.reset();
  for (const char* suffix : {"", "-wal", "-shm"}) std::remove((db + suffix).c_str());
  return g;
}

TEST(Engine, SameInputAndSeedGiveTheSameDatabaseGraph) {
  const std::string db = "/tmp/splam_engine_det_" + std::to_string(::getpid()) + ".db";
  const GraphSnapshot a = runSegment(80, db), b = runSegment(80, db);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  ASSERT_GT(a.nodes.size(), 50u);
  for (const auto& kv : a.nodes) {
    const GraphNode& o = b.nodes.at(kv.first);
    EXPECT_EQ(kv.second.pose.x, o.pose.x);
    EXPECT_EQ(kv.second.pose.theta, o.pose.theta);
    EXPECT_EQ(kv.second.weight, o.weight);
  }
  ASSERT_EQ(a.links.size(), b.links.size());
  for (size_t i = 0; i < a.links.size(); ++i) {
    EXPECT_EQ(a.links[i].from, b.links[i].from);
    EXPECT_EQ(a.links[i].type, b.links[i].type);
    EXPECT_EQ(a.links[i].transform.x, b.links[i].transform.x);
    EXPECT_EQ(a.links[i].information(0, 0), b.links[i].information(0, 0));
  }
}

}  // namespace
}  // namespace core
}  // namespace splam_mm
