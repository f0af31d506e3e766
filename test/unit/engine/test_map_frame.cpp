// The map frame stays put (issue 16, Engine::stableFrame): the optimizer holds the newest node
// fixed, so each correction moves the past; the engine re-expresses the result so that the map's
// old nodes keep their poses and the correction moves the robot (map_to_odom) instead. The map
// poses that nodes take with them to LTM at different times are then poses of one frame: the map
// assembled from them agrees with the ground truth, and two consecutive nodes, whatever iteration
// stored them, lie about one odometry step apart (a loop closure that LTM nodes cannot follow
// leaves a step of its own). Before the fix the frame followed each correction, and nodes stored
// before and after one were metres apart (3-4% of the steps in a three-session simulated run).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "engine/carmen_fixture.h"
#include "splam_mm/core/geometry/trajectory.h"

namespace splam_mm {
namespace core {
namespace {

struct FrameRun {
  int loop_corrections = 0;  // proximity links made
  size_t ltm = 0;
  int stored_steps = 0;      // consecutive stored map poses compared
  int jumps = 0;             // of them, steps that differ from the odometry step by > 1 m
  double worst = 0.0;        // m
  double map_to_odom_travel = 0.0;  // m: how far the corrections moved the robot in the map frame
  double stored_ate = 0.0;  // m: ATE of the stored map poses against the log's corrected poses
};

/** ACES with noisy odometry and T = 1 ms: every iteration is over T, so nodes leave WM (with the
 *  map pose of that iteration) throughout the log while proximity links keep correcting it. */
FrameRun runAces(int noise_seed) {
  FrameRun out;
  const std::vector<CarmenScan> scans = test::carmenScans("aces");
  const std::string db = "/tmp/splam_engine_frame_" + std::to_string(::getpid()) + ".db";
  std::shared_ptr<SqliteStore> store = test::freshStore(db);
  if (!store) return out;
  const EngineConfig c = test::carmenLaserConfig(0.001);
  std::map<NodeId, Pose2D> truth;  // the log's corrected pose of each node
  {
    Engine e(c, store);
    EXPECT_TRUE(e.init(0.0).ok());
    OdometryNoise noise(OdometryNoiseModel(), noise_seed);
    Pose2D last_correction;
    for (const CarmenScan& sc : scans) {
      Frame f;
      f.stamp = sc.stamp;
      f.odom = noise.apply(sc.odom);
      f.scan = toLaserScan(sc);
      const EngineStatistics st = e.process(f);
      if (!st.processed) continue;
      truth[st.node_id] = sc.pose;
      out.loop_corrections += st.proximity_links;
      out.map_to_odom_travel += (st.map_to_odom.translation() - last_correction.translation()).norm();
      last_correction = st.map_to_odom;
    }
    out.ltm = e.memory().ltmSize();
  }  // closing stores the map poses of the nodes still in RAM
  GraphSnapshot stored;
  EXPECT_TRUE(store->loadGraph(&stored).ok());
  std::vector<Pose2D> est, gt;
  const GraphNode* prev = nullptr;
  for (const auto& kv : stored.nodes) {  // ascending ids: the robot's path
    const GraphNode& n = kv.second;
    if (!n.has_map_pose) continue;
    if (truth.count(n.id)) est.push_back(n.map_pose), gt.push_back(truth.at(n.id));
    if (prev && prev->map_id == n.map_id) {
      const double odom_step = (n.pose.translation() - prev->pose.translation()).norm();
      const double map_step = (n.map_pose.translation() - prev->map_pose.translation()).norm();
      const double d = std::fabs(map_step - odom_step);
      ++out.stored_steps;
      out.jumps += d > 1.0;
      out.worst = std::max(out.worst, d);
    }
    prev = &n;
  }
  out.stored_ate = absoluteTrajectoryError(est, gt);
  store.reset();
  test::removeDatabase(db);
  return out;
}

// Measured on noise seeds 2 and 3: stored map poses ATE 0.28 / 0.46 m and 0 + 2 steps
// over 1 m; with the frame following each correction 1.01 / 0.74 m and 5 + 1; with the previous
// rule (the oldest node of the last optimization kept its pose, a retrieved one moved) 1.24 /
// 0.72 m and 4 + 1.
TEST(EngineMapFrame, NodesStoredAtDifferentTimesShareOneFrame) {
  int jumps = 0;
  for (int seed : {2, 3}) {
    const FrameRun r = runAces(seed);
    std::printf("seed %d: %d proximity links, LTM %zu, %d stored steps, %d over 1 m (worst %.2f m), "
                "map_to_odom moved %.1f m, stored map poses ATE %.3f m\n",
                seed, r.loop_corrections, r.ltm, r.stored_steps, r.jumps, r.worst, r.map_to_odom_travel,
                r.stored_ate);
    ASSERT_GT(r.ltm, 300u);             // memory management stored most of the map during the run
    ASSERT_GT(r.loop_corrections, 20);  // and loops were closed after nodes had left
    ASSERT_GT(r.stored_steps, 300);
    EXPECT_GT(r.map_to_odom_travel, 2.0);  // the corrections were taken up by the robot's pose
    EXPECT_LT(r.stored_ate, 0.6) << "seed " << seed;
    jumps += r.jumps;
  }
  EXPECT_LE(jumps, 3);
}

}  // namespace
}  // namespace core
}  // namespace splam_mm
