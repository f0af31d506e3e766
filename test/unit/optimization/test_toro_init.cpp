// Initial guesses of the toro back end (optimizer/toro_init): given, tree, chordal_rotations, chordal.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "splam_mm/core/optimization/graph_optimizer.h"
#include "splam_mm/core/optimization/pose_graph_io.h"

using namespace splam_mm::core;

namespace {

// Two laps of a 4 m square, one node per metre (ids 1..32), odometry with uniform noise (5 cm,
// 0.03 rad; inconsistent, so the optimum is not zero), an exact loop link between each node of
// lap 2 and the same place in lap 1. The input poses have headings off by up to +-1.5 rad and translations by 1 m:
// a guess no chained composition would give.
PoseGraph2D twoLaps(unsigned seed, double noise_scale = 1.0) {
  std::vector<Pose2D> truth;
  Pose2D p;
  for (int i = 0; i < 32; ++i) {
    truth.push_back(p);
    p = p * Pose2D(1.0, 0.0, (i % 4 == 3) ? M_PI / 2 : 0.0);
  }
  std::mt19937 rng(seed), noise(7);  // the measurements are the same for every seed
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Matrix3d info = Eigen::Vector3d(100, 100, 400).asDiagonal();
  PoseGraph2D g;
  for (int i = 0; i < 32; ++i) {
    g.poses[i + 1] = Pose2D(truth[i].x + u(rng), truth[i].y + u(rng), truth[i].theta + 1.5 * u(rng));
    if (i == 31) g.poses[i + 1] = truth[i];  // the root (held): the same for every seed
    if (i == 0) continue;
    const Pose2D z = truth[i - 1].inverse() * truth[i] * Pose2D(0.05 * noise_scale * u(noise), 0.05 * noise_scale * u(noise), 0.03 * noise_scale * u(noise));
    g.links.emplace_back(i, i + 1, LinkType::kNeighbor, z, info);
  }
  for (int i = 16; i < 32; ++i) {
    g.links.emplace_back(i + 1, i - 15, LinkType::kLoopClosure, truth[i].inverse() * truth[i - 16], info);
  }
  return g;
}

// The schedule these tests were measured with: the engine's warm start (50 passes of TORO's step
// from pass 1, refinement rate 6), whatever the library defaults.
OptimizerConfig toroWith(TreeInitialization init) {
  OptimizerConfig c = warmStartToroConfig();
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

// From the chordal starts the result does not depend on the input poses (only the root's is
// used), and it stays at the SGD passes' own fixed point near the exact back end's minimum (sparse
// LM, an independent solver): their steps ignore the heading's effect on the translation residuals,
// so that fixed point lies slightly above the minimum (measured on this graph: exact 2.160, toro
// from the chordal starts 2.272-2.305 with 0 or 50 TORO passes and first pass 1, 10 or 100).
TEST(ToroInit, ChordalStartsDoNotDependOnTheInputGuess) {
  const PoseGraph2D a = twoLaps(1), b = twoLaps(2);
  OptimizerConfig ce;
  ce.backend = OptimizerBackend::kExact;
  ce.max_link_chi2 = 0.0;
  OptimizationResult exact;
  ASSERT_TRUE(GraphOptimizer(ce).optimize(a, 32, &exact).ok());
  ASSERT_GT(exact.final_chi2, 1.0);  // inconsistent odometry
  for (TreeInitialization init : {TreeInitialization::kChordalRotations, TreeInitialization::kChordal}) {
    for (int iterations : {0, 50}) {
      OptimizerConfig c = toroWith(init);
      c.toro_iterations = iterations;
      OptimizationResult ra, rb;
      ASSERT_TRUE(GraphOptimizer(c).optimize(a, 32, &ra).ok());
      ASSERT_TRUE(GraphOptimizer(c).optimize(b, 32, &rb).ok());
      const std::string name = std::string(treeInitializationName(init)) + " " + std::to_string(iterations);
      EXPECT_GT(ra.initial_chi2, 1e3 * exact.final_chi2) << name;  // the input guess is poor
      EXPECT_LT(ra.final_chi2, 1.06 * exact.final_chi2) << name;
      EXPECT_GE(ra.final_chi2, exact.final_chi2 * (1 - 1e-9)) << name;
      EXPECT_EQ(ra.poses.at(32).x, a.poses.at(32).x) << name;  // the root is held
      for (NodeId id = 1; id <= 31; ++id) {
        EXPECT_LT(translationDistance(ra.poses.at(id), exact.poses.at(id)), 0.05) << name << " node " << id;
        EXPECT_LT(translationDistance(ra.poses.at(id), rb.poses.at(id)), 1e-9) << name << " node " << id;
      }
    }
  }
}

// Started at the exact minimum, the default toro passes (TORO's step from pass 1) leave it for the
// same fixed point as from the poor guess; with the refinement passes alone (iterations 0) from a
// later schedule start (toro_first_iteration 100) the drift is smaller (measured: exact 2.1599,
// default 2.2775, late start 2.2306: 60% of the default's drift).
TEST(ToroInit, LaterScheduleStartStaysCloserToAGoodStart) {
  const PoseGraph2D a = twoLaps(1);
  OptimizerConfig ce;
  ce.backend = OptimizerBackend::kExact;
  ce.max_link_chi2 = 0.0;
  OptimizationResult exact, from_one, from_late;
  ASSERT_TRUE(GraphOptimizer(ce).optimize(a, 32, &exact).ok());
  PoseGraph2D start = a;
  start.poses = exact.poses;
  OptimizerConfig c = toroWith(TreeInitialization::kGiven);
  ASSERT_TRUE(GraphOptimizer(c).optimize(start, 32, &from_one).ok());
  c.toro_iterations = 0;
  c.toro_first_iteration = 100;
  ASSERT_TRUE(GraphOptimizer(c).optimize(start, 32, &from_late).ok());
  EXPECT_GT(from_one.final_chi2, 1.03 * exact.final_chi2);
  EXPECT_LT(from_late.final_chi2 - exact.final_chi2, 0.75 * (from_one.final_chi2 - exact.final_chi2))
      << "exact " << exact.final_chi2 << " default " << from_one.final_chi2 << " late " << from_late.final_chi2;
  c.toro_first_iteration = 0;
  EXPECT_FALSE(c.validate().ok());
  c.toro_first_iteration = 1;
  c.toro_refine_iterations = 0;
  EXPECT_FALSE(c.validate().ok());  // no pass at all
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
  c.toro_iterations = 1;
  c.toro_refine_iterations = 0;
  OptimizationResult r;
  ASSERT_TRUE(GraphOptimizer(c).optimize(g, 1, &r).ok());
  EXPECT_LT(r.final_chi2, 1e-12);
  for (int i = 0; i < 12; ++i) {
    EXPECT_LT(translationDistance(r.poses.at(i + 1), truth[i]), 1e-9) << i;
    EXPECT_NEAR(normalizeAngle(r.poses.at(i + 1).theta - truth[i].theta), 0.0, 1e-9) << i;
  }
}

// With no pass of TORO's step (iterations 0, refinement passes only) the loop-closure safety check
// still works: its robust stage runs the exact back end, which needs LM iterations of its own.
TEST(ToroInit, SafetyCheckWorksWithoutToroStepPasses) {
  PoseGraph2D clean = twoLaps(1, 0.0);
  OptimizationResult truth;  // consistent links: the true poses (the robust stage starts from the input)
  OptimizerConfig ce;
  ce.backend = OptimizerBackend::kExact;
  ASSERT_TRUE(GraphOptimizer(ce).optimize(clean, 32, &truth).ok());
  ASSERT_LT(truth.final_chi2, 1e-12);
  clean.poses = truth.poses;
  PoseGraph2D g = clean;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (auto& kv : g.poses) {  // off by up to 0.5 m per axis: true loop links above max_link_chi2 there
    if (kv.first != 32) kv.second = Pose2D(kv.second.x + u(rng), kv.second.y + u(rng), kv.second.theta + 0.1 * u(rng));
  }
  // Claims node 20 (lap 2, at (3, 0)) is 0.5 m ahead of node 9 (lap 1, at (4, 4)).
  g.links.emplace_back(9, 20, LinkType::kLoopClosure, Pose2D(0.5, 0, 0), Eigen::Vector3d(100, 100, 400).asDiagonal());
  OptimizerConfig c = toroWith(TreeInitialization::kChordal);
  c.toro_iterations = 0;
  c.max_link_chi2 = 50.0;
  OptimizationResult r;
  ASSERT_TRUE(GraphOptimizer(c).optimize(g, 32, &r).ok());
  bool false_rejected = false;
  for (const auto& rej : r.rejected) false_rejected |= rej.link.from == 9 && rej.link.to == 20;
  EXPECT_TRUE(false_rejected);
  EXPECT_EQ(r.rejected.size(), 1u);
  EXPECT_LT(r.final_chi2, 1e-3);
  for (NodeId id = 1; id <= 31; ++id) EXPECT_LT(translationDistance(r.poses.at(id), truth.poses.at(id)), 0.01) << id;
}

// The library defaults of the toro back end (chordal start, refinement passes only, from pass 100
// at rate 2) on the published benchmarks, from the files' own guesses: chi2_node_frame within 5% of
// the best known minima (issue 4's figures, found by an independent reference solve; measured
// +4.1% and +0.9%), and not below them.
TEST(ToroInit, DefaultsLandWithinFivePercentOfThePublishedMinima) {
  const OptimizerConfig defaults;
  EXPECT_EQ(defaults.toro_init, TreeInitialization::kChordal);
  EXPECT_EQ(defaults.toro_iterations, 0);
  const std::pair<const char*, double> files[] = {{"intel_sesync_1728.g2o", 44.419},
                                                  {"manhattan_sesync_3500.g2o", 3533.8}};
  for (const auto& f : files) {
    PoseGraph2D g;
    ASSERT_TRUE(readPoseGraph(std::string(SPLAM_DATA_DIR) + "/pose_graphs/" + f.first, GraphFormat::kAuto, &g).ok());
    OptimizerConfig c;
    c.objective = Objective::kChi2NodeFrame;
    c.max_link_chi2 = 0.0;
    OptimizationResult r;
    ASSERT_TRUE(GraphOptimizer(c).optimize(g, g.poses.rbegin()->first, &r).ok());
    PoseGraph2D out = g;
    out.poses = r.poses;
    const double cost = chi2NodeFrame(out);
    EXPECT_LT(cost, 1.05 * f.second) << f.first;
    EXPECT_GT(cost, 0.999 * f.second) << f.first;
    EXPECT_GT(chi2NodeFrame(g), 1.5 * f.second) << f.first;  // the file's guess is far from it
  }
}
