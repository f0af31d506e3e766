#include <gtest/gtest.h>

#include <cmath>

#include "splam_mm/core/laser/proximity_detection.h"

using namespace splam_mm::core;

namespace {

struct Segment {
  Eigen::Vector2d a, b;
};

// A 12 x 6 m room with a 1 x 1 m pillar and a wall stub: enough structure for ICP in x, y, theta.
std::vector<Segment> room() {
  std::vector<Segment> w;
  auto box = [&](double x0, double y0, double x1, double y1) {
    w.push_back({{x0, y0}, {x1, y0}});
    w.push_back({{x1, y0}, {x1, y1}});
    w.push_back({{x1, y1}, {x0, y1}});
    w.push_back({{x0, y1}, {x0, y0}});
  };
  box(-3, -3, 9, 3);
  box(3.5, 1.2, 4.5, 2.2);
  w.push_back({{0.5, -3}, {0.5, -1.8}});
  return w;
}

// 361 beams over 360 deg from `pose` (laser at the base), ranges up to 8 m.
LaserScan2D render(const Pose2D& pose, const std::vector<Segment>& world) {
  LaserScan2D s;
  s.max_range = 8.f;
  for (int i = 0; i < 361; ++i) {
    const double a = pose.theta - M_PI + i * (2 * M_PI / 361);
    const Eigen::Vector2d o = pose.translation(), d(std::cos(a), std::sin(a));
    double best = 8.0;
    for (const Segment& seg : world) {
      const Eigen::Vector2d e = seg.b - seg.a;
      const double den = d.x() * e.y() - d.y() * e.x();
      if (std::abs(den) < 1e-12) continue;
      const Eigen::Vector2d w = seg.a - o;
      const double t = (w.x() * e.y() - w.y() * e.x()) / den;
      const double u = (w.x() * d.y() - w.y() * d.x()) / den;
      if (t > 0 && u >= 0 && u <= 1) best = std::min(best, t);
    }
    if (best < 8.0) {
      const Eigen::Vector2d p = pose.inverse().transformPoint(o + best * d);
      s.points.push_back(p.cast<float>());
    }
  }
  return s;
}

// Old trajectory A: ids 1..10 along y = 0 (x = 0, 0.5, ..., 4.5); old trajectory B: ids 20..25 at
// y = 1.5 (its own neighbor chain, not linked to A); far node 30; STM 40..44 right around the robot.
struct Scene {
  ProximityInput input;
  std::map<NodeId, LaserScan2D> scans;
  std::map<NodeId, Pose2D> truth;
  ScanProvider provider() const {
    return [this](NodeId id) -> const LaserScan2D* {
      auto it = scans.find(id);
      return it == scans.end() ? nullptr : &it->second;
    };
  }
};

Scene scene(const Pose2D& new_truth, const Pose2D& new_estimate) {
  Scene s;
  const auto w = room();
  auto add = [&](NodeId id, const Pose2D& p) {
    s.truth[id] = p;
    s.input.poses[id] = p;
    s.scans[id] = render(p, w);
  };
  for (int i = 0; i < 10; ++i) add(1 + i, Pose2D(0.5 * i, 0.0, 0.0));
  for (int i = 0; i < 6; ++i) add(20 + i, Pose2D(0.5 * i, 1.5, 0.1));
  add(30, Pose2D(20.0, 0.0, 0.0));
  for (int i = 0; i < 5; ++i) add(40 + i, Pose2D(2.3 + 0.1 * i, -0.2, 0.0));
  for (int i = 1; i < 10; ++i) s.input.links.emplace_back(i, i + 1, LinkType::kNeighbor, Pose2D(0.5, 0, 0));
  for (int i = 20; i < 25; ++i) s.input.links.emplace_back(i, i + 1, LinkType::kNeighbor, Pose2D(0.5, 0, 0));
  for (int i = 40; i < 44; ++i) s.input.links.emplace_back(i, i + 1, LinkType::kNeighbor, Pose2D(0.1, 0, 0));
  s.input.links.emplace_back(10, 40, LinkType::kNeighbor, Pose2D(-2.2, -0.2, 0));  // A leads to STM
  s.input.stm = {40, 41, 42, 43, 44};
  s.input.new_id = 50;
  s.input.new_pose = new_estimate;
  s.input.new_scan = render(new_truth, w);
  s.truth[50] = new_truth;
  return s;
}

}  // namespace

TEST(ProximityDetection, GroupsCandidatesByNeighborLinks) {
  const Scene s = scene(Pose2D(2.1, 0.1, 0.05), Pose2D(2.1, 0.1, 0.05));
  const auto groups = proximityGroups(s.input, ProximityConfig());
  // Within 4 m of (2.1, 0.1): A's nodes x = 0..4.5 except none (all within 4 m: x in [-1.9, 6.1]),
  // B's six nodes; not the far node 30, not STM 40..44 (even though A links to them).
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].nodes, (std::vector<NodeId>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
  EXPECT_EQ(groups[0].nearest, 5);  // (2.0, 0): 0.141 m away
  EXPECT_NEAR(groups[0].distance, std::hypot(0.1, 0.1), 1e-12);
  EXPECT_EQ(groups[1].nodes, (std::vector<NodeId>{20, 21, 22, 23, 24, 25}));
  EXPECT_EQ(groups[1].nearest, 24);  // (2.0, 1.5): 1.40 m away
}

