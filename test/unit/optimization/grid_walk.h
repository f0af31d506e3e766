// Test helpers: a seeded random walk on a grid that revisits places, and its pose graph.
// gridWalk: the ground truth (0.5 m steps, a quarter turn with probability 0.1, turning back
// whenever |x| or |y| exceeds `half_extent`).
// walkGraph: nodes 1..N from chained odometry (`measure(i, i + 1) * drift`), then `loops`
// proximity links `measure(a, b)` between random nodes at least 20 apart and within 1 m.
// Both draw only uniform numbers from `rng`, in the order of the loops they replaced.
#pragma once

#include <cmath>
#include <cstdlib>
#include <functional>
#include <random>
#include <vector>

#include "splam_mm/core/optimization/pose_graph.h"

namespace splam_mm {
namespace core {
namespace test {

inline std::vector<Pose2D> gridWalk(std::mt19937* rng, int nodes, double half_extent) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Pose2D> truth;
  Pose2D p;
  for (int i = 0; i < nodes; ++i) {
    truth.push_back(p);
    double turn = u(*rng) < 0.1 ? (u(*rng) < 0.5 ? M_PI / 2 : -M_PI / 2) : 0.0;
    if (std::abs(p.x) > half_extent || std::abs(p.y) > half_extent) turn = M_PI / 2;
    p = p * Pose2D(0.5, 0.0, turn);
  }
  return truth;
}

inline PoseGraph2D walkGraph(const std::vector<Pose2D>& truth, std::mt19937* rng, const Eigen::Matrix3d& info,
                             const std::function<Pose2D(int, int)>& measure, const Pose2D& drift, int loops) {
  const int n = static_cast<int>(truth.size());
  PoseGraph2D g;
  Pose2D est;
  for (int i = 0; i < n; ++i) {
    g.poses[i + 1] = est;
    if (i + 1 == n) break;
    const Pose2D z = measure(i, i + 1) * drift;
    g.links.emplace_back(i + 1, i + 2, LinkType::kNeighbor, z, info);
    est = est * z;
  }
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int added = 0, tries = 0; added < loops && tries < 1000000; ++tries) {
    const int a = static_cast<int>(u(*rng) * n), b = static_cast<int>(u(*rng) * n);
    if (std::abs(a - b) < 20 || translationDistance(truth[a], truth[b]) > 1.0) continue;
    g.links.emplace_back(a + 1, b + 1, LinkType::kProximity, measure(a, b), info);
    ++added;
  }
  return g;
}

}  // namespace test
}  // namespace core
}  // namespace splam_mm
