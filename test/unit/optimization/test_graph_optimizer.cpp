#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <random>
#include <set>

#include "splam_mm/core/optimization/graph_optimizer.h"
#include "splam_mm/core/optimization/pose_graph_io.h"
#include "optimization/grid_walk.h"

using namespace splam_mm::core;

namespace {

// A square loop of 4 m sides, one node per metre (ids 1..16), odometry on each step and a loop
// closure 16 -> 1. With `bias`, every odometry step is 2% too long: the measurements are
// inconsistent and the optimum spreads the error.
PoseGraph2D squareLoop(double bias, double init_noise, unsigned seed) {
  PoseGraph2D g;
  std::vector<Pose2D> truth;
  Pose2D p;
  for (int i = 0; i < 16; ++i) {
    truth.push_back(p);
    p = p * Pose2D(1.0, 0.0, (i % 4 == 3) ? M_PI / 2 : 0.0);
  }
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, init_noise);
  const Eigen::Matrix3d info = Eigen::Vector3d(100, 100, 400).asDiagonal();
  for (int i = 0; i < 16; ++i) {
    g.poses[i + 1] = Pose2D(truth[i].x + n(rng), truth[i].y + n(rng), truth[i].theta + 0.1 * n(rng));
    if (i > 0) {
      Pose2D z = truth[i - 1].inverse() * truth[i];
      z.x *= 1.0 + bias;
      g.links.emplace_back(i, i + 1, LinkType::kNeighbor, z, info);
    }
  }
  g.links.emplace_back(16, 1, LinkType::kLoopClosure, truth[15].inverse() * truth[0], info);
  return g;
}

OptimizerConfig configFor(OptimizerBackend b) {
  OptimizerConfig c;
  c.backend = b;
  if (b == OptimizerBackend::kToro) c.toro_iterations = 300;
  else c.iterations = 50;
  return c;
}

}  // namespace

TEST(GraphOptimizer, ConsistentLoopIsRecoveredByBothBackEnds) {
  const PoseGraph2D g = squareLoop(0.0, 0.1, 1);
  for (OptimizerBackend b : {OptimizerBackend::kToro, OptimizerBackend::kExact}) {
    OptimizationResult r;
    ASSERT_TRUE(GraphOptimizer(configFor(b)).optimize(g, 16, &r).ok());
    EXPECT_LT(r.final_chi2, 1e-3) << backendName(b);
    EXPECT_GT(r.initial_chi2, 10.0);
    // The root stays where it was; node 1 ends one step of the loop closure away from it.
    EXPECT_NEAR(r.poses.at(16).x, g.poses.at(16).x, 1e-12);
    const Pose2D rel = r.poses.at(16).inverse() * r.poses.at(1);
    EXPECT_NEAR(rel.x, 1.0, 5e-3) << backendName(b);
    EXPECT_NEAR(rel.y, 0.0, 5e-3) << backendName(b);
    EXPECT_EQ(r.optimized.size(), 16u);
  }
}

// OptimizerConfig::interrupt (a stopping thread's flag): the exact back end gives up at its next
// iteration with an error and no result; a flag left false changes nothing.
TEST(GraphOptimizer, InterruptFlagStopsTheExactBackEnd) {
  const PoseGraph2D g = squareLoop(0.0, 0.1, 1);
  std::atomic<bool> flag{false};
  OptimizerConfig c = configFor(OptimizerBackend::kExact);
  c.interrupt = &flag;
  OptimizationResult r;
  ASSERT_TRUE(GraphOptimizer(c).optimize(g, 16, &r).ok());
  EXPECT_LT(r.final_chi2, 1e-3);
  flag = true;
  OptimizationResult stopped;
  const Status s = GraphOptimizer(c).optimize(g, 16, &stopped);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("interrupted"), std::string::npos) << s.message();
}