TEST(ProximityDetection, RadiusSplitsAGroupAndDropsFarNodes) {
  const Scene s = scene(Pose2D(0.0, 0.0, 0.0), Pose2D(0.0, 0.0, 0.0));
  ProximityConfig c;
  c.radius = 1.2;  // A's nodes x <= 1.0 and B's none (1.5 m away)
  const auto groups = proximityGroups(s.input, c);
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_EQ(groups[0].nodes, (std::vector<NodeId>{1, 2, 3}));
  EXPECT_EQ(groups[0].nearest, 1);
}

TEST(ProximityDetection, IcpProximityLinkCorrectsTheGraphGuess) {
  // The robot is truly at (2.1, 0.1, 0.05) but the graph believes (2.2, 0.05, 0.02).
  const Scene s = scene(Pose2D(2.1, 0.1, 0.05), Pose2D(2.2, 0.05, 0.02));
  ProximityResult r;
  ASSERT_TRUE(detectProximity(s.input, ProximityConfig(), s.provider(), nullptr, &r).ok());
  EXPECT_EQ(r.too_far, 1);  // group B: nearest node 1.4 m > L
  ASSERT_EQ(r.links.size(), 1u) << (r.rejections.empty() ? "" : r.rejections[0]);
  const Link& l = r.links[0];
  EXPECT_EQ(l.from, 50);
  EXPECT_EQ(l.to, 5);
  EXPECT_EQ(l.type, LinkType::kProximity);
  const Pose2D truth = s.truth.at(50).inverse() * s.truth.at(5);
  EXPECT_LT(translationDistance(l.transform, truth), 0.01);
  EXPECT_LT(angleDistance(l.transform, truth), 0.005);
  EXPECT_TRUE(l.isValid());
}

TEST(ProximityDetection, CorrelativeSearchRecoversAGuessBeyondIcpReach) {
  // The graph believes (2.85, -0.4, 0.33): 0.9 m and 16 deg from the truth (2.1, 0.1, 0.05).
  const Scene s = scene(Pose2D(2.1, 0.1, 0.05), Pose2D(2.85, -0.4, 0.33));
  const Pose2D truth = s.truth.at(50).inverse() * s.truth.at(7);  // nearest node: 7 at (3.0, 0)
  // This room is simple enough for ICP's own basin; its correction limit (0.5 m here) makes plain
  // ICP from the guess refuse, as a far revisit does on the real logs.
  ProximityConfig c;
  c.icp.max_translation = 0.5;
  c.correlative.mode = 0;  // plain ICP: no link, or a wrong one
  ProximityResult plain;
  ASSERT_TRUE(detectProximity(s.input, c, s.provider(), nullptr, &plain).ok());
  const bool plain_ok = plain.links.size() == 1 && translationDistance(plain.links[0].transform, truth) < 0.05;
  EXPECT_FALSE(plain_ok);
  for (int mode : {1, 2}) {
    c.correlative.mode = mode;
    ProximityResult r;
    ASSERT_TRUE(detectProximity(s.input, c, s.provider(), nullptr, &r).ok());
    ASSERT_EQ(r.links.size(), 1u) << "mode " << mode << ": " << (r.rejections.empty() ? "" : r.rejections[0]);
    EXPECT_EQ(r.links[0].to, 7);
    EXPECT_EQ(r.correlative_links, 1);
    EXPECT_LT(translationDistance(r.links[0].transform, truth), 0.01) << "mode " << mode;
    EXPECT_LT(angleDistance(r.links[0].transform, truth), 0.005) << "mode " << mode;
  }
}

TEST(ProximityDetection, InformationScaleMultipliesTheLinkInformation) {
  const Scene s = scene(Pose2D(2.1, 0.1, 0.05), Pose2D(2.2, 0.05, 0.02));
  ProximityConfig c;
  ProximityResult one, scaled;
  ASSERT_TRUE(detectProximity(s.input, c, s.provider(), nullptr, &one).ok());
  c.icp.information_scale = 0.25;
  ASSERT_TRUE(detectProximity(s.input, c, s.provider(), nullptr, &scaled).ok());
  ASSERT_EQ(one.links.size(), 1u);
  ASSERT_EQ(scaled.links.size(), 1u);
  EXPECT_TRUE(scaled.links[0].information.isApprox(0.25 * one.links[0].information, 1e-9));
  c.icp.information_scale = 0.0;
  EXPECT_FALSE(c.validate().ok());
}

