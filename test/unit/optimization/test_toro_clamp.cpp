// TORO's step on links whose information couples translation and heading (ICP links: the real
// aces local map has y-theta correlations ~0.6), with both clamps (TORO's per-axis clamp, the
// default, and the principal-direction clamp capped per axis): chi2 must decrease with more passes
// and end within 3x the exact minimum. The divergence the per-axis cap removes was measured on the
// real aces graph (README), not reproduced by this synthetic one (without the cap the principal
// clamp converges here too: 283 / 258 / 249 / 246 at 25 / 50 / 100 / 200 passes, exact 202.8).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "splam_mm/core/optimization/graph_optimizer.h"

using namespace splam_mm::core;

namespace {

// A 300-node random walk on a 10 x 10 m grid revisiting places (seeded), 60 loop links; every
// link's information has the y-theta correlation `rho` of the aces ICP links.
PoseGraph2D coupledWalk(double rho) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Pose2D> truth;
  Pose2D p;
  for (int i = 0; i < 300; ++i) {
    truth.push_back(p);
    double turn = u(rng) < 0.1 ? (u(rng) < 0.5 ? M_PI / 2 : -M_PI / 2) : 0.0;
    if (std::abs(p.x) > 4.5 || std::abs(p.y) > 4.5) turn = M_PI / 2;
    p = p * Pose2D(0.5, 0.0, turn);
  }
  Eigen::Matrix3d info;
  const double yy = 1900.0, tt = 20000.0;
  info << 260.0, 0.0, 0.0, 0.0, yy, rho * std::sqrt(yy * tt), 0.0, rho * std::sqrt(yy * tt), tt;
  const Eigen::Matrix3d cov_sqrt = Eigen::LLT<Eigen::Matrix3d>(info.inverse()).matrixL();
  auto noisy = [&](int a, int b) {
    const Eigen::Vector3d e = cov_sqrt * Eigen::Vector3d(n(rng), n(rng), n(rng));
    return truth[a].inverse() * truth[b] * Pose2D(e(0), e(1), e(2));
  };
  PoseGraph2D g;
  Pose2D est;
  for (int i = 0; i < 300; ++i) {
    g.poses[i + 1] = est;
    if (i + 1 == 300) break;
    const Pose2D z = noisy(i, i + 1) * Pose2D(0.01, 0.0, 0.003);  // odometry-like drift
    g.links.emplace_back(i + 1, i + 2, LinkType::kNeighbor, z, info);
    est = est * z;
  }
  for (int loops = 0, tries = 0; loops < 60 && tries < 1000000; ++tries) {
    const int a = static_cast<int>(u(rng) * 300), b = static_cast<int>(u(rng) * 300);
    if (std::abs(a - b) < 20 || translationDistance(truth[a], truth[b]) > 1.0) continue;
    g.links.emplace_back(a + 1, b + 1, LinkType::kProximity, noisy(a, b), info);
    ++loops;
  }
  return g;
}

double toroChi2(const PoseGraph2D& g, bool principal, int passes) {
  OptimizerConfig c;
  c.backend = OptimizerBackend::kToro;
  c.max_link_chi2 = 0.0;
  c.toro_principal_clamp = principal;
  c.iterations = passes;
  c.toro_refine_iterations = 0;
  OptimizationResult r;
  EXPECT_TRUE(GraphOptimizer(c).optimize(g, 300, &r).ok());
  return r.final_chi2;
}

}  // namespace

TEST(ToroClamp, CoupledInformationConvergesWithBothClamps) {
  const PoseGraph2D g = coupledWalk(0.6);
  OptimizerConfig ce;
  ce.backend = OptimizerBackend::kExact;
  ce.max_link_chi2 = 0.0;
  OptimizationResult exact;
  ASSERT_TRUE(GraphOptimizer(ce).optimize(g, 300, &exact).ok());
  for (bool principal : {true, false}) {
    double previous = 0.0;
    for (int passes : {25, 50, 100, 200}) {
      const double c = toroChi2(g, principal, passes);
      if (passes > 25) EXPECT_LT(c, 1.05 * previous) << "principal " << principal << " passes " << passes;
      previous = c;
    }
    EXPECT_LT(previous, 3.0 * exact.final_chi2) << "principal " << principal;
  }
}
