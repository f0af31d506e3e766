// splam_replay --rpe-pairs N: where the relative pose error comes from. The pairs of the RPE (for
// each node i, the first later node j at least 1 m of ground-truth travel away, as
// relativePoseError) are recomputed; prints their distribution (mean, median, p90, p99, max, the
// share of the error sum carried by the worst 5% / 10% of pairs, the mean without the worst 5%),
// the mean |along| / |lateral| components of the error (in the frame of the true displacement) and
// the mean error a pure heading error at i would give (|true displacement| * |rotation error|),
// then the N worst pairs with the links lying between them: the neighbor links i..j (count, worst
// translation error against ground truth) and every loop / proximity link with an end in [i, j]
// (ids, type, translation / rotation error).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "splam_mm/core/geometry/trajectory.h"
#include "splam_mm/core/memory/graph.h"
#include "replay_link_errors.h"

namespace splam_mm {
namespace tools {

struct RpePair {
  size_t i = 0, j = 0;
  double err = 0.0, along = 0.0, lateral = 0.0, rot_deg = 0.0, length = 0.0;
};

/** ids / est / gt: the scored nodes in order (equal sizes). */
inline std::vector<RpePair> rpePairs(const std::vector<core::Pose2D>& est, const std::vector<core::Pose2D>& gt) {
  std::vector<RpePair> out;
  const size_t n = std::min(est.size(), gt.size());
  for (const auto& ij : core::relativePosePairs(std::vector<core::Pose2D>(gt.begin(), gt.begin() + n))) {
    const size_t i = ij.first, j = ij.second;
    const core::Pose2D g = gt[i].inverse() * gt[j], m = est[i].inverse() * est[j];
    RpePair p;
    p.i = i;
    p.j = j;
    p.length = std::hypot(g.x, g.y);
    const double ux = p.length > 0 ? g.x / p.length : 1.0, uy = p.length > 0 ? g.y / p.length : 0.0;
    const double dx = m.x - g.x, dy = m.y - g.y;  // in frame i, as (g^-1 m) up to the rotation of g
    p.err = std::hypot(dx, dy);
    p.along = dx * ux + dy * uy;
    p.lateral = -dx * uy + dy * ux;
    p.rot_deg = std::abs(core::normalizeAngle(m.theta - g.theta)) * 180.0 / M_PI;
    out.push_back(p);
  }
  return out;
}

inline void printLinksBetween(const core::GraphSnapshot& graph, const std::map<core::NodeId, core::Pose2D>& truth,
                              core::NodeId lo, core::NodeId hi) {
  size_t neighbors = 0;
  double worst_neighbor = 0.0;
  for (const core::Link& l : graph.links) {
    const bool in = (l.from >= lo && l.from <= hi) || (l.to >= lo && l.to <= hi);
    auto a = truth.find(l.from), b = truth.find(l.to);
    if (!in || a == truth.end() || b == truth.end()) continue;
    const core::Pose2D e = (a->second.inverse() * b->second).inverse() * l.transform;
    if (core::isNeighborLink(l.type)) {
      if (l.from < lo || l.to > hi) continue;
      ++neighbors;
      worst_neighbor = std::max(worst_neighbor, std::hypot(e.x, e.y));
      continue;
    }
    std::printf("      %6llu -> %6llu %-12s %7.3f m %6.2f deg\n", static_cast<unsigned long long>(l.from),
                static_cast<unsigned long long>(l.to), core::linkTypeName(l.type), std::hypot(e.x, e.y),
                std::abs(e.theta) * 180.0 / M_PI);
  }
  std::printf("      neighbor links inside: %zu, worst %.3f m\n", neighbors, worst_neighbor);
}

inline void printRpePairs(const core::GraphSnapshot& graph, const std::vector<core::NodeId>& ids,
                          const std::vector<core::Pose2D>& est, const std::vector<core::Pose2D>& gt, int worst) {
  std::vector<RpePair> pairs = rpePairs(est, gt);
  if (pairs.empty() || ids.size() < est.size()) return;
  std::vector<double> e, along, lateral, heading;
  for (const RpePair& p : pairs) {
    e.push_back(p.err);
    along.push_back(std::abs(p.along));
    lateral.push_back(std::abs(p.lateral));
    heading.push_back(p.length * p.rot_deg * M_PI / 180.0);
  }
  std::vector<double> sorted = e;
  std::sort(sorted.begin(), sorted.end(), std::greater<double>());
  double total = 0.0, top5 = 0.0, top10 = 0.0;
  const size_t n5 = (sorted.size() + 19) / 20, n10 = (sorted.size() + 9) / 10;
  for (size_t k = 0; k < sorted.size(); ++k) {
    total += sorted[k];
    if (k < n5) top5 += sorted[k];
    if (k < n10) top10 += sorted[k];
  }
  std::printf("RPE pairs: %zu, mean %.4f, median %.4f, p90 %.4f, p99 %.4f, max %.4f m; worst 5%% carry %.1f%%, "
              "worst 10%% %.1f%% of the sum; mean without the worst 5%% %.4f m\n",
              e.size(), meanOf(e), quantile(e, 0.5), quantile(e, 0.9), quantile(e, 0.99), sorted[0],
              100.0 * top5 / total, 100.0 * top10 / total, (total - top5) / (e.size() - n5));
  std::printf("RPE components: |along| %.4f, |lateral| %.4f m; heading error x length %.4f m\n", meanOf(along),
              meanOf(lateral), meanOf(heading));
  std::map<core::NodeId, core::Pose2D> truth;
  for (size_t k = 0; k < ids.size() && k < gt.size(); ++k) truth[ids[k]] = gt[k];
  std::sort(pairs.begin(), pairs.end(), [](const RpePair& a, const RpePair& b) { return a.err > b.err; });
  if (worst > 0) std::printf("worst RPE pairs (node i -> j, error m, along / lateral m, rot deg; links in [i, j]):\n");
  for (int k = 0; k < worst && k < static_cast<int>(pairs.size()); ++k) {
    const RpePair& p = pairs[k];
    std::printf("  %6llu -> %6llu %7.4f %+7.4f / %+7.4f %6.2f\n", static_cast<unsigned long long>(ids[p.i]),
                static_cast<unsigned long long>(ids[p.j]), p.err, p.along, p.lateral, p.rot_deg);
    printLinksBetween(graph, truth, ids[p.i], ids[p.j]);
  }
}

}  // namespace tools
}  // namespace splam_mm