// exact_from_given: LM starts from the given poses. Given the exact optimum, nothing moves; without
// the flag the chordal initialization replaces them first (and LM ends at the same optimum).
TEST(GraphOptimizer, ExactFromGivenStartsAtTheGivenPoses) {
  PoseGraph2D g = squareLoop(0.02, 0.05, 2);
  OptimizationResult optimum;
  OptimizerConfig c = configFor(OptimizerBackend::kExact);
  ASSERT_TRUE(GraphOptimizer(c).optimize(g, 16, &optimum).ok());
  for (auto& kv : g.poses) kv.second = optimum.poses.at(kv.first);
  for (auto& kv : g.poses) kv.second.x += kv.first == 16 ? 0.0 : 0.3;  // off the optimum: LM must move it back
  c.iterations = 1;
  c.exact_from_given = true;
  OptimizationResult one_step;
  ASSERT_TRUE(GraphOptimizer(c).optimize(g, 16, &one_step).ok());
  EXPECT_EQ(one_step.iterations, 1);
  EXPECT_LT(one_step.final_chi2, one_step.initial_chi2);
  c.iterations = 50;
  OptimizationResult from_given;
  ASSERT_TRUE(GraphOptimizer(c).optimize(g, 16, &from_given).ok());
  EXPECT_NEAR(from_given.final_chi2, optimum.final_chi2, 1e-6 * optimum.final_chi2 + 1e-9);
  for (auto& kv : g.poses) kv.second = optimum.poses.at(kv.first);  // at the optimum: no step lowers the cost
  OptimizationResult still;
  ASSERT_TRUE(GraphOptimizer(c).optimize(g, 16, &still).ok());
  for (const auto& kv : optimum.poses) {
    EXPECT_LT(translationDistance(still.poses.at(kv.first), kv.second), 1e-6) << "node " << kv.first;
  }
}

TEST(GraphOptimizer, BackEndsAgreeOnAnInconsistentLoop) {
  const PoseGraph2D g = squareLoop(0.02, 0.05, 2);
  OptimizationResult toro, exact;
  ASSERT_TRUE(GraphOptimizer(configFor(OptimizerBackend::kToro)).optimize(g, 16, &toro).ok());
  ASSERT_TRUE(GraphOptimizer(configFor(OptimizerBackend::kExact)).optimize(g, 16, &exact).ok());
  EXPECT_GT(exact.final_chi2, 1e-3);  // inconsistent: the minimum is not zero
  EXPECT_LT(toro.final_chi2 - exact.final_chi2, 1e-3 * toro.initial_chi2);
  EXPECT_GE(toro.final_chi2, exact.final_chi2 * (1 - 1e-9));  // exact is the minimum
  for (const auto& kv : exact.poses) {
    EXPECT_LT(translationDistance(kv.second, toro.poses.at(kv.first)), 0.02) << "node " << kv.first;
  }
}

TEST(GraphOptimizer, DisconnectedComponentIsLeftUntouched) {
  PoseGraph2D g = squareLoop(0.0, 0.1, 3);
  // A second map (ids 101..103) with its own inconsistent links, not connected to the root's.
  g.poses[101] = Pose2D(50, 50, 0);
  g.poses[102] = Pose2D(52, 51, 0.4);
  g.poses[103] = Pose2D(53, 55, -1.0);
  g.links.emplace_back(101, 102, LinkType::kNeighbor, Pose2D(1, 0, 0));
  g.links.emplace_back(102, 103, LinkType::kNeighbor, Pose2D(1, 0, 0));
  g.links.emplace_back(5, 999, LinkType::kLoopClosure, Pose2D(1, 0, 0));  // dangling (LTM)
  for (OptimizerBackend b : {OptimizerBackend::kToro, OptimizerBackend::kExact}) {
    OptimizationResult r;
    ASSERT_TRUE(GraphOptimizer(configFor(b)).optimize(g, 16, &r).ok());
    for (NodeId id : {101, 102, 103}) {
      EXPECT_EQ(r.poses.at(id).x, g.poses.at(id).x);
      EXPECT_EQ(r.poses.at(id).y, g.poses.at(id).y);
      EXPECT_EQ(r.poses.at(id).theta, g.poses.at(id).theta);
      EXPECT_FALSE(r.optimized.count(id));
    }
    EXPECT_LT(r.final_chi2, 1e-3);
    EXPECT_EQ(r.ignored_links, 1u);
    EXPECT_EQ(r.poses.size(), g.poses.size());
  }
}

