// Scan-to-local-map registration (alignToLocalMap, the engine's `icp/neighbor_map_nodes`) against
// scan-to-scan ICP on real CARMEN scans: the neighbor transform between consecutive scans, from a
// noisy odometry guess, compared with the corrected log's poses.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "splam_mm/core/geometry/trajectory.h"
#include "splam_mm/core/laser/carmen_log.h"
#include "splam_mm/core/laser/icp2d.h"
#include "splam_mm/core/laser/proximity_detection.h"

using namespace splam_mm::core;

namespace {

struct SegmentErrors {
  double scan_to_scan = 0.0, scan_to_map = 0.0;  // mean translation error (m)
  int pairs = 0, rejected = 0;
};

// Pairs (i - 1, i) for i in [first + 1, first + count]; each ICP starts from the noisy odometry
// (seed 1) between the two scans. The local map holds the `k` scans before i at the poses chained
// from the scan-to-map results (the engine's optimized poses, without loop closures).
SegmentErrors segmentErrors(const std::string& log, size_t first, size_t count, size_t k) {
  std::vector<CarmenScan> raw;
  EXPECT_TRUE(readCarmenLog(std::string(SPLAM_DATA_DIR) + "/carmen/" + log, &raw).ok());
  EXPECT_GT(raw.size(), first + count);
  std::map<NodeId, LaserScan2D> scans;
  OdometryNoise noise(OdometryNoiseModel(), 1);
  std::vector<Pose2D> odom;
  for (size_t i = 0; i <= first + count && i < raw.size(); ++i) {
    odom.push_back(noise.apply(raw[i].odom));
    scans[static_cast<NodeId>(i)] = toLaserScan(raw[i]);
  }
  const ScanProvider provider = [&](NodeId id) { return &scans.at(id); };
  const Icp2D icp{IcpConfig()};
  std::map<NodeId, Pose2D> est{{static_cast<NodeId>(first), raw[first].pose}};
  SegmentErrors e;
  for (size_t i = first + 1; i <= first + count && i < raw.size(); ++i) {
    const Pose2D truth = raw[i - 1].pose.inverse() * raw[i].pose;
    const Pose2D guess = odom[i - 1].inverse() * odom[i];
    IcpResult ss, sm;
    EXPECT_TRUE(icp.align(scans[i - 1], scans[i], guess, &ss).ok());
    std::vector<NodeId> map;
    for (size_t j = i; j > first && map.size() < k; --j) map.push_back(static_cast<NodeId>(j - 1));
    EXPECT_TRUE(alignToLocalMap(icp, map, map.front(), est, provider, scans[i], guess, &sm).ok());
    const NodeId id = static_cast<NodeId>(i);
    est[id] = est[id - 1] * (sm.accepted ? sm.transform : guess);
    if (!ss.accepted || !sm.accepted) {
      ++e.rejected;
      continue;
    }
    e.scan_to_scan += translationDistance(ss.transform, truth);
    e.scan_to_map += translationDistance(sm.transform, truth);
    ++e.pairs;
  }
  e.scan_to_scan /= std::max(1, e.pairs);
  e.scan_to_map /= std::max(1, e.pairs);
  std::printf("%s [%zu, %zu] k %zu: %d pairs (%d rejected), mean error scan to scan %.4f m, scan to map %.4f m\n",
              log.c_str(), first, first + count, k, e.pairs, e.rejected, e.scan_to_scan, e.scan_to_map);
  return e;
}

}  // namespace

TEST(LocalMapRegistration, CloserToTheCorrectedPosesThanScanToScan) {
  for (const char* log : {"aces-corrected.log.gz", "csail-corrected.log.gz"}) {
    for (size_t k : {3u, 5u}) {
      const SegmentErrors e = segmentErrors(log, 20, 150, k);
      EXPECT_GT(e.pairs, 100);
      EXPECT_LT(e.scan_to_map, e.scan_to_scan) << log << " k " << k;
    }
  }
}

// One node in the local map: the same registration as scan to scan.
TEST(LocalMapRegistration, OneNodeIsScanToScan) {
  const SegmentErrors e = segmentErrors("aces-corrected.log.gz", 20, 30, 1);
  EXPECT_GT(e.pairs, 20);
  EXPECT_NEAR(e.scan_to_map, e.scan_to_scan, 1e-9);
}

TEST(LocalMapRegistration, MissingPoseIsAnError) {
  std::map<NodeId, LaserScan2D> scans{{1, LaserScan2D()}};
  const ScanProvider provider = [&](NodeId id) { return &scans.at(id); };
  IcpResult r;
  const Status s = alignToLocalMap(Icp2D(), {1, 2}, 1, {{1, Pose2D()}}, provider, LaserScan2D(), Pose2D(), &r);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
}
