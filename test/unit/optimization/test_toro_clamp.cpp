// TORO's step on links whose information couples translation and heading (ICP links: the real
// aces local map has y-theta correlations ~0.6), with both clamps (TORO's per-axis clamp, the
// default, and the principal-direction clamp capped per axis): chi2 must decrease with more passes
// and end within 3x the exact minimum. The divergence the per-axis cap removes was measured on the
// real aces graph (git history of README.md), not reproduced by this synthetic one (without the cap the principal
// clamp converges here too: 283 / 258 / 249 / 246 at 25 / 50 / 100 / 200 passes, exact 202.8).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "splam_mm/core/optimization/graph_optimizer.h"
#include "optimization/grid_walk.h"

using namespace splam_mm::core;

namespace {

// A 300-node random walk on a 10 x 10 m grid revisiting places (seeded), 60 loop links; every
// link's information has the y-theta correlation `rho` of the aces ICP links.
PoseGraph2D coupledWalk(double rho) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  const std::vector<Pose2D> truth = test::gridWalk(&rng, 300, 4.5);
  Eigen::Matrix3d info;
  const double yy = 1900.0, tt = 20000.0;
  info << 260.0, 0.0, 0.0, 0.0, yy, rho * std::sqrt(yy * tt), 0.0, rho * std::sqrt(yy * tt), tt;
  const Eigen::Matrix3d cov_sqrt = Eigen::LLT<Eigen::Matrix3d>(info.inverse()).matrixL();
  auto noisy = [&](int a, int b) {
    const Eigen::Vector3d e = cov_sqrt * Eigen::Vector3d(n(rng), n(rng), n(rng));
    return truth[a].inverse() * truth[b] * Pose2D(e(0), e(1), e(2));
  };
  return test::walkGraph(truth, &rng, info, noisy, Pose2D(0.01, 0.0, 0.003), 60);  // odometry-like drift
}

double toroChi2(const PoseGraph2D& g, bool principal, int passes) {
  OptimizerConfig c;
  c.backend = OptimizerBackend::kToro;
  c.max_link_chi2 = 0.0;
  c.toro_principal_clamp = principal;
  c.toro_iterations = passes;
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
      if (passes > 25) {
        EXPECT_LT(c, 1.05 * previous) << "principal " << principal << " passes " << passes;
      }
      previous = c;
    }
    EXPECT_LT(previous, 3.0 * exact.final_chi2) << "principal " << principal;
  }
}