TEST(GraphOptimizer, FalseLoopClosureIsRejectedAndReported) {
  PoseGraph2D g = squareLoop(0.0, 0.0, 4);
  const PoseGraph2D clean = g;
  // Claims node 9 (the far corner) is 0.5 m ahead of node 3.
  g.links.emplace_back(3, 9, LinkType::kLoopClosure, Pose2D(0.5, 0, 0), Eigen::Vector3d(100, 100, 400).asDiagonal());
  for (OptimizerBackend b : {OptimizerBackend::kToro, OptimizerBackend::kExact}) {
    OptimizationResult r;
    ASSERT_TRUE(GraphOptimizer(configFor(b)).optimize(g, 16, &r).ok());
    // The false link is among the rejected ones (when the error is spread evenly the true loop
    // closure 16 -> 1 may go too: the safety check prefers losing a loop to keeping a false one).
    ASSERT_GE(r.rejected.size(), 1u) << backendName(b);
    ASSERT_LE(r.rejected.size(), 2u) << backendName(b);
    bool false_rejected = false;
    for (const auto& rej : r.rejected) {
      false_rejected |= rej.link.from == 3 && rej.link.to == 9;
      EXPECT_GT(rej.chi2, 1.0);
    }
    EXPECT_TRUE(false_rejected) << backendName(b);
    EXPECT_GE(r.runs, 2);
    EXPECT_LT(r.final_chi2, 1e-3);
    EXPECT_LT(translationDistance(r.poses.at(9), clean.poses.at(9)), 0.01);
    // Without the safety check the false link distorts the map.
    OptimizerConfig off = configFor(b);
    off.max_link_chi2 = 0.0;
    ASSERT_TRUE(GraphOptimizer(off).optimize(g, 16, &r).ok());
    EXPECT_TRUE(r.rejected.empty());
    EXPECT_GT(translationDistance(r.poses.at(9), clean.poses.at(9)), 0.3);
  }
}

// A trusted link (its chi2 at a reference solution given) is no candidate of the safety check and
// weighs only by its rise above that baseline. Baselines here are at the true poses (the square's
// links are exact there, the false closure 3 -> 9 is meters off). Every link trusted: no candidate,
// no check (one solve, node 3 pulled off as with the check off). The false closure alone trusted:
// not rejected. The square trusted and the false closure not (the warm global map's case: old links
// trusted, a new one not): the square's links rise, the check runs and rejects it, and only it. A
// list of the wrong length is an error.
TEST(GraphOptimizer, TrustedLinksAreExemptFromTheSafetyCheck) {
  PoseGraph2D g = squareLoop(0.0, 0.0, 4);
  const PoseGraph2D clean = g;
  g.links.emplace_back(3, 9, LinkType::kLoopClosure, Pose2D(0.5, 0, 0), Eigen::Vector3d(100, 100, 400).asDiagonal());
  std::vector<double> at_truth;
  for (const Link& l : g.links) at_truth.push_back(edgeCost(l, g.poses.at(l.from), g.poses.at(l.to), Objective::kChi2));
  ASSERT_GT(at_truth.back(), 1000.0);
  const OptimizerConfig c = configFor(OptimizerBackend::kExact);
  auto falseRejected = [](const OptimizationResult& r) {
    for (const auto& rej : r.rejected) {
      if (rej.link.from == 3 && rej.link.to == 9) return true;
    }
    return false;
  };
  OptimizationResult r;
  std::vector<double> trusted = at_truth;
  ASSERT_TRUE(GraphOptimizer(c).optimize(g, 16, &r, &trusted).ok());
  EXPECT_TRUE(r.rejected.empty());
  EXPECT_EQ(r.runs, 1);
  EXPECT_EQ(r.kept_links.size(), g.links.size());
  EXPECT_GT(translationDistance(r.poses.at(3), clean.poses.at(3)), 0.3);
  trusted.assign(g.links.size(), NAN);
  trusted.back() = at_truth.back();
  ASSERT_TRUE(GraphOptimizer(c).optimize(g, 16, &r, &trusted).ok());
  EXPECT_FALSE(falseRejected(r));
  trusted = at_truth;
  trusted.back() = NAN;
  ASSERT_TRUE(GraphOptimizer(c).optimize(g, 16, &r, &trusted).ok());
  EXPECT_TRUE(falseRejected(r));
  EXPECT_EQ(r.rejected.size(), 1u);  // the trusted true closure 16 -> 1 is no candidate
  EXPECT_LT(translationDistance(r.poses.at(3), clean.poses.at(3)), 0.01);
  trusted.pop_back();
  EXPECT_EQ(GraphOptimizer(c).optimize(g, 16, &r, &trusted).code(), StatusCode::kInvalidArgument);
}

