// Initial guesses of the toro back end (optimizer/toro_init): given, tree, chordal_rotations, chordal.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "splam_mm/core/optimization/graph_optimizer.h"

using namespace splam_mm::core;

namespace {

// Two laps of a 4 m square, one node per metre (ids 1..32), odometry 3% too long on every step
// (inconsistent, so the optimum is not zero), a loop link between each node of lap 2 and the same
// place in lap 1. The input poses have headings off by up to +-1.5 rad and translations by 1 m:
// a guess no chained composition would give.
PoseGraph2D twoLaps(unsigned seed) {
  std::vector<Pose2D> truth;
  Pose2D p;
  for (int i = 0; i < 32; ++i) {
    truth.push_back(p);
    p = p * Pose2D(1.0, 0.0, (i % 4 == 3) ? M_PI / 2 : 0.0);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Matrix3d info = Eigen::Vector3d(100, 100, 400).asDiagonal();
  PoseGraph2D g;
  for (int i = 0; i < 32; ++i) {
    g.poses[i + 1] = Pose2D(truth[i].x + u(rng), truth[i].y + u(rng), truth[i].theta + 1.5 * u(rng));
    if (i == 0) continue;
    Pose2D z = truth[i - 1].inverse() * truth[i];
    z.x *= 1.03;
    g.links.emplace_back(i, i + 1, LinkType::kNeighbor, z, info);
  }
  for (int i = 16; i < 32; ++i) {
    g.links.emplace_back(i + 1, i - 15, LinkType::kLoopClosure, truth[i].inverse() * truth[i - 16], info);
  }
  return g;
}

OptimizerConfig toroWith(TreeInitialization init) {
  OptimizerConfig c;
  c.backend = OptimizerBackend::kToro;
  c.toro_init = init;
  c.max_link_chi2 = 0.0;
  return c;
}

}  // namespace

TEST(ToroInit, NamesRoundTrip) {
  for (TreeInitialization t : {TreeInitialization::kGiven, TreeInitialization::kSpanningTree,
                               TreeInitialization::kChordalRotations, TreeInitialization::kChordal}) {
    TreeInitialization back = TreeInitialization::kGiven;
    ASSERT_TRUE(parseTreeInitialization(treeInitializationName(t), &back)) << treeInitializationName(t);
    EXPECT_EQ(back, t);
  }
  TreeInitialization t = TreeInitialization::kChordal;
  EXPECT_FALSE(parseTreeInitialization("chordal_rotation", &t));
  EXPECT_EQ(t, TreeInitialization::kChordal);
}

// From the chordal starts, the default 50 + 50 toro passes land at the exact back end's minimum
// (sparse LM, an independent solver) to within 0.1%, whatever the input poses: only the root's is
// used. The given start, headings up to 1.5 rad off, does not get there.
TEST(ToroInit, ChordalStartsReachTheExactMinimumFromAnyInputGuess) {
  const PoseGraph2D a = twoLaps(1), b = twoLaps(2);
  OptimizerConfig ce;
  ce.backend = OptimizerBackend::kExact;
  ce.max_link_chi2 = 0.0;
  OptimizationResult exact, given;
  ASSERT_TRUE(GraphOptimizer(ce).optimize(a, 32, &exact).ok());
  ASSERT_GT(exact.final_chi2, 1.0);  // inconsistent odometry
  ASSERT_TRUE(GraphOptimizer(toroWith(TreeInitialization::kGiven)).optimize(a, 32, &given).ok());
  EXPECT_GT(given.final_chi2, 1.1 * exact.final_chi2);
  for (TreeInitialization init : {TreeInitialization::kChordalRotations, TreeInitialization::kChordal}) {
    OptimizationResult ra, rb;
    ASSERT_TRUE(GraphOptimizer(toroWith(init)).optimize(a, 32, &ra).ok());
    ASSERT_TRUE(GraphOptimizer(toroWith(init)).optimize(b, 32, &rb).ok());
    const char* name = treeInitializationName(init);
    EXPECT_LT(ra.final_chi2, 1.001 * exact.final_chi2) << name << " initial " << ra.initial_chi2;
    EXPECT_GE(ra.final_chi2, exact.final_chi2 * (1 - 1e-9)) << name;
    EXPECT_EQ(ra.poses.at(32).x, a.poses.at(32).x) << name;  // the root is held
    for (NodeId id = 1; id <= 31; ++id) {
      EXPECT_LT(translationDistance(ra.poses.at(id), exact.poses.at(id)), 0.01) << name << " node " << id;
      EXPECT_LT(translationDistance(ra.poses.at(id), rb.poses.at(id)), 1e-9) << name << " node " << id;
    }
  }
}

// chordal_rotations keeps the chordal headings and composes translations along the tree with
// them: on consistent measurements that is the true trajectory, so toro starts (and stays) at zero.
TEST(ToroInit, ChordalRotationsComposeConsistentLinksExactly) {
  PoseGraph2D g;
  const Eigen::Matrix3d info = Eigen::Vector3d(100, 100, 400).asDiagonal();
  std::vector<Pose2D> truth{Pose2D(2.0, 1.0, 0.3)};
  for (int i = 1; i < 12; ++i) truth.push_back(truth.back() * Pose2D(1.0, 0.2 * (i % 3), (i % 4 == 0) ? 1.2 : -0.1));
  for (int i = 0; i < 12; ++i) {
    g.poses[i + 1] = i == 0 ? truth[0] : Pose2D(0.0, 0.0, 3.0);  // root true, the rest far off
    if (i > 0) g.links.emplace_back(i, i + 1, LinkType::kNeighbor, truth[i - 1].inverse() * truth[i], info);
  }
  g.links.emplace_back(12, 3, LinkType::kLoopClosure, truth[11].inverse() * truth[2], info);  // reversed
  OptimizerConfig c = toroWith(TreeInitialization::kChordalRotations);
  c.iterations = 1;
  c.toro_refine_iterations = 0;
  OptimizationResult r;
  ASSERT_TRUE(GraphOptimizer(c).optimize(g, 1, &r).ok());
  EXPECT_LT(r.final_chi2, 1e-12);
  for (int i = 0; i < 12; ++i) {
    EXPECT_LT(translationDistance(r.poses.at(i + 1), truth[i]), 1e-9) << i;
    EXPECT_NEAR(normalizeAngle(r.poses.at(i + 1).theta - truth[i].theta), 0.0, 1e-9) << i;
  }
}
