// splam_scan_check's two measurements of what a reference trajectory allows (issue 5, the RPE floor):
//
// scanConsistency: how far each scan sits from where its neighbours' reference poses put it. Scan i
// is registered, from its reference pose, against the merged scans i-K..i-1 and i+1..i+K placed at the
// current poses (ICP; optionally followed by a fine correlative search on the likelihood field of
// that merged map, the kind of matcher GMapping uses). Its correction is c_i = P_i^-1 * registered_i.
// A pass moves every pose by damping * c_i at once (Jacobi); further passes repeat it from the moved
// poses, which converges towards a trajectory the scans agree with. Per pass: the corrections and the
// poses after it.
//
// fusionOracle: the best a neighbor chain can do with these registrations. Each step's increment is
// a fixed per-axis blend w * icp + (1 - w) * odom (x, y in the step's frame, theta), chained from the
// first pose and scored by relativePoseError against the truth; the weights are searched on a grid
// with the truth known (an oracle no estimator has). Returns the grid point of lowest RPE.
#pragma once

#include <map>
#include <vector>

#include "splam_mm/core/geometry/trajectory.h"
#include "splam_mm/core/laser/correlative_matcher.h"
#include "splam_mm/core/laser/icp2d.h"
#include "splam_mm/core/laser/proximity_detection.h"

namespace splam_mm {
namespace tools {

struct ScanConsistencyConfig {
  core::IcpConfig icp;
  int neighbors = 2;                  // K scans on each side
  int passes = 1;
  double damping = 1.0;               // share of the correction applied per pass (0, 1]
  double likelihood_resolution = 0.0; // m: > 0 refines each ICP pose on a likelihood grid this fine
  double likelihood_sigma = 0.05;     // m: that field's standard deviation
};

struct ScanCorrection {
  core::Pose2D correction;            // registered pose of the scan in its current pose's frame
  double translation_constraint = 0.0;
  bool accepted = false;              // false: the registration failed, the pose does not move
};

struct ScanConsistencyPass {
  std::vector<ScanCorrection> corrections;
  std::vector<core::Pose2D> poses;    // after the pass
};

namespace detail {

inline bool registerScan(const ScanConsistencyConfig& cfg, const core::Icp2D& icp,
                         const std::vector<core::LaserScan2D>& scans, const std::vector<core::Pose2D>& cur,
                         int i, ScanCorrection* out) {
  using core::NodeId;
  const int n = static_cast<int>(scans.size());
  std::vector<NodeId> nodes;
  for (int k = 1; k <= cfg.neighbors; ++k) {
    if (i - k >= 0) nodes.push_back(i - k);
    if (i + k < n) nodes.push_back(i + k);
  }
  if (nodes.empty()) return false;
  std::map<NodeId, core::Pose2D> poses;
  for (NodeId id : nodes) poses[id] = cur[id];
  const core::ScanProvider provider = [&scans](NodeId id) {
    return id >= 0 && id < static_cast<NodeId>(scans.size()) ? &scans[id] : nullptr;
  };
  const NodeId frame = nodes.front();
  const core::LaserScan2D map = core::mergeGroupScans(nodes, frame, poses, -1.0, provider);
  core::IcpResult r;
  core::Status st = icp.align(map, scans[i], cur[frame].inverse() * cur[i], &r);
  if (!st.ok() || !r.accepted) return false;
  core::Pose2D registered = r.transform;
  if (cfg.likelihood_resolution > 0.0) {
    core::CorrelativeConfig cc;
    cc.resolution = cfg.likelihood_resolution;
    cc.window_translation = 0.1;
    cc.window_rotation = 0.0175;
    cc.angular_step = 0.0175 / 8;
    cc.sigma = cfg.likelihood_sigma;
    cc.max_points = 1000;
    cc.min_score = 0.0;
    cc.max_ambiguity = 1.0;
    core::CorrelativeResult cr;
    st = core::CorrelativeMatcher(cc).match(map, scans[i], registered, &cr);
    if (!st.ok()) return false;
    registered = cr.transform;
  }
  out->correction = cur[i].inverse() * (cur[frame] * registered);
  out->translation_constraint = r.translation_constraint;
  out->accepted = true;
  return true;
}

}  // namespace detail

/** scans[i] taken at reference[i] (equal sizes). */
inline std::vector<ScanConsistencyPass> scanConsistency(const std::vector<core::LaserScan2D>& scans,
                                                        const std::vector<core::Pose2D>& reference,
                                                        const ScanConsistencyConfig& cfg) {
  std::vector<ScanConsistencyPass> out;
  if (scans.size() != reference.size() || cfg.neighbors < 1 || !(cfg.damping > 0.0)) return out;
  const core::Icp2D icp(cfg.icp);
  std::vector<core::Pose2D> cur = reference;
  for (int pass = 0; pass < cfg.passes; ++pass) {
    ScanConsistencyPass p;
    p.corrections.resize(scans.size());
    p.poses = cur;
    for (size_t i = 0; i < scans.size(); ++i) {
      ScanCorrection& c = p.corrections[i];
      if (!detail::registerScan(cfg, icp, scans, cur, static_cast<int>(i), &c)) continue;
      const core::Pose2D& d = c.correction;
      p.poses[i] = cur[i] * core::Pose2D(cfg.damping * d.x, cfg.damping * d.y, cfg.damping * d.theta);
    }
    cur = p.poses;
    out.push_back(std::move(p));
  }
  return out;
}

struct FusionOracle {
  double w_x = 1.0, w_y = 1.0, w_theta = 1.0;  // weight of the registration per axis
  core::RelativeError rpe;
};

/** icp[k], odom[k]: increments from pose k to k + 1 (truth.size() - 1 each). */
inline FusionOracle fusionOracle(const std::vector<core::Pose2D>& icp, const std::vector<core::Pose2D>& odom,
                                 const std::vector<core::Pose2D>& truth,
                                 const std::vector<double>& grid = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7,
                                                                    0.8, 0.9, 1.0}) {
  FusionOracle best;
  best.rpe.trans_mean = -1.0;
  if (icp.size() != odom.size() || icp.size() + 1 != truth.size() || truth.empty()) return best;
  std::vector<core::Pose2D> chained(truth.size());
  for (double wx : grid) {
    for (double wy : grid) {
      for (double wt : grid) {
        chained[0] = truth[0];
        for (size_t k = 0; k < icp.size(); ++k) {
          const core::Pose2D step(wx * icp[k].x + (1 - wx) * odom[k].x, wy * icp[k].y + (1 - wy) * odom[k].y,
                                  wt * icp[k].theta + (1 - wt) * odom[k].theta);
          chained[k + 1] = chained[k] * step;
        }
        const core::RelativeError e = core::relativePoseError(chained, truth);
        if (best.rpe.trans_mean < 0.0 || e.trans_mean < best.rpe.trans_mean) best = FusionOracle{wx, wy, wt, e};
      }
    }
  }
  return best;
}

}  // namespace tools
}  // namespace splam_mm