TEST(GraphOptimizer, BadInputIsAnErrorNotACorruptedGraph) {
  PoseGraph2D g = squareLoop(0.0, 0.1, 5);
  OptimizationResult r;
  EXPECT_EQ(GraphOptimizer().optimize(g, 77, &r).code(), StatusCode::kInvalidArgument);  // unknown root
  PoseGraph2D bad_info = g;
  bad_info.links[3].information(1, 1) = -1.0;
  const Status st = GraphOptimizer().optimize(bad_info, 16, &r);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("positive definite"), std::string::npos) << st.message();
  PoseGraph2D nan_pose = g;
  nan_pose.poses[4].x = std::nan("");
  EXPECT_FALSE(GraphOptimizer().optimize(nan_pose, 16, &r).ok());
  PoseGraph2D nan_link = g;
  nan_link.links[0].transform.y = INFINITY;
  EXPECT_FALSE(GraphOptimizer().optimize(nan_link, 16, &r).ok());
  OptimizerConfig c;
  c.objective = Objective::kIsotropic;  // toro minimizes chi2 only
  EXPECT_FALSE(c.validate().ok());
  c.backend = OptimizerBackend::kExact;
  EXPECT_TRUE(c.validate().ok());
  c.iterations = 0;
  EXPECT_FALSE(c.validate().ok());
}

TEST(GraphOptimizer, ExactBackEndReachesThePublishedOptimaOnIntel) {
  PoseGraph2D g;
  ASSERT_TRUE(readPoseGraph(std::string(SPLAM_DATA_DIR) + "/pose_graphs/intel_sesync_1728.g2o", GraphFormat::kAuto, &g).ok());
  OptimizerConfig c;
  c.backend = OptimizerBackend::kExact;
  c.max_link_chi2 = 0.0;
  OptimizationResult r;
  c.objective = Objective::kIsotropic;
  ASSERT_TRUE(GraphOptimizer(c).optimize(g, 1727, &r).ok());
  EXPECT_NEAR(r.final_sesync_cost, 52.35, 0.001 * 52.35);  // SE-Sync's certified f*
  c.objective = Objective::kChi2NodeFrame;
  ASSERT_TRUE(GraphOptimizer(c).optimize(g, 1727, &r).ok());
  EXPECT_NEAR(chi2NodeFrame(PoseGraph2D{r.poses, g.links}), 44.419, 0.001 * 44.419);  // best known
}

TEST(GraphOptimizer, RobustStageDropsOnlyTheFalseLoopClosures) {
  // The square loop with 1% odometry bias, three more true loop closures across the square (their
  // transforms from the unbiased geometry) and three false ones claiming that nodes on opposite
  // sides are 0.5 m apart.
  const PoseGraph2D clean_start = squareLoop(0.0, 0.0, 6);
  PoseGraph2D g = squareLoop(0.01, 0.0, 6);
  const Eigen::Matrix3d info = Eigen::Vector3d(100, 100, 400).asDiagonal();
  for (const auto& ab : std::vector<std::pair<int, int>>{{2, 10}, {4, 12}, {6, 14}}) {
    const Pose2D z = clean_start.poses.at(ab.first).inverse() * clean_start.poses.at(ab.second);
    g.links.emplace_back(ab.first, ab.second, LinkType::kProximity, z, info);
  }
  const std::set<std::pair<NodeId, NodeId>> false_links{{3, 9}, {5, 13}, {7, 15}};
  for (const auto& ab : false_links) g.links.emplace_back(ab.first, ab.second, LinkType::kLoopClosure, Pose2D(0.5, 0, 0), info);
  for (OptimizerBackend b : {OptimizerBackend::kToro, OptimizerBackend::kExact}) {
    OptimizationResult r;
    ASSERT_TRUE(GraphOptimizer(configFor(b)).optimize(g, 16, &r).ok());
    std::set<std::pair<NodeId, NodeId>> rejected;
    for (const auto& rej : r.rejected) rejected.insert({rej.link.from, rej.link.to});
    EXPECT_EQ(rejected, false_links) << backendName(b);
    EXPECT_EQ(r.kept_links.size(), g.links.size() - 3) << backendName(b);
    // The map keeps its shape: the far corner within a few cm of the truth relative to the root.
    const Pose2D rel = r.poses.at(16).inverse() * r.poses.at(9);
    const Pose2D rel_truth = clean_start.poses.at(16).inverse() * clean_start.poses.at(9);
    EXPECT_LT(translationDistance(rel, rel_truth), 0.1) << backendName(b);
  }
}

