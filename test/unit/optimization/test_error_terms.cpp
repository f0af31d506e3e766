#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/LU>

#include "splam_mm/core/optimization/pose_graph.h"

using namespace splam_mm::core;

namespace {

Eigen::Matrix3d randomInformation(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix3d a;
  for (int i = 0; i < 9; ++i) a(i / 3, i % 3) = u(*rng);
  return a * a.transpose() + 0.5 * Eigen::Matrix3d::Identity();
}

Pose2D add(const Pose2D& p, int k, double h) {
  Pose2D q = p;
  if (k == 0) q.x += h;
  if (k == 1) q.y += h;
  if (k == 2) q.theta += h;  // not normalized: the additive update of the optimizer
  return q;
}

}  // namespace

TEST(ErrorTerms, HandComputedChi2) {
  // X_i at the origin, X_j 1 m ahead; the measurement says 1 m ahead and 0.1 m to the left:
  // error (0, -0.1, 0), information diag(1, 4, 9) -> chi2 = 4 * 0.01.
  const Link l(1, 2, LinkType::kNeighbor, Pose2D(1.0, 0.1, 0.0), Eigen::Vector3d(1, 4, 9).asDiagonal());
  EXPECT_NEAR(edgeCost(l, Pose2D(), Pose2D(1, 0, 0), Objective::kChi2), 0.04, 1e-12);
  // Consistent poses rotated by 90 deg: zero error in every objective.
  const Link m(1, 2, LinkType::kNeighbor, Pose2D(1.0, 0.0, 0.3));
  for (Objective o : {Objective::kChi2, Objective::kChi2NodeFrame, Objective::kIsotropic}) {
    EXPECT_NEAR(edgeCost(m, Pose2D(0, 0, M_PI / 2), Pose2D(0, 1, M_PI / 2 + 0.3), o), 0.0, 1e-20);
  }
  // Measurement rotated by 90 deg, translation error (0.1, 0) in node i's frame = (0, -0.1) in the
  // measurement's frame: information diag(1, 4, 9) weighs them 1 and 4.
  const Link r(1, 2, LinkType::kNeighbor, Pose2D(1.0, 0.0, M_PI / 2), Eigen::Vector3d(1, 4, 9).asDiagonal());
  const Pose2D xj(1.1, 0.0, M_PI / 2);
  EXPECT_NEAR(edgeCost(r, Pose2D(), xj, Objective::kChi2NodeFrame), 0.01, 1e-12);
  EXPECT_NEAR(edgeCost(r, Pose2D(), xj, Objective::kChi2), 0.04, 1e-12);
}

TEST(ErrorTerms, SesyncCostMatchesItsDefinition) {
  // kappa ||R_j - R_i R_ij||_F^2 + tau ||t_j - t_i - R_i t_ij||^2 computed with explicit matrices.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int n = 0; n < 20; ++n) {
    const Link l(1, 2, LinkType::kLoopClosure, Pose2D(u(rng), u(rng), u(rng)), randomInformation(&rng));
    const Pose2D xi(u(rng), u(rng), u(rng)), xj(u(rng), u(rng), u(rng));
    const Eigen::Matrix2d tt = l.information.topLeftCorner<2, 2>();
    const double tau = 2.0 / tt.inverse().trace(), kappa = l.information(2, 2);
    const Eigen::Matrix2d ri = xi.matrix().topLeftCorner<2, 2>(), rj = xj.matrix().topLeftCorner<2, 2>();
    const Eigen::Matrix2d rij = l.transform.matrix().topLeftCorner<2, 2>();
    const double expected = kappa * (rj - ri * rij).squaredNorm() +
                            tau * (xj.translation() - xi.translation() - ri * l.transform.translation()).squaredNorm();
    EXPECT_NEAR(edgeCost(l, xi, xj, Objective::kIsotropic), expected, 1e-9 * (1 + expected));
  }
}

TEST(ErrorTerms, JacobiansMatchFiniteDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (Objective o : {Objective::kChi2, Objective::kChi2NodeFrame, Objective::kIsotropic}) {
    for (int n = 0; n < 30; ++n) {
      const Link l(1, 2, LinkType::kNeighbor, Pose2D(u(rng), u(rng), u(rng)), randomInformation(&rng));
      const Pose2D xi(u(rng), u(rng), u(rng));
      // Near the measurement, so that the angle error stays away from the +-pi wrap.
      const Pose2D xj = xi * l.transform * Pose2D(0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng));
      const EdgeLinearization lin = linearizeEdge(l, xi, xj, o);
      EXPECT_NEAR(lin.cost(), edgeCost(l, xi, xj, o), 1e-9 * (1 + lin.cost()));
      const double h = 1e-6;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d di =
            (linearizeEdge(l, add(xi, k, h), xj, o).error - linearizeEdge(l, add(xi, k, -h), xj, o).error) / (2 * h);
        const Eigen::Vector3d dj =
            (linearizeEdge(l, xi, add(xj, k, h), o).error - linearizeEdge(l, xi, add(xj, k, -h), o).error) / (2 * h);
        EXPECT_LT((di - lin.jacobian_i.col(k)).norm(), 1e-6) << objectiveName(o) << " d/dx_i " << k;
        EXPECT_LT((dj - lin.jacobian_j.col(k)).norm(), 1e-6) << objectiveName(o) << " d/dx_j " << k;
      }
    }
  }
}

TEST(ErrorTerms, AbsoluteTrajectoryErrorAlignsFirst) {
  std::map<NodeId, Pose2D> truth, est;
  const Pose2D moved(5.0, -2.0, 1.2);  // the estimate lives in another frame
  for (int i = 0; i < 10; ++i) {
    truth[i + 1] = Pose2D(i, 0.5 * i * i, 0.1 * i);
    est[i + 1] = moved * truth[i + 1];
  }
  size_t n = 0;
  EXPECT_NEAR(absoluteTrajectoryError(est, truth, &n), 0.0, 1e-9);
  EXPECT_EQ(n, 10u);
  // Two points 2 m apart, estimate stretched to 4 m: best alignment leaves 1 m error at each end.
  std::map<NodeId, Pose2D> t2{{1, Pose2D(0, 0, 0)}, {2, Pose2D(2, 0, 0)}};
  std::map<NodeId, Pose2D> e2{{1, Pose2D(0, 0, 0)}, {2, Pose2D(0, 4, 0)}, {3, Pose2D(9, 9, 0)}};
  EXPECT_NEAR(absoluteTrajectoryError(e2, t2, &n), 1.0, 1e-9);
  EXPECT_EQ(n, 2u);
}
