// splam_replay --link-errors: the error of every graph link against ground truth, by link type.
// For a link a -> b with transform Z and truth Ta, Tb: e = log((Ta^-1 Tb)^-1 Z). Prints count,
// mean / median / p90 translation error (m), mean rotation error (deg) and the mean chi2
// e^T Omega e with the link's own information (about 3 when the information is right); neighbor
// links also show the noisy odometry's error between the same nodes; the last two columns split the
// chi2 into the translation and rotation marginals (about 2 and 1 when the information is right). `worst` > 0 also lists the
// `worst` loop / proximity links with the largest translation error (ids, error, chi2).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "splam_mm/core/memory/graph.h"
#include "sample_stats.h"

namespace splam_mm {
namespace tools {

struct LinkErrorRow {
  std::vector<double> trans, rot_deg, chi2, odom_trans, chi2_xy, chi2_th;
};

inline double meanOf(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

/** truth / odom: per node id (nodes missing from either are skipped). */
inline void printLinkErrors(const core::GraphSnapshot& graph, const std::map<core::NodeId, core::Pose2D>& truth,
                            const std::map<core::NodeId, core::Pose2D>& odom, int worst = 0) {
  std::map<core::LinkType, LinkErrorRow> rows;
  std::vector<std::pair<double, const core::Link*>> loop_errors;
  for (const core::Link& l : graph.links) {
    auto a = truth.find(l.from), b = truth.find(l.to);
    if (a == truth.end() || b == truth.end()) continue;
    const core::Pose2D rel = a->second.inverse() * b->second;
    const core::Pose2D e = rel.inverse() * l.transform;
    const Eigen::Vector3d v(e.x, e.y, e.theta);
    LinkErrorRow& row = rows[l.type];
    row.trans.push_back(std::hypot(e.x, e.y));
    row.rot_deg.push_back(std::abs(e.theta) * 180.0 / M_PI);
    row.chi2.push_back(v.dot(l.information * v));
    const Eigen::Matrix3d cov = l.information.inverse();  // marginals: translation, rotation
    row.chi2_xy.push_back(v.head<2>().dot(cov.topLeftCorner<2, 2>().inverse() * v.head<2>()));
    row.chi2_th.push_back(e.theta * e.theta / cov(2, 2));
    if (!core::isNeighborLink(l.type)) loop_errors.push_back({row.trans.back(), &l});
    auto oa = odom.find(l.from), ob = odom.find(l.to);
    if (core::isNeighborLink(l.type) && oa != odom.end() && ob != odom.end()) {
      const core::Pose2D eo = rel.inverse() * (oa->second.inverse() * ob->second);
      row.odom_trans.push_back(std::hypot(eo.x, eo.y));
    }
  }
  std::printf("link errors against ground truth (m, deg):\n");
  std::printf("  %-16s %6s %8s %8s %8s %8s %10s %10s %8s %8s\n", "type", "count", "mean", "median", "p90", "rot",
              "chi2 mean", "odom mean", "chi2 xy", "chi2 th");
  for (const auto& kv : rows) {
    const LinkErrorRow& r = kv.second;
    std::printf("  %-16s %6zu %8.4f %8.4f %8.4f %8.3f %10.2f %10.4f %8.2f %8.2f\n", core::linkTypeName(kv.first),
                r.trans.size(), meanOf(r.trans), quantile(r.trans, 0.5), quantile(r.trans, 0.9), meanOf(r.rot_deg),
                meanOf(r.chi2), meanOf(r.odom_trans), meanOf(r.chi2_xy), meanOf(r.chi2_th));
  }
  std::sort(loop_errors.begin(), loop_errors.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  if (worst > 0) std::printf("worst loop / proximity links (from -> to, type, error m, rot deg, chi2):\n");
  for (int k = 0; k < worst && k < static_cast<int>(loop_errors.size()); ++k) {
    const core::Link& l = *loop_errors[k].second;
    const core::Pose2D e = (truth.at(l.from).inverse() * truth.at(l.to)).inverse() * l.transform;
    const Eigen::Vector3d v(e.x, e.y, e.theta);
    std::printf("  %6llu -> %6llu %-16s %8.3f %7.2f %9.1f\n", static_cast<unsigned long long>(l.from),
                static_cast<unsigned long long>(l.to), core::linkTypeName(l.type), loop_errors[k].first,
                std::abs(e.theta) * 180.0 / M_PI, v.dot(l.information * v));
  }
}

}  // namespace tools
}  // namespace splam_mm