TEST(GraphOptimizer, ToroMinimizesEitherChi2ButNotTheIsotropicCost) {
  OptimizerConfig c;
  c.objective = Objective::kChi2NodeFrame;
  EXPECT_TRUE(c.validate().ok());
  c.robust_phi = -1.0;
  EXPECT_FALSE(c.validate().ok());
  // Isotropic information: both chi2 conventions coincide, and so do the toro results.
  const PoseGraph2D g = squareLoop(0.02, 0.05, 7);
  OptimizationResult a, b;
  OptimizerConfig ca = configFor(OptimizerBackend::kToro), cb = ca;
  cb.objective = Objective::kChi2NodeFrame;
  ASSERT_TRUE(GraphOptimizer(ca).optimize(g, 16, &a).ok());
  ASSERT_TRUE(GraphOptimizer(cb).optimize(g, 16, &b).ok());
  for (const auto& kv : a.poses) EXPECT_LT(translationDistance(kv.second, b.poses.at(kv.first)), 1e-9);
}

// Rebuilding toro's preconditioner from the current headings every pass (TORO's own schedule)
// still converges: the result lands within 2x of the exact back end's minimum of the same objective
// (measured 1.7x on this loop; the fixed-preconditioner tests above use the same loop).
TEST(GraphOptimizer, ToroWithRecomputedPreconditionerApproachesTheOptimum) {
  const PoseGraph2D g = squareLoop(0.02, 0.05, 7);
  OptimizerConfig ct = configFor(OptimizerBackend::kToro);
  ct.toro_recompute_preconditioner = true;
  ct.toro_iterations = 300;
  OptimizationResult toro, exact;
  ASSERT_TRUE(GraphOptimizer(ct).optimize(g, 16, &toro).ok());
  ASSERT_TRUE(GraphOptimizer(configFor(OptimizerBackend::kExact)).optimize(g, 16, &exact).ok());
  ASSERT_GT(toro.initial_chi2, 2.0 * exact.final_chi2);
  EXPECT_LT(toro.final_chi2, 0.5 * toro.initial_chi2);
  EXPECT_LT(toro.final_chi2, 2.0 * exact.final_chi2) << "initial " << toro.initial_chi2;
  for (const auto& kv : toro.poses) EXPECT_TRUE(kv.second.isFinite());
}

