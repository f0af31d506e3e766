// A recorded database reopened the way splam_export and the Slam nodelet reopen it (an Engine on
// the store, init): its global map and grid must be in the run's map frame, the frame in which the
// run's waypoints and the live get_map were expressed, i.e. at the stored map poses.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "splam_mm/core/engine.h"
#include "splam_mm/core/geometry/trajectory.h"
#include "splam_mm/core/laser/carmen_log.h"
#include "splam_mm/core/memory/sqlite_store.h"

namespace splam_mm {
namespace core {
namespace {

struct Recorded {
  std::map<NodeId, Pose2D> live;    // the live engine's global map at the end of the run
  OccupancyGrid live_grid;          // its global grid
  std::map<NodeId, Pose2D> stored;  // map_x, map_y, map_theta of every node after the run
  size_t ltm_at_end = 0;
};

void removeDb(const std::string& db) {
  for (const char* suffix : {"", "-wal", "-shm"}) std::remove((db + suffix).c_str());
}

// A laser-only run over the first `n` ACES scans with seeded odometry noise, T = time_limit.
Recorded record(const std::string& db, size_t n, double time_limit) {
  Recorded r;
  std::vector<CarmenScan> scans;
  EXPECT_TRUE(readCarmenLog(std::string(SPLAM_DATA_DIR) + "/carmen/aces-corrected.log.gz", &scans).ok());
  scans.resize(std::min(scans.size(), n));
  removeDb(db);
  Status s;
  std::shared_ptr<SqliteStore> store(SqliteStore::open(db, SqliteStoreOptions(), &s).release());
  EXPECT_TRUE(store) << s.toString();
  if (!store) return r;
  EngineConfig c;
  c.use_vision = false;
  c.acquisition_period = 0.0;
  c.memory.time_limit = time_limit;
  {
    Engine e(c, store);
    EXPECT_TRUE(e.init(0.0).ok());
    OdometryNoise noise(OdometryNoiseModel(), 5);
    for (const CarmenScan& sc : scans) {
      Frame f;
      f.stamp = sc.stamp;
      f.odom = noise.apply(sc.odom);
      f.scan = toLaserScan(sc);
      e.process(f);
    }
    GraphSnapshot g;
    EXPECT_TRUE(e.globalMap(&g, &r.live).ok());
    EXPECT_TRUE(e.occupancyGrid(true, &r.live_grid).ok());
    r.ltm_at_end = e.memory().ltmSize();
  }  // closing stores the map poses of the nodes in RAM
  GraphSnapshot stored;
  EXPECT_TRUE(store->loadGraph(&stored).ok());
  for (const auto& kv : stored.nodes) {
    EXPECT_TRUE(kv.second.has_map_pose) << "node " << kv.first;
    if (kv.second.has_map_pose) r.stored[kv.first] = kv.second.map_pose;
  }
  return r;
}

// The largest position (m) and heading (rad) difference over the nodes of `a`, all present in `b`.
std::pair<double, double> largestDifference(const std::map<NodeId, Pose2D>& a, const std::map<NodeId, Pose2D>& b) {
  double dp = 0.0, dt = 0.0;
  for (const auto& kv : a) {
    auto it = b.find(kv.first);
    if (it == b.end()) {
      ADD_FAILURE() << "node " << kv.first << " missing";
      continue;
    }
    dp = std::max(dp, std::hypot(kv.second.x - it->second.x, kv.second.y - it->second.y));
    dt = std::max(dt, std::abs(std::remainder(kv.second.theta - it->second.theta, 2 * M_PI)));
  }
  return {dp, dt};
}

void expectReopenedAgrees(double time_limit, const char* what) {
  const std::string db = "/tmp/splam_reopen_" + std::to_string(::getpid()) + ".db";
  const Recorded r = record(db, 150, time_limit);
  ASSERT_GT(r.stored.size(), 100u);
  ASSERT_EQ(r.live.size(), r.stored.size()) << "one connected map of every node";
  // The nodes that stayed in RAM were stored with the live poses; those that left earlier with the
  // poses they had then, which the end of the run refined a little.
  // (measured: 0.027 m / 0.0034 rad all in WM, 0.069 m / 0.031 rad mostly in LTM).
  const auto live_vs_stored = largestDifference(r.live, r.stored);
  EXPECT_LT(live_vs_stored.first, 0.15) << what;
  EXPECT_LT(live_vs_stored.second, 0.05) << what;
  // Reopened as splam_export does (read-only, the default configuration, no vision).
  Status s;
  SqliteStoreOptions ro;
  ro.read_only = true;
  std::shared_ptr<SqliteStore> store(SqliteStore::open(db, ro, &s).release());
  ASSERT_TRUE(store) << s.toString();
  EngineConfig c;
  c.use_vision = false;
  Engine e(c, store);
  ASSERT_TRUE(e.init(0.0).ok());
  GraphSnapshot g;
  std::map<NodeId, Pose2D> reopened;
  ASSERT_TRUE(e.globalMap(&g, &reopened).ok());
  ASSERT_EQ(reopened.size(), r.stored.size());
  // The same map as the live one at the end of the run (same poses, same anchoring), hence within
  // the refinement above of the stored map poses.
  const auto vs_stored = largestDifference(reopened, r.stored), vs_live = largestDifference(reopened, r.live);
  EXPECT_LT(vs_live.first, 1e-6) << what << ": node poses vs the live global map";
  EXPECT_LT(vs_live.second, 1e-6) << what;
  EXPECT_LT(vs_stored.first, 0.15) << what << ": node poses vs stored map poses";
  EXPECT_LT(vs_stored.second, 0.05) << what;
  std::printf("[%s] largest difference live/stored %.4f m %.5f rad, reopened/stored %.4f m %.5f rad, "
              "reopened/live %.4f m %.5f rad (%zu nodes, %zu in LTM at the end)\n",
              what, live_vs_stored.first, live_vs_stored.second, vs_stored.first, vs_stored.second,
              vs_live.first, vs_live.second, r.stored.size(), r.ltm_at_end);
  // The exported grid covers the same map-frame area as the live one (its corner within 2 cells).
  OccupancyGrid grid;
  ASSERT_TRUE(e.occupancyGrid(true, &grid).ok());
  const double cell = r.live_grid.resolution;
  EXPECT_NEAR(grid.origin_x, r.live_grid.origin_x, 2 * cell) << what;
  EXPECT_NEAR(grid.origin_y, r.live_grid.origin_y, 2 * cell) << what;
  EXPECT_NEAR(grid.width, r.live_grid.width, 4) << what;
  EXPECT_NEAR(grid.height, r.live_grid.height, 4) << what;
  store.reset();
  removeDb(db);
}

TEST(EngineReopen, EveryNodeInWorkingMemory) { expectReopenedAgrees(0.0, "all in WM"); }

TEST(EngineReopen, MostNodesInLongTermMemory) { expectReopenedAgrees(0.001, "most in LTM"); }

}  // namespace
}  // namespace core
}  // namespace splam_mm