TEST(ProximityDetection, GroupAlreadyLinkedByALoopClosureIsSkipped) {
  Scene s = scene(Pose2D(2.1, 0.1, 0.05), Pose2D(2.1, 0.1, 0.05));
  s.input.links.emplace_back(50, 7, LinkType::kLoopClosure, Pose2D(0.9, -0.1, 0));
  ProximityResult r;
  ASSERT_TRUE(detectProximity(s.input, ProximityConfig(), s.provider(), nullptr, &r).ok());
  EXPECT_TRUE(r.links.empty());
  EXPECT_EQ(r.already_linked, 1);
}

TEST(ProximityDetection, VisualProximityComesFirst) {
  const Scene s = scene(Pose2D(2.1, 0.1, 0.05), Pose2D(2.1, 0.1, 0.05));
  NodeId asked = kNoNode;
  const VisualRegistration visual = [&](NodeId from, NodeId to, Link* link) {
    EXPECT_EQ(from, 50);
    asked = to;
    *link = Link(from, to, LinkType::kLoopClosure, Pose2D(-0.1, -0.1, -0.05));
    return true;
  };
  int scan_requests = 0;
  const ScanProvider counting = [&](NodeId id) -> const LaserScan2D* {
    ++scan_requests;
    return &s.scans.at(id);
  };
  ProximityResult r;
  ASSERT_TRUE(detectProximity(s.input, ProximityConfig(), counting, visual, &r).ok());
  EXPECT_EQ(asked, 5);
  ASSERT_EQ(r.links.size(), 1u);
  EXPECT_EQ(r.links[0].type, LinkType::kVisualProximity);
  EXPECT_EQ(scan_requests, 0);  // no ICP
}

TEST(ProximityDetection, MergeKeepsTheMostRecentNodePerCluster) {
  // Ten nodes 0.1 m apart; node k has k points. L = 0.5: node 10 (x = 0.9) is kept, 9..5 are within
  // 0.5 m of it, node 4 (x = 0.3, 0.6 m away) is kept, 3..1 are within 0.5 m of node 4.
  std::map<NodeId, Pose2D> poses;
  std::map<NodeId, LaserScan2D> scans;
  std::vector<NodeId> ids;
  for (int k = 1; k <= 10; ++k) {
    poses[k] = Pose2D(0.1 * (k - 1), 0.0, 0.0);
    scans[k].points.assign(k, Eigen::Vector2f(1.f, 0.f));
    ids.push_back(k);
  }
  const LaserScan2D merged = mergeGroupScans(ids, 4, poses, 0.5, [&](NodeId id) { return &scans.at(id); });
  ASSERT_EQ(merged.points.size(), 14u);
  // Node 10's points (1, 0) in its frame are at x = 1.9 in the world, 1.6 in node 4's frame.
  EXPECT_NEAR(merged.points[0].x(), 1.6f, 1e-5);
  EXPECT_NEAR(merged.points[13].x(), 1.0f, 1e-5);
}

TEST(ProximityDetection, UnrelatedScanIsRejectedNotLinked) {
  Scene s = scene(Pose2D(2.1, 0.1, 0.05), Pose2D(2.1, 0.1, 0.05));
  // The new scan comes from a different, narrow corridor.
  std::vector<Segment> corridor{{{-10, -0.8}, {10, -0.8}}, {{-10, 0.8}, {10, 0.8}}, {{1.3, -0.8}, {1.3, 0.8}}};
  s.input.new_scan = render(Pose2D(0.0, 0.0, 0.0), corridor);
  ProximityResult r;
  ASSERT_TRUE(detectProximity(s.input, ProximityConfig(), s.provider(), nullptr, &r).ok());
  EXPECT_TRUE(r.links.empty());
  EXPECT_EQ(r.icp_rejected, 1);
  ASSERT_EQ(r.rejections.size(), 1u);
}

TEST(ProximityDetection, BadInputIsAnError) {
  Scene s = scene(Pose2D(2.1, 0.1, 0.05), Pose2D(2.1, 0.1, 0.05));
  ProximityResult r;
  ProximityConfig c;
  c.close_radius = 5.0;  // > R
  EXPECT_FALSE(detectProximity(s.input, c, s.provider(), nullptr, &r).ok());
  s.input.new_pose.x = std::nan("");
  EXPECT_FALSE(detectProximity(s.input, ProximityConfig(), s.provider(), nullptr, &r).ok());
  // A new scan with too few points: an ICP rejection, not a crash.
  Scene t = scene(Pose2D(2.1, 0.1, 0.05), Pose2D(2.1, 0.1, 0.05));
  t.input.new_scan.points.resize(3);
  ASSERT_TRUE(detectProximity(t.input, ProximityConfig(), t.provider(), nullptr, &r).ok());
  EXPECT_TRUE(r.links.empty());
  EXPECT_EQ(r.icp_rejected, 1);
}