// Two measurements of the same relative pose (node 1 -> 2, in node 1's frame): A is very sure
// along u = (1, 1)/sqrt2 (information 1e6) and unsure across it (v: 1), B is isotropic (100);
// they disagree by 0.1414 m along v only. The minimum (both chi2 conventions coincide: no
// relative rotation) is z_A + 100/101 (z_B - z_A): A fixes u, B fixes v. TORO's per-axis clamp
// let A's strong direction clamp both axes, so A reset node 2 to z_A on every pass (measured
// 0.134 m off the minimum after 300 passes); clamping along A's principal directions does not.
TEST(GraphOptimizer, ToroYieldsAlongTheWeakDirectionOfAnisotropicInformation) {
  const double c = std::sqrt(0.5);
  Eigen::Matrix2d rot;
  rot << c, -c, c, c;  // columns u, v
  Eigen::Matrix3d info_a = Eigen::Matrix3d::Zero();
  info_a.topLeftCorner<2, 2>() = rot * Eigen::Vector2d(1e6, 1.0).asDiagonal() * rot.transpose();
  info_a(2, 2) = 100.0;
  const Eigen::Matrix3d info_b = Eigen::Vector3d(100, 100, 100).asDiagonal();
  const Pose2D z_a(1.0, 0.0, 0.0), z_b(1.1, -0.1, 0.0);  // z_b - z_a = 0.1414 v
  const Pose2D root(2.0, -1.0, 0.5);  // node 1: a heading, so the information has to be rotated
  PoseGraph2D g;
  g.poses[1] = root;
  g.poses[2] = root * z_a;
  g.links.emplace_back(1, 2, LinkType::kNeighbor, z_a, info_a);
  g.links.emplace_back(1, 2, LinkType::kLoopClosure, z_b, info_b);
  const Pose2D best = root * Pose2D(1.0 + 0.1 * 100.0 / 101.0, -0.1 * 100.0 / 101.0, 0.0);
  for (Objective o : {Objective::kChi2, Objective::kChi2NodeFrame}) {
    OptimizerConfig cfg = configFor(OptimizerBackend::kToro);
    cfg.objective = o;
    cfg.max_link_chi2 = 0.0;
    cfg.toro_refine_iterations = 0;  // TORO's own step only
    cfg.toro_principal_clamp = true;  // TORO's per-axis clamp ends 0.134 m off (git history of README.md)
    OptimizationResult r;
    ASSERT_TRUE(GraphOptimizer(cfg).optimize(g, 1, &r).ok());
    EXPECT_LT(translationDistance(r.poses.at(2), best), 0.005) << objectiveName(o);
    EXPECT_NEAR(r.poses.at(2).theta, best.theta, 1e-6) << objectiveName(o);
    EXPECT_NEAR(r.poses.at(1).x, root.x, 1e-12);
  }
}

// A 300-node random walk on a 10 x 10 m grid revisiting places, 60 loop links (seeded), from
// chained odometry. TORO's step scales each constraint by |path| / sum(M^-1), so its fixed point
// minimizes a reweighted objective; the refinement passes (plain preconditioned SGD) move it to
// the true one's. Measured at the same 100 passes: TORO's step alone 269.3, 50 + 50 refined 208.6,
// the exact minimum 198.6 (the local-map benchmark, 1,000 nodes: 790 vs 614.5 vs 583.6).
TEST(GraphOptimizer, ToroRefinementApproachesTheMinimumTorosStepMisses) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  const std::vector<Pose2D> truth = test::gridWalk(&rng, 300, 4.5);
  const Eigen::Matrix3d info = Eigen::Vector3d(1e4, 1e4, 1.3e4).asDiagonal();
  auto noisy = [&](int a, int b) {
    return truth[a].inverse() * truth[b] * Pose2D(0.01 * n(rng), 0.01 * n(rng), 0.009 * n(rng));
  };
  const PoseGraph2D g = test::walkGraph(truth, &rng, info, noisy, Pose2D(), 60);
  OptimizerConfig ce = configFor(OptimizerBackend::kExact), ct = configFor(OptimizerBackend::kToro);
  ce.max_link_chi2 = ct.max_link_chi2 = 0.0;
  OptimizationResult exact, toro, refined;
  ASSERT_TRUE(GraphOptimizer(ce).optimize(g, 300, &exact).ok());
  ct.toro_iterations = 100;
  ct.toro_refine_iterations = 0;
  ASSERT_TRUE(GraphOptimizer(ct).optimize(g, 300, &toro).ok());
  ct.toro_iterations = 50;
  ct.toro_refine_iterations = 50;
  ASSERT_TRUE(GraphOptimizer(ct).optimize(g, 300, &refined).ok());
  EXPECT_GT(toro.final_chi2, 1.2 * exact.final_chi2);  // TORO's step alone: the biased fixed point
  EXPECT_LT(refined.final_chi2, 1.1 * exact.final_chi2) << "toro " << toro.final_chi2 << " exact " << exact.final_chi2;
  EXPECT_GE(refined.final_chi2, exact.final_chi2 * (1 - 1e-9));
}
