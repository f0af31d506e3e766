#include <gtest/gtest.h>

#include <Eigen/LU>
#include <map>

#include "splam_mm/core/memory/link.h"
#include "splam_mm/core/memory/memory_config.h"
#include "splam_mm/core/memory/policies.h"

namespace splam_mm {
namespace core {
namespace {

TEST(TransferCount, ProportionalToOvershootPlusRetrieved) {
  // 100 WM nodes, 0.25 s against 0.2 s: 20% of WM (20 nodes) plus the 2 retrieved.
  EXPECT_EQ(transferCount(100, 0.25, 0.2, 2), 22u);
  EXPECT_EQ(transferCount(100, 0.2, 0.2, 2), 0u);   // at the limit: nothing
  EXPECT_EQ(transferCount(100, 0.1, 0.2, 2), 0u);
  EXPECT_EQ(transferCount(100, 5.0, 0.0, 0), 0u);   // T = 0 disables memory management
  EXPECT_EQ(transferCount(10, 0.2001, 0.2, 0), 1u); // a tiny overshoot still moves one node
  EXPECT_EQ(transferCount(3, 10.0, 0.2, 5), 3u);    // never more than WM holds
  EXPECT_EQ(transferCount(0, 10.0, 0.2, 0), 0u);
}

TEST(TransferCount, OnlyTheWmDependentTimeShrinksWithWm) {
  // 0.3 s of which 0.1 s fixed: 0.2 s for 100 WM nodes, 0.1 s over T = 0.2 s -> half of WM.
  EXPECT_EQ(transferCount(100, 0.3, 0.2, 0, 0.1), 50u);
  // The fixed part alone exceeds T: transfers only balance what enters WM (retrieved + 1).
  EXPECT_EQ(transferCount(100, 0.41, 0.2, 2, 0.25), 3u);
  EXPECT_EQ(transferCount(100, 0.41, 0.2, 0, 0.41), 1u);
}

TEST(ReferenceTransferCount, WhatEnteredWmPlusOneOnlyOverTheLimit) {
  // RTAB-Map's Memory::forget(): what entered WM (the node from STM and 2 retrieved) plus one.
  EXPECT_EQ(referenceTransferCount(100, 0.25, 0.2, 3), 4u);
  EXPECT_EQ(referenceTransferCount(100, 5.0, 0.2, 1), 2u);  // however large the overshoot
  EXPECT_EQ(referenceTransferCount(100, 0.2, 0.2, 3), 0u);  // at the limit: nothing
  EXPECT_EQ(referenceTransferCount(100, 5.0, 0.0, 3), 0u);  // T = 0 disables memory management
  EXPECT_EQ(referenceTransferCount(2, 1.0, 0.2, 3), 2u);    // never more than WM holds
  EXPECT_EQ(referenceTransferCount(0, 1.0, 0.2, 0), 0u);
}

TEST(TransferRule, NamesRoundTripAndUnknownOnesAreRefused) {
  for (TransferRule r : {TransferRule::kProportional, TransferRule::kReference}) {
    TransferRule parsed = TransferRule::kProportional;
    ASSERT_TRUE(parseTransferRule(transferRuleName(r), &parsed).ok());
    EXPECT_EQ(parsed, r);
  }
  TransferRule parsed = TransferRule::kReference;
  EXPECT_FALSE(parseTransferRule("rtabmap", &parsed).ok());
  EXPECT_EQ(parsed, TransferRule::kReference);  // untouched
  MemoryConfig c;
  c.transfer_rule = static_cast<TransferRule>(7);
  EXPECT_FALSE(c.validate().ok());
}

TEST(SelectNodesToTransfer, LowestWeightThenOldestSkippingProtected) {
  const std::vector<TransferCandidate> c = {{5, 0}, {2, 1}, {3, 0}, {9, 0}, {1, 4}, {7, 1}};
  EXPECT_EQ(selectNodesToTransfer(c, {3}, 2), (std::vector<NodeId>{5, 9}));
  EXPECT_EQ(selectNodesToTransfer(c, {}, 4), (std::vector<NodeId>{3, 5, 9, 2}));
  EXPECT_EQ(selectNodesToTransfer(c, {3, 5, 9}, 3), (std::vector<NodeId>{2, 7, 1}));
  EXPECT_TRUE(selectNodesToTransfer(c, {1, 2, 3, 5, 7, 9}, 3).empty());
}

TEST(SelectImmunizedPathNodes, WithinRadiusInPathOrderUpToRatioOfWm) {
  const Pose2D robot(0, 0, 0);
  const std::vector<PathNode> path = {
      {11, Pose2D(1, 0, 0)}, {12, Pose2D(0, 3, 0)}, {13, Pose2D(5, 0, 0)}, {14, Pose2D(-2, 0, 1)}};
  // O = 0.25 of 8 WM nodes: at most 2.
  EXPECT_EQ(selectImmunizedPathNodes(path, robot, 4.0, 0.25, 8), (std::vector<NodeId>{11, 12}));
  EXPECT_EQ(selectImmunizedPathNodes(path, robot, 4.0, 0.25, 100),
            (std::vector<NodeId>{11, 12, 14}));
  EXPECT_EQ(selectImmunizedPathNodes(path, Pose2D(5, 0.5, 0), 1.0, 0.25, 100),
            (std::vector<NodeId>{13}));
  EXPECT_TRUE(selectImmunizedPathNodes(path, robot, 4.0, 0.25, 3).empty());  // floor(0.75) = 0
}

TEST(SelectNodesToRetrieve, PathFirstThenNearestLtmNeighborsOfHypothesis) {
  // RAM: 1 - 2 - 3 chain; LTM: 10, 11 linked to 1; 12 linked to 3; 20 requested by the path.
  const std::map<NodeId, std::vector<NodeId>> ram = {{1, {2, 10, 11}}, {2, {1, 3}}, {3, {2, 12}}};
  const auto in_ltm = [&](NodeId id) { return ram.count(id) == 0; };
  const auto neighbors = [&](NodeId id) { return ram.at(id); };
  EXPECT_EQ(selectNodesToRetrieve({}, 3, 2, in_ltm, neighbors), (std::vector<NodeId>{12, 10}));
  EXPECT_EQ(selectNodesToRetrieve({}, 1, 2, in_ltm, neighbors), (std::vector<NodeId>{10, 11}));
  EXPECT_EQ(selectNodesToRetrieve({20}, 1, 2, in_ltm, neighbors), (std::vector<NodeId>{20, 10}));
  EXPECT_EQ(selectNodesToRetrieve({20, 2}, kNoNode, 2, in_ltm, neighbors),
            (std::vector<NodeId>{20}));  // 2 is already in RAM
  EXPECT_TRUE(selectNodesToRetrieve({20}, 1, 0, in_ltm, neighbors).empty());
}

TEST(Link, InverseOfInverseIsTheOriginal) {
  Eigen::Matrix3d info;
  info << 40, 3, -2, 3, 10, 1, -2, 1, 90;
  const Link l(1, 2, LinkType::kLoopClosure, Pose2D(1.0, -2.0, 0.7), info);
  const Link back = l.inverse().inverse();
  EXPECT_EQ(back.from, 1);
  EXPECT_EQ(back.to, 2);
  EXPECT_NEAR(back.transform.x, 1.0, 1e-12);
  EXPECT_NEAR(back.transform.theta, 0.7, 1e-12);
  EXPECT_TRUE(back.information.isApprox(info, 1e-9));
}

TEST(Link, InverseInformationMatchesNumericalCovariancePropagation) {
  // Covariance of f(d) = inverse(T exp(d)) expressed as a right perturbation of inverse(T),
  // by finite differences of the Jacobian, compared with the analytic adjoint form.
  const Pose2D t(2.0, 1.0, 0.8);
  Eigen::Matrix3d cov;
  cov << 0.04, 0.01, 0.0, 0.01, 0.09, 0.002, 0.0, 0.002, 0.01;
  const Link l(1, 2, LinkType::kNeighbor, t, cov.inverse());
  Eigen::Matrix3d J;
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d[k] = h;
    // inv(T) * exp(e) = inv(T exp(d))  =>  exp(e) = T * inv(T exp(d))
    const Pose2D delta = t * (t * Pose2D(d.x(), d.y(), d.z())).inverse();
    J.col(k) = Eigen::Vector3d(delta.x, delta.y, delta.theta) / h;
  }
  const Eigen::Matrix3d numeric_cov = J * cov * J.transpose();
  EXPECT_TRUE(l.inverse().information.inverse().isApprox(numeric_cov, 1e-5));
}

TEST(Link, ValidityChecks) {
  std::string why;
  EXPECT_TRUE(Link(1, 2, LinkType::kNeighbor, Pose2D(1, 0, 0)).isValid(&why));
  EXPECT_FALSE(Link(1, 1, LinkType::kNeighbor, Pose2D()).isValid(&why));
  EXPECT_FALSE(Link(1, 2, LinkType::kNeighbor, Pose2D(NAN, 0, 0)).isValid(&why));
  Eigen::Matrix3d bad = Eigen::Matrix3d::Identity();
  bad(2, 2) = -1;
  EXPECT_FALSE(Link(1, 2, LinkType::kNeighbor, Pose2D(), bad).isValid(&why));
  EXPECT_NE(why.find("positive definite"), std::string::npos);
  Eigen::Matrix3d asym = Eigen::Matrix3d::Identity();
  asym(0, 1) = 0.5;
  EXPECT_FALSE(Link(1, 2, LinkType::kNeighbor, Pose2D(), asym).isValid(&why));
}

TEST(Link, ComposeChainsTransformsAndAddsCovariances) {
  // Two straight 1 m moves with independent x variance 0.01 each: 2 m with variance 0.02 in x.
  Eigen::Matrix3d info = Eigen::Matrix3d::Identity() * 100.0;
  const Link a(1, 2, LinkType::kNeighbor, Pose2D(1, 0, 0), info);
  const Link b(2, 3, LinkType::kNeighbor, Pose2D(1, 0, 0), info);
  const Link c = composeLinks(a, b, LinkType::kNeighborMerged);
  EXPECT_EQ(c.from, 1);
  EXPECT_EQ(c.to, 3);
  EXPECT_EQ(c.type, LinkType::kNeighborMerged);
  EXPECT_NEAR(c.transform.x, 2.0, 1e-12);
  const Eigen::Matrix3d cov = c.information.inverse();
  EXPECT_NEAR(cov(0, 0), 0.02, 1e-12);
  // The first link's heading uncertainty (0.01 rad^2) swings the second 1 m: +0.01 in y.
  EXPECT_NEAR(cov(1, 1), 0.02 + 0.01, 1e-12);
  EXPECT_NEAR(cov(2, 2), 0.02, 1e-12);
}

TEST(Link, FuseWeighsTwoEstimatesByTheirInformation) {
  // x: estimates 1.0 (variance 0.01) and 1.3 (variance 0.02): weights 2/3 and 1/3, so 1.1, and
  // variance 1 / (100 + 50). theta: 0 and 0.3 with equal information: 0.15.
  Eigen::Matrix3d ia = Eigen::Matrix3d::Identity() * 100.0, ib = Eigen::Matrix3d::Identity() * 100.0;
  ib(0, 0) = 50.0;
  const Link a(1, 2, LinkType::kNeighbor, Pose2D(1.0, 0, 0), ia);
  const Link b(1, 2, LinkType::kNeighbor, Pose2D(1.3, 0, 0.3), ib);
  const Link f = fuseLinks(a, b);
  EXPECT_EQ(f.from, 1);
  EXPECT_EQ(f.to, 2);
  EXPECT_NEAR(f.information(0, 0), 150.0, 1e-9);
  EXPECT_NEAR(f.information(2, 2), 200.0, 1e-9);
  EXPECT_NEAR(f.transform.theta, 0.15, 1e-9);
  // a's frame: delta x = 1/3 of b's offset (0.3 in a's frame), applied after a's zero rotation.
  EXPECT_NEAR(f.transform.x, 1.1, 1e-9);
  // Fusing with an estimate of negligible information keeps a.
  const Link g = fuseLinks(a, Link(1, 2, LinkType::kNeighbor, Pose2D(5, 5, 1), Eigen::Matrix3d::Identity() * 1e-9));
  EXPECT_NEAR(g.transform.x, 1.0, 1e-6);
  EXPECT_NEAR(g.transform.y, 0.0, 1e-6);
}

}  // namespace
}  // namespace core
}  // namespace splam_mm
