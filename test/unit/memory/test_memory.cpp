#include <gtest/gtest.h>

#include "splam_mm/core/memory/memory.h"
#include "splam_mm/core/memory/sqlite_store.h"
#include "test_helpers.h"

namespace splam_mm {
namespace core {
namespace {

using test::makeNode;
using test::TempDb;

std::shared_ptr<SqliteStore> openStore(const std::string& path) {
  Status s;
  std::shared_ptr<SqliteStore> store(SqliteStore::open(path, {}, &s).release());
  EXPECT_TRUE(s.ok()) << s.toString();
  return store;
}

MemoryConfig smallConfig(int stm_size) {
  MemoryConfig c;
  c.stm_size = stm_size;
  return c;
}

/** Adds nodes at x = 1, 2, ..., n along a straight line, committing each iteration under T. */
void addLine(Memory* m, int n) {
  for (int i = 1; i <= n; ++i) {
    ASSERT_TRUE(m->addNode(makeNode(i, 0, 0)).added);
    ASSERT_TRUE(m->endIteration(0.0).store_status.ok());
  }
}

TEST(Memory, StmKeepsTheNewestSNodesAndLinksThemWithOdometry) {
  Memory m(smallConfig(20), nullptr);
  ASSERT_TRUE(m.init(0.0).ok());
  for (int i = 0; i < 25; ++i) ASSERT_TRUE(m.addNode(makeNode(i, 0, 0)).added);
  EXPECT_EQ(m.stm().size(), 20u);
  EXPECT_EQ(m.stm().front(), 6);
  EXPECT_EQ(m.wm(), (std::set<NodeId>{1, 2, 3, 4, 5}));
  // A turn: from (1, 0, 0) to (1, 1, pi/2) the robot moved 1 m to its left and turned left.
  Memory t(smallConfig(20), nullptr);
  ASSERT_TRUE(t.init(0.0).ok());
  t.addNode(makeNode(1, 0, 0));
  t.addNode(makeNode(1, 1, M_PI / 2));
  const Link& l = t.node(1)->links.at(2);
  EXPECT_EQ(l.type, LinkType::kNeighbor);
  EXPECT_NEAR(l.transform.x, 0.0, 1e-12);
  EXPECT_NEAR(l.transform.y, 1.0, 1e-12);
  EXPECT_NEAR(l.transform.theta, M_PI / 2, 1e-12);
  EXPECT_NEAR(t.node(2)->links.at(1).transform.x, -1.0, 1e-12);  // seen from node 2: 1 m behind
}

TEST(Memory, DiscardsANodeWhenOdometryDidNotChange) {
  Memory m(smallConfig(20), nullptr);
  ASSERT_TRUE(m.init(0.0).ok());
  EXPECT_TRUE(m.addNode(makeNode(1, 2, 0.3)).added);
  const AddNodeResult r = m.addNode(makeNode(1, 2, 0.3));
  EXPECT_FALSE(r.added);
  EXPECT_NE(r.reason.find("did not change"), std::string::npos);
  EXPECT_EQ(m.nodes().size(), 1u);
  EXPECT_TRUE(m.addNode(makeNode(1, 2, 0.31)).added);  // turning in place is moving
  EXPECT_FALSE(m.addNode(makeNode(NAN, 2, 0.3)).added);
}

TEST(Memory, SimilarPreviousNodeGainsWeight) {
  MemoryConfig c = smallConfig(20);
  c.similarity_threshold = 0.5;
  Memory m(c, nullptr);
  ASSERT_TRUE(m.init(0.0).ok());
  m.addNode(makeNode(0, 0, 0, {1, 2, 3, 4}));
  AddNodeResult r = m.addNode(makeNode(1, 0, 0, {1, 2, 3, 9}));  // 3 of 4 words shared
  EXPECT_DOUBLE_EQ(r.similarity, 0.75);
  EXPECT_TRUE(r.previous_weight_increased);
  EXPECT_EQ(m.node(1)->weight, 1);
  r = m.addNode(makeNode(2, 0, 0, {1, 5, 6, 7}));  // 1 of 4 with node 2: below 0.5
  EXPECT_FALSE(r.previous_weight_increased);
  EXPECT_EQ(m.node(2)->weight, 0);
  m.setSimilarityFunction([](const Node&, const Node&) { return 0.5; });
  m.addNode(makeNode(3, 0, 0));
  EXPECT_EQ(m.node(3)->weight, 1);
}

/** 8 nodes on a line with S = 2, weights 3 on node 1 and 1 on node 4, then one iteration at
 *  twice T: half of WM (3 nodes) goes to LTM. Weight 0: 2, 3, 5, 6; 6 is linked to STM node 7. */
IterationResult lineWithTransfer(Memory* m) {
  addLine(m, 8);  // WM 1..6, STM 7, 8
  EXPECT_EQ(m->wm(), (std::set<NodeId>{1, 2, 3, 4, 5, 6}));
  m->setWeight(1, 3);
  m->setWeight(4, 1);
  return m->endIteration(0.4);
}

TEST(Memory, TransfersLowestWeightOldestFirstNeverNodesLinkedToStm) {
  TempDb tmp("transfer");
  Memory m(smallConfig(2), openStore(tmp.path()));
  ASSERT_TRUE(m.init(0.0).ok());
  const IterationResult r = lineWithTransfer(&m);
  ASSERT_TRUE(r.store_status.ok()) << r.store_status.toString();
  EXPECT_EQ(r.requested_transfers, 3u);
  EXPECT_EQ(r.transferred, (std::vector<NodeId>{2, 3, 5}));
  EXPECT_EQ(m.wm(), (std::set<NodeId>{1, 4, 6}));
  EXPECT_TRUE(m.inLtm(3));
  EXPECT_FALSE(m.inLtm(4));
  EXPECT_EQ(m.ltmSize(), 3u);
  EXPECT_EQ(m.totalNodes(), 8u);
  // Links to LTM nodes stay on the RAM side.
  EXPECT_EQ(m.node(4)->links.count(3), 1u);
}

TEST(Memory, ReferenceRuleTransfersWhatEnteredWmPlusOneHoweverLargeTheOvershoot) {
  TempDb tmp("transfer_reference");
  MemoryConfig c = smallConfig(2);
  c.transfer_rule = TransferRule::kReference;
  Memory m(c, openStore(tmp.path()));
  ASSERT_TRUE(m.init(0.0).ok());
  addLine(&m, 8);  // WM 1..6, STM 7, 8
  m.setWeight(1, 3);
  m.setWeight(4, 1);
  ASSERT_TRUE(m.addNode(makeNode(9, 0, 0)).added);  // node 7 enters WM
  // Ten times T: one node entered WM, so two go (weight 0, oldest first: 2 and 3; the proportional
  // rule would take 90% of WM).
  const IterationResult r = m.endIteration(2.0);
  ASSERT_TRUE(r.store_status.ok()) << r.store_status.toString();
  EXPECT_EQ(r.requested_transfers, 2u);
  EXPECT_EQ(r.transferred, (std::vector<NodeId>{2, 3}));
  EXPECT_EQ(m.wm(), (std::set<NodeId>{1, 4, 5, 6, 7}));
  // The next iteration over T with nothing new in WM: one node (5).
  const IterationResult r2 = m.endIteration(2.0);
  EXPECT_EQ(r2.transferred, (std::vector<NodeId>{5}));
}

TEST(Memory, ImmunizedPathNodesAreNotTransferredAndLtmOnesAreRetrieved) {
  TempDb tmp("immunize");
  MemoryConfig c = smallConfig(2);
  c.path_immunization_ratio = 1.0;  // O x |WM| does not limit this test
  Memory m(c, openStore(tmp.path()));
  ASSERT_TRUE(m.init(0.0).ok());
  addLine(&m, 8);
  // Path through nodes 2 and 3 (x = 2, 3), robot at x = 1: both within R = 4 m.
  m.setPlannedPath({{2, Pose2D(2, 0, 0)}, {3, Pose2D(3, 0, 0)}}, Pose2D(1, 0, 0));
  EXPECT_EQ(m.immunized(), (std::set<NodeId>{2, 3}));
  IterationResult r = m.endIteration(0.4);
  EXPECT_EQ(r.transferred, (std::vector<NodeId>{1, 4, 5}));
  // A new path through LTM nodes 4 and 5: requested, then retrieved (M = 2 per iteration).
  m.setPlannedPath({{4, Pose2D(4, 0, 0)}, {5, Pose2D(5, 0, 0)}}, Pose2D(3, 0, 0));
  const RetrievalResult got = m.retrieve(kNoNode);
  ASSERT_TRUE(got.status.ok()) << got.status.toString();
  EXPECT_EQ(got.retrieved, (std::vector<NodeId>{4, 5}));
  ASSERT_TRUE(m.inWm(5));
  EXPECT_EQ(m.node(5)->data.rgb_jpeg, makeNode(5, 0, 0).data.rgb_jpeg);  // with its data
  EXPECT_NEAR(m.node(5)->links.at(6).transform.x, 1.0, 1e-12);         // and its links
  EXPECT_NEAR(m.node(4)->links.at(3).transform.x, -1.0, 1e-12);
  // Just-retrieved nodes are not sent straight back.
  r = m.endIteration(10.0);
  for (NodeId id : r.transferred) {
    EXPECT_NE(id, 4);
    EXPECT_NE(id, 5);
  }
}

TEST(Memory, RetrievesLtmNeighborsOfTheHighestHypothesisAtMostM) {
  TempDb tmp("retrieve");
  Memory m(smallConfig(2), openStore(tmp.path()));
  ASSERT_TRUE(m.init(0.0).ok());
  lineWithTransfer(&m);  // 2, 3, 5 go to LTM
  RetrievalResult r = m.retrieve(4);  // hypothesis 4: neighbors 3 and 5 are in LTM
  ASSERT_TRUE(r.status.ok());
  EXPECT_EQ(r.retrieved, (std::vector<NodeId>{3, 5}));
  EXPECT_TRUE(m.inWm(3));
  r = m.retrieve(4);  // next iteration: 3's LTM neighbor 2 is the nearest one left
  EXPECT_EQ(r.retrieved, (std::vector<NodeId>{2}));
  EXPECT_EQ(m.ltmSize(), 0u);
}

TEST(Memory, LocalMapIsTheRamComponentGlobalMapSpansLtm) {
  TempDb tmp("maps");
  Memory m(smallConfig(2), openStore(tmp.path()));
  ASSERT_TRUE(m.init(0.0).ok());
  lineWithTransfer(&m);  // 2, 3, 5 to LTM: RAM holds 1, 4, 6, 7, 8
  const GraphSnapshot local = m.localMap();
  EXPECT_EQ(local.nodes.size(), 3u);  // 6 - 7 - 8; 1 and 4 are cut off by LTM nodes
  EXPECT_TRUE(local.nodes.count(6) && local.nodes.count(8));
  EXPECT_EQ(local.links.size(), 2u);
  GraphSnapshot global;
  ASSERT_TRUE(m.globalMap(&global).ok());
  EXPECT_EQ(global.nodes.size(), 8u);
  EXPECT_EQ(global.links.size(), 7u);
  EXPECT_NEAR(global.nodes.at(3).pose.x, 3.0, 1e-12);
}

TEST(Memory, GraphReductionMergesANodeIntoItsLoopClosure) {
  TempDb tmp("reduce");
  MemoryConfig c = smallConfig(2);
  c.graph_reduction = true;
  Memory m(c, openStore(tmp.path()));
  ASSERT_TRUE(m.init(0.0).ok());
  for (int i = 0; i < 5; ++i) m.addNode(makeNode(i, 0, 0));  // ids 1..5 at x = 0..4
  // Node 4 (x = 3) recognizes node 1 (x = 0): node 1 is 3 m behind it.
  ASSERT_TRUE(m.addLink(Link(4, 1, LinkType::kLoopClosure, Pose2D(-3, 0, 0))).ok());
  m.setWeight(4, 2);
  ASSERT_TRUE(m.inStm(4));
  const AddNodeResult r = m.addNode(makeNode(5, 0, 0));  // node 4 leaves STM
  EXPECT_EQ(r.reduced, std::vector<NodeId>{4});
  EXPECT_FALSE(m.inRam(4));
  // Node 4's neighbors 3 (x = 2) and 5 (x = 4) now hang on node 1 by merged links.
  ASSERT_TRUE(m.hasLink(1, 3));
  ASSERT_TRUE(m.hasLink(1, 5));
  EXPECT_EQ(m.node(1)->links.at(3).type, LinkType::kNeighborMerged);
  EXPECT_NEAR(m.node(1)->links.at(3).transform.x, 2.0, 1e-12);
  EXPECT_NEAR(m.node(1)->links.at(5).transform.x, 4.0, 1e-12);
  EXPECT_NEAR(m.node(5)->links.at(1).transform.x, -4.0, 1e-12);
  EXPECT_EQ(m.node(1)->weight, 2);  // the merged node's weight is kept
  ASSERT_TRUE(m.endIteration(0.0).store_status.ok());
  GraphSnapshot global;
  ASSERT_TRUE(m.globalMap(&global).ok());
  EXPECT_EQ(global.nodes.count(4), 0u);
  EXPECT_EQ(global.nodes.size(), 5u);  // 1, 2, 3, 5, 6 still connected
  // Nodes without loop links are kept (several appearances of a place are preserved).
  EXPECT_TRUE(m.inRam(2));
}

// A revisit: consecutive nodes each recognize the old place. Node 4's reduction leaves node 5 a
// merged link to node 1; that link is not merged again, so it does not keep node 5 from being
// reduced in turn into node 2 (its proximity link to node 3 is not copied: node 2 has its own).
TEST(Memory, GraphReductionGoesOnAlongARevisitAndKeepsProximityLinks) {
  TempDb tmp("reduce_revisit");
  MemoryConfig c = smallConfig(2);
  c.graph_reduction = true;
  Memory m(c, openStore(tmp.path()));
  ASSERT_TRUE(m.init(0.0).ok());
  for (int i = 0; i < 3; ++i) m.addNode(makeNode(i, 0, 0));  // ids 1..3 at x = 0..2: the old path
  m.addNode(makeNode(0, 0, 0));                               // 4 at x = 0: back at node 1
  m.addNode(makeNode(1, 0, 0));                               // 5 at x = 1: at node 2
  ASSERT_TRUE(m.addLink(Link(4, 1, LinkType::kLoopClosure, Pose2D(0, 0, 0))).ok());
  ASSERT_TRUE(m.addLink(Link(5, 2, LinkType::kLoopClosure, Pose2D(0, 0, 0))).ok());
  ASSERT_TRUE(m.addLink(Link(5, 3, LinkType::kProximity, Pose2D(1, 0, 0))).ok());
  EXPECT_EQ(m.addNode(makeNode(2, 0, 0)).reduced, std::vector<NodeId>{4});  // 4 leaves STM
  ASSERT_TRUE(m.hasLink(1, 5));
  EXPECT_EQ(m.node(5)->links.at(1).type, LinkType::kNeighborMerged);
  EXPECT_EQ(m.addNode(makeNode(3, 0, 0)).reduced, std::vector<NodeId>{5});  // then 5
  EXPECT_FALSE(m.inRam(5));
  ASSERT_TRUE(m.hasLink(2, 6));  // 5's neighbor 6 (x = 2) hangs on node 2 (x = 1)
  EXPECT_EQ(m.node(2)->links.at(6).type, LinkType::kNeighborMerged);
  EXPECT_NEAR(m.node(2)->links.at(6).transform.x, 1.0, 1e-12);
  EXPECT_FALSE(m.hasLink(1, 5));  // 5's merged link went with it
  // Node 2 already had its own link to 3, so the proximity link was not duplicated.
  EXPECT_EQ(m.node(2)->links.at(3).type, LinkType::kNeighbor);
  ASSERT_TRUE(m.endIteration(0.0).store_status.ok());
  GraphSnapshot global;
  ASSERT_TRUE(m.globalMap(&global).ok());
  EXPECT_EQ(global.nodes.size(), 5u);  // 1, 2, 3, 6, 7: one connected map
  EXPECT_EQ(global.componentOf(7).nodes.size(), 5u);
}

TEST(Memory, GraphReductionCarriesAProximityLinkToTheLoopClosureNode) {
  MemoryConfig c = smallConfig(2);
  c.graph_reduction = true;
  Memory m(c, nullptr);
  ASSERT_TRUE(m.init(0.0).ok());
  for (int i = 0; i < 3; ++i) m.addNode(makeNode(i, 0, 0));  // 1..3 at x = 0..2
  m.addNode(makeNode(5, 0, 0));                               // 4 at x = 5
  m.addNode(makeNode(10, 0, 0));                              // 5 at x = 10: sees node 1 again
  ASSERT_TRUE(m.addLink(Link(5, 1, LinkType::kLoopClosure, Pose2D(-10, 0, 0))).ok());
  ASSERT_TRUE(m.addLink(Link(5, 3, LinkType::kProximity, Pose2D(-8, 0, 0))).ok());
  m.addNode(makeNode(11, 0, 0));                              // 6: 4 leaves STM (no loop link: kept)
  EXPECT_EQ(m.addNode(makeNode(12, 0, 0)).reduced, std::vector<NodeId>{5});
  EXPECT_TRUE(m.inRam(4));
  // 1 -> 3: node 5's proximity measurement, seen from node 1 (m^-1 * p = (+10) + (-8)).
  ASSERT_TRUE(m.hasLink(1, 3));
  const Link& l = m.node(1)->links.at(3);
  EXPECT_EQ(l.type, LinkType::kProximity);
  EXPECT_NEAR(l.transform.x, 2.0, 1e-12);
  ASSERT_TRUE(m.hasLink(1, 6));
  EXPECT_NEAR(m.node(1)->links.at(6).transform.x, 11.0, 1e-12);
}

TEST(Memory, GraphReductionIsOffByDefault) {
  Memory m(smallConfig(2), nullptr);
  ASSERT_TRUE(m.init(0.0).ok());
  for (int i = 0; i < 5; ++i) m.addNode(makeNode(i, 0, 0));
  ASSERT_TRUE(m.addLink(Link(4, 1, LinkType::kLoopClosure, Pose2D(-3, 0, 0))).ok());
  EXPECT_TRUE(m.addNode(makeNode(5, 0, 0)).reduced.empty());
  EXPECT_TRUE(m.inRam(4));
}

TEST(Memory, AddLinkRefusesBadLinks) {
  Memory m(smallConfig(5), nullptr);
  ASSERT_TRUE(m.init(0.0).ok());
  m.addNode(makeNode(0, 0, 0));
  m.addNode(makeNode(1, 0, 0));
  m.addNode(makeNode(2, 0, 0));
  EXPECT_EQ(m.addLink(Link(1, 42, LinkType::kLoopClosure, Pose2D())).code(), StatusCode::kNotFound);
  Eigen::Matrix3d bad = Eigen::Matrix3d::Zero();
  EXPECT_EQ(m.addLink(Link(1, 3, LinkType::kLoopClosure, Pose2D(), bad)).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(m.addLink(Link(1, 2, LinkType::kLoopClosure, Pose2D(1, 0, 0))).code(),
            StatusCode::kInvalidArgument);  // already neighbors
  // Same type replaces (an ICP-refined neighbor link); a real link replaces a temporary one.
  ASSERT_TRUE(m.addLink(Link(1, 2, LinkType::kNeighbor, Pose2D(0.9, 0, 0))).ok());
  EXPECT_NEAR(m.node(2)->links.at(1).transform.x, -0.9, 1e-12);
  ASSERT_TRUE(m.addLink(Link(3, 1, LinkType::kTemporary, Pose2D(-2, 0, 0))).ok());
  ASSERT_TRUE(m.addLink(Link(3, 1, LinkType::kProximity, Pose2D(-2, 0, 0))).ok());
  EXPECT_EQ(m.node(1)->links.at(3).type, LinkType::kProximity);
  EXPECT_TRUE(m.removeLink(1, 3));
  EXPECT_FALSE(m.hasLink(3, 1));
}

TEST(Memory, ReopeningContinuesIdsInANewSessionWithTheLastWorkingMemory) {
  TempDb tmp("reopen");
  {
    Memory m(smallConfig(2), openStore(tmp.path()));
    ASSERT_TRUE(m.init(0.0).ok());
    EXPECT_EQ(m.mapId(), 1);
    lineWithTransfer(&m);  // RAM keeps 1, 4, 6, 7, 8
    ASSERT_TRUE(m.setLabel(7, "charger").ok());
    ASSERT_TRUE(m.endIteration(0.0).store_status.ok());
  }
  Memory m(smallConfig(2), openStore(tmp.path()));
  ASSERT_TRUE(m.init(100.0).ok());
  EXPECT_EQ(m.mapId(), 2);
  EXPECT_EQ(m.wm(), (std::set<NodeId>{1, 4, 6, 7, 8}));
  EXPECT_TRUE(m.stm().empty());
  EXPECT_EQ(m.node(7)->label, "charger");
  EXPECT_EQ(m.ltmSize(), 3u);
  const AddNodeResult r = m.addNode(makeNode(0, 0, 0));  // odometry reset: same pose as node 1
  ASSERT_TRUE(r.added);
  EXPECT_EQ(r.id, 9);
  EXPECT_EQ(m.node(9)->map_id, 2);
  EXPECT_TRUE(m.node(9)->links.empty());  // a new session starts a new, unlinked map
  ASSERT_TRUE(m.addNode(makeNode(1, 0, 0)).added);
  EXPECT_TRUE(m.hasLink(9, 10));
}

TEST(Memory, NewSessionMovesStmToWmAndBreaksTheChain) {
  Memory m(smallConfig(20), nullptr);
  ASSERT_TRUE(m.init(0.0).ok());
  m.addNode(makeNode(0, 0, 0));
  m.addNode(makeNode(1, 0, 0));
  EXPECT_EQ(m.newSession(5.0), 2);
  EXPECT_TRUE(m.stm().empty());
  EXPECT_EQ(m.wm().size(), 2u);
  m.addNode(makeNode(0, 0, 0));
  EXPECT_TRUE(m.node(3)->links.empty());
  EXPECT_EQ(m.localMap().nodes.size(), 1u);  // the newest node's own map only
}

TEST(Memory, RejectsInvalidConfiguration) {
  MemoryConfig c;
  c.stm_size = 0;
  EXPECT_EQ(Memory(c, nullptr).init(0.0).code(), StatusCode::kInvalidArgument);
  c = MemoryConfig();
  c.time_limit = -1;
  EXPECT_FALSE(c.validate().ok());
  c = MemoryConfig();
  c.path_immunization_ratio = 1.5;
  EXPECT_NE(c.validate().message().find("path_immunization_ratio"), std::string::npos);
  EXPECT_TRUE(MemoryConfig().validate().ok());
}

}  // namespace
}  // namespace core
}  // namespace splam_mm
