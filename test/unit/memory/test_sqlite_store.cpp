#include <algorithm>

#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>

#include "splam_mm/core/memory/memory.h"
#include "splam_mm/core/memory/sqlite_store.h"
#include "test_helpers.h"

namespace splam_mm {
namespace core {
namespace {

using test::makeNode;
using test::TempDb;

std::unique_ptr<SqliteStore> openOk(const std::string& path, SqliteStoreOptions options = {}) {
  Status s;
  auto store = SqliteStore::open(path, options, &s);
  EXPECT_TRUE(s.ok()) << s.toString();
  return store;
}

void execSql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err), SQLITE_OK) << (err ? err : "");
  sqlite3_free(err);
  sqlite3_close(db);
}

TEST(SqliteStore, RoundTripsNodesWithDataWordsAndLinks) {
  TempDb tmp("roundtrip");
  auto store = openOk(tmp.path());
  ASSERT_TRUE(store);
  EXPECT_EQ(store->schemaVersion(), 5);
  Node a = makeNode(1.0, 2.0, 0.5, {3, 4, 5});
  a.id = 1;
  a.map_id = 1;
  a.weight = 7;
  a.label = "kitchen";
  Node b = makeNode(2.0, 2.0, 0.0);
  b.id = 2;
  b.map_id = 1;
  Eigen::Matrix3d info;
  info << 100, 1, 2, 1, 200, 3, 2, 3, 50;
  WriteBatch batch;
  batch.new_nodes = {&a, &b};
  batch.added_links = {Link(1, 2, LinkType::kNeighbor, Pose2D(1.0, 0.0, -0.5), info)};
  batch.new_maps = {{1, 0.0}};
  ASSERT_TRUE(store->commit(batch).ok());

  std::vector<Node> loaded;
  ASSERT_TRUE(store->loadNodes({2, 1, 99}, true, &loaded).ok());
  ASSERT_EQ(loaded.size(), 2u);  // id 99 does not exist and is skipped
  const Node& la = loaded[1];
  EXPECT_EQ(la.id, 1);
  EXPECT_EQ(la.weight, 7);
  EXPECT_EQ(la.label, "kitchen");
  EXPECT_NEAR(la.pose.theta, 0.5, 1e-12);
  ASSERT_EQ(la.words.size(), 3u);
  EXPECT_EQ(la.words[2].word_id, 5);
  EXPECT_EQ(la.words[2].descriptor, (std::vector<uint8_t>{5, 7, 9}));
  EXPECT_FLOAT_EQ(la.words[1].point.z(), 4.f);
  EXPECT_EQ(la.data.rgb_jpeg, a.data.rgb_jpeg);
  EXPECT_EQ(la.data.depth_png, a.data.depth_png);
  ASSERT_EQ(la.data.scan.points.size(), 2u);
  EXPECT_FLOAT_EQ(la.data.scan.points[1].y(), 2.5f);
  EXPECT_NEAR(la.data.scan.laser_pose.x, 0.145, 1e-12);
  EXPECT_DOUBLE_EQ(la.data.camera.cx, 319.5);
  ASSERT_EQ(la.links.count(2), 1u);
  EXPECT_TRUE(la.links.at(2).information.isApprox(info));
  // Seen from node 2 the link is inverted: node 1 is 1 m behind, rotated back by +0.5 rad.
  const Link& from_b = loaded[0].links.at(1);
  EXPECT_EQ(from_b.from, 2);
  const Pose2D expected = Pose2D(1.0, 0.0, -0.5).inverse();
  EXPECT_NEAR(from_b.transform.x, expected.x, 1e-12);
  EXPECT_NEAR(from_b.transform.theta, 0.5, 1e-12);

  std::vector<Node> no_data;
  ASSERT_TRUE(store->loadNodes({1}, false, &no_data).ok());
  EXPECT_FALSE(no_data[0].has_data);
  EXPECT_TRUE(no_data[0].data.rgb_jpeg.empty());
  EXPECT_EQ(no_data[0].words.size(), 3u);

  GraphSnapshot g;
  ASSERT_TRUE(store->loadGraph(&g).ok());
  EXPECT_EQ(g.nodes.size(), 2u);
  ASSERT_EQ(g.links.size(), 1u);
  EXPECT_EQ(g.nodes.at(1).label, "kitchen");
  StoreSummary sum;
  ASSERT_TRUE(store->summary(&sum).ok());
  EXPECT_EQ(sum.nodes, 2);
  EXPECT_EQ(sum.last_node_id, 2);
  EXPECT_EQ(sum.last_map_id, 1);
  EXPECT_TRUE(store->checkIntegrity().ok());
}

TEST(SqliteStore, UpdatesRemovalsStatisticsAndParameters) {
  TempDb tmp("updates");
  auto store = openOk(tmp.path());
  Node a = makeNode(0, 0, 0), b = makeNode(1, 0, 0), c = makeNode(2, 0, 0);
  a.id = 1; b.id = 2; c.id = 3;
  WriteBatch w1;
  w1.new_nodes = {&a, &b, &c};
  w1.added_links = {Link(1, 2, LinkType::kNeighbor, Pose2D(1, 0, 0)),
                    Link(2, 3, LinkType::kNeighbor, Pose2D(1, 0, 0)),
                    Link(3, 1, LinkType::kLoopClosure, Pose2D(-2, 0, 0))};
  w1.wm_entered = {1, 2, 3};
  ASSERT_TRUE(store->commit(w1).ok());
  b.weight = 4;
  WriteBatch w2;
  w2.updated_nodes = {&b};
  w2.removed_links = {{1, 3}};  // stored as 3 -> 1: removal works with either orientation
  w2.removed_nodes = {3};
  w2.wm_left = {1};
  IterationStatistics st;
  st.iteration = 5;
  st.node_id = 2;
  st.values = {{"time_ms", 12.5}, {"wm_size", 2}};
  w2.statistics = {st};
  ASSERT_TRUE(store->commit(w2).ok());
  ASSERT_TRUE(store->saveParameters({{"memory/stm_size", "20"}}).ok());

  GraphSnapshot g;
  ASSERT_TRUE(store->loadGraph(&g).ok());
  EXPECT_EQ(g.nodes.size(), 2u);
  EXPECT_EQ(g.nodes.at(2).weight, 4);
  ASSERT_EQ(g.links.size(), 1u);  // 2-3 went with node 3, 3-1 was removed
  EXPECT_EQ(g.links[0].from, 1);
  std::vector<NodeId> wm;
  ASSERT_TRUE(store->loadWorkingMemoryIds(&wm).ok());
  EXPECT_EQ(wm, std::vector<NodeId>{2});
  std::vector<IterationStatistics> stats;
  ASSERT_TRUE(store->loadStatistics(&stats).ok());
  ASSERT_EQ(stats.size(), 1u);
  EXPECT_DOUBLE_EQ(stats[0].values.at("time_ms"), 12.5);
  std::map<std::string, std::string> params;
  ASSERT_TRUE(store->loadParameters(&params).ok());
  EXPECT_EQ(params.at("memory/stm_size"), "20");
}

TEST(SqliteStore, RejectsAFileThatIsNotADatabase) {
  TempDb tmp("notadb");
  { std::ofstream(tmp.path()) << std::string(8192, 'x'); }
  Status s;
  auto store = SqliteStore::open(tmp.path(), {}, &s);
  EXPECT_FALSE(store);
  EXPECT_EQ(s.code(), StatusCode::kCorrupt);
  EXPECT_NE(s.message().find("not a database"), std::string::npos) << s.message();
  std::ifstream in(tmp.path());
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(content, std::string(8192, 'x'));  // left untouched
}

TEST(SqliteStore, RejectsAnotherApplicationsDatabase) {
  TempDb tmp("otherapp");
  execSql(tmp.path(), "CREATE TABLE t (a INTEGER); INSERT INTO t VALUES (1);");
  Status s;
  EXPECT_FALSE(SqliteStore::open(tmp.path(), {}, &s));
  EXPECT_EQ(s.code(), StatusCode::kCorrupt);
}

TEST(SqliteStore, RefusesANewerSchemaWithoutModifyingIt) {
  TempDb tmp("newer");
  { auto store = openOk(tmp.path()); }
  execSql(tmp.path(), "PRAGMA user_version = 99;");
  Status s;
  EXPECT_FALSE(SqliteStore::open(tmp.path(), {}, &s));
  EXPECT_EQ(s.code(), StatusCode::kVersion);
  EXPECT_NE(s.message().find("99"), std::string::npos);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(tmp.path().c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(st, 0), 99);
  sqlite3_finalize(st);
  sqlite3_close(db);
}

TEST(SqliteStore, PathThatCannotBeCreatedIsAnIoError) {
  Status s;
  EXPECT_FALSE(SqliteStore::open("/nonexistent_dir_splam/x/y.db", {}, &s));
  EXPECT_EQ(s.code(), StatusCode::kIoError);
}

// The version-1 layout exactly as it was first released, frozen here independently of the code.
const char* kFrozenV1 = R"sql(
CREATE TABLE maps (id INTEGER PRIMARY KEY, created REAL NOT NULL);
CREATE TABLE nodes (id INTEGER PRIMARY KEY, map_id INTEGER NOT NULL, weight INTEGER NOT NULL,
  stamp REAL NOT NULL, x REAL NOT NULL, y REAL NOT NULL, theta REAL NOT NULL);
CREATE TABLE links (from_id INTEGER NOT NULL, to_id INTEGER NOT NULL, type INTEGER NOT NULL,
  x REAL NOT NULL, y REAL NOT NULL, theta REAL NOT NULL, information BLOB NOT NULL,
  PRIMARY KEY (from_id, to_id)) WITHOUT ROWID;
CREATE TABLE sensor_data (node_id INTEGER PRIMARY KEY, rgb BLOB, depth BLOB, scan BLOB, camera BLOB);
CREATE TABLE words (id INTEGER PRIMARY KEY, descriptor BLOB NOT NULL);
CREATE TABLE node_words (node_id INTEGER PRIMARY KEY, count INTEGER NOT NULL, data BLOB NOT NULL);
INSERT INTO maps VALUES (1, 0.0);
INSERT INTO nodes VALUES (1, 1, 3, 10.0, 0.0, 0.0, 0.0);
INSERT INTO nodes VALUES (2, 1, 0, 11.0, 1.0, 0.0, 0.0);
-- information blob: format byte 1 then 6 little-endian doubles (identity's upper triangle)
INSERT INTO links VALUES (1, 2, 0, 1.0, 0.0, 0.0,
  X'01000000000000F03F00000000000000000000000000000000000000000000F03F0000000000000000000000000000F03F');
PRAGMA application_id = 1397771341;
PRAGMA user_version = 1;
)sql";

TEST(SqliteStoreMigration, Version1To5KeepsTheGraphAndAddsLabelsStatisticsMapPosesTheirIndexAndTheGlobalCheck) {
  TempDb tmp("migrate");
  execSql(tmp.path(), kFrozenV1);
  auto store = openOk(tmp.path());
  ASSERT_TRUE(store);
  EXPECT_EQ(store->schemaVersion(), 5);
  GraphSnapshot g;
  ASSERT_TRUE(store->loadGraph(&g).ok());
  ASSERT_EQ(g.nodes.size(), 2u);
  EXPECT_EQ(g.nodes.at(1).weight, 3);
  EXPECT_TRUE(g.nodes.at(1).label.empty());
  ASSERT_EQ(g.links.size(), 1u);
  EXPECT_TRUE(g.links[0].information.isApprox(Eigen::Matrix3d::Identity()));
  // Version-2 features work on the migrated file.
  Node n = makeNode(2, 0, 0);
  n.id = 3;
  n.label = "door";
  WriteBatch b;
  b.new_nodes = {&n};
  IterationStatistics st;
  st.iteration = 1;
  b.statistics = {st};
  ASSERT_TRUE(store->commit(b).ok());
  std::vector<Node> loaded;
  ASSERT_TRUE(store->loadNodes({3}, true, &loaded).ok());
  EXPECT_EQ(loaded.at(0).label, "door");
  // Version 3: migrated nodes have no map pose until one is stored.
  GraphSnapshot before;
  ASSERT_TRUE(store->loadGraph(&before).ok());
  EXPECT_FALSE(before.nodes.at(1).has_map_pose);
  WriteBatch poses;
  poses.map_poses = {{2, Pose2D(4.0, 5.0, -1.0)}};
  ASSERT_TRUE(store->commit(poses).ok());
  GraphSnapshot after;
  ASSERT_TRUE(store->loadGraph(&after).ok());
  ASSERT_TRUE(after.nodes.at(2).has_map_pose);
  EXPECT_EQ(after.nodes.at(2).map_pose.y, 5.0);
  EXPECT_EQ(after.nodes.at(2).pose.x, 1.0);  // the odometry pose is untouched
  // Version 4: nodes near a map pose (node 2 at (4, 5) of map 1).
  std::vector<NodeId> near;
  ASSERT_TRUE(store->loadNodesNear(1, 4.5, 5.0, 1.0, 10, &near).ok());
  EXPECT_EQ(near, std::vector<NodeId>{2});
  // Version 5: no global check until one is stored.
  GlobalCheckRecord record;
  bool found = true;
  ASSERT_TRUE(store->loadGlobalCheck(&record, &found).ok());
  EXPECT_FALSE(found);
  EXPECT_TRUE(store->checkIntegrity().ok());
  store.reset();
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(tmp.path().c_str(), &db), SQLITE_OK);
  sqlite3_stmt* q = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT count(*) FROM sqlite_master WHERE type = 'index' AND name = 'nodes_map_x'",
                               -1, &q, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(q, 0), 1);
  sqlite3_finalize(q);
  sqlite3_close(db);
}

TEST(SqliteStore, NodesNearAPoseAreThoseOfTheMapWithinTheRadiusNearestFirst) {
  // Map 1: node 1 at (0, 0), 2 at (1, 0), 3 at (3, 0), 4 at (0, 2.5), 6 with no map pose at (0.1, 0)
  // odometry; map 2: node 5 at (0.5, 0). From (0.2, 0): 1 at 0.2 m, 2 at 0.8, 4 at sqrt(0.04 + 6.25)
  // = 2.508, 3 at 2.8; node 5 is 0.3 m away but of map 2.
  TempDb tmp("near");
  auto store = openOk(tmp.path());
  ASSERT_TRUE(store);
  std::vector<Node> nodes;
  for (int i = 1; i <= 6; ++i) {
    nodes.push_back(makeNode(0.1, 0.0, 0.0));
    nodes.back().id = i;
    nodes.back().map_id = i == 5 ? 2 : 1;
  }
  WriteBatch b;
  for (Node& n : nodes) b.new_nodes.push_back(&n);
  b.new_maps = {{1, 0.0}, {2, 1.0}};
  b.map_poses = {{1, Pose2D(0, 0, 0)}, {2, Pose2D(1, 0, 0)}, {3, Pose2D(3, 0, 0)}, {4, Pose2D(0, 2.5, 0)},
                 {5, Pose2D(0.5, 0, 0)}};
  ASSERT_TRUE(store->commit(b).ok());
  std::vector<NodeId> near;
  ASSERT_TRUE(store->loadNodesNear(1, 0.2, 0.0, 2.0, 10, &near).ok());
  EXPECT_EQ(near, (std::vector<NodeId>{1, 2}));
  ASSERT_TRUE(store->loadNodesNear(1, 0.2, 0.0, 3.0, 10, &near).ok());
  EXPECT_EQ(near, (std::vector<NodeId>{1, 2, 4, 3}));
  ASSERT_TRUE(store->loadNodesNear(1, 0.2, 0.0, 3.0, 2, &near).ok());
  EXPECT_EQ(near, (std::vector<NodeId>{1, 2}));
  ASSERT_TRUE(store->loadNodesNear(2, 0.2, 0.0, 3.0, 10, &near).ok());
  EXPECT_EQ(near, std::vector<NodeId>{5});
  ASSERT_TRUE(store->loadNodesNear(1, 0.2, 0.0, 0.1, 10, &near).ok());
  EXPECT_TRUE(near.empty());
  // Bad queries give nothing, not an error.
  ASSERT_TRUE(store->loadNodesNear(1, std::nan(""), 0.0, 3.0, 10, &near).ok());
  EXPECT_TRUE(near.empty());
  ASSERT_TRUE(store->loadNodesNear(1, 0.0, 0.0, -1.0, 10, &near).ok());
  EXPECT_TRUE(near.empty());
  ASSERT_TRUE(store->loadNodesNear(1, 0.0, 0.0, 3.0, 0, &near).ok());
  EXPECT_TRUE(near.empty());
}

TEST(SqliteStore, MapPosesOfTransferredNodesAreStoredAndReadBack) {
  TempDb tmp("mappose");
  std::shared_ptr<SqliteStore> store = openOk(tmp.path());
  ASSERT_TRUE(store);
  MemoryConfig cfg;
  cfg.stm_size = 1;  // nodes 1..3 reach WM and can be transferred
  Memory memory(cfg, store);
  ASSERT_TRUE(memory.init(0.0).ok());
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(memory.addNode(makeNode(i, 0, 0)).added);
  memory.setMapPoses({{1, Pose2D(10, 1, 0.1)}, {2, Pose2D(11, 1, 0.2)}, {77, Pose2D(1, 1, 1)}});
  ASSERT_TRUE(memory.endIteration(0.0).store_status.ok());
  GraphSnapshot g;
  ASSERT_TRUE(store->loadGraph(&g).ok());
  EXPECT_FALSE(g.nodes.at(1).has_map_pose);  // written only when a node leaves WM (or by save)
  ASSERT_TRUE(memory.saveMapPoses().ok());
  g = GraphSnapshot();
  ASSERT_TRUE(store->loadGraph(&g).ok());
  ASSERT_TRUE(g.nodes.at(2).has_map_pose);
  EXPECT_EQ(g.nodes.at(2).map_pose.x, 11.0);
  EXPECT_NEAR(g.nodes.at(2).map_pose.theta, 0.2, 1e-12);
  EXPECT_FALSE(g.nodes.at(3).has_map_pose);
  std::vector<Node> loaded;
  ASSERT_TRUE(store->loadNodes({1}, false, &loaded).ok());
  ASSERT_TRUE(loaded.at(0).has_map_pose);
  EXPECT_EQ(loaded.at(0).map_pose.x, 10.0);
  // A transfer writes the pose with the node's departure from WM (an iteration far over T):
  // node 1 (oldest, same weight) goes first and its newer pose replaces the saved one.
  memory.setMapPoses({{1, Pose2D(20, 3, 0.4)}});
  const IterationResult r = memory.endIteration(100.0);
  ASSERT_TRUE(r.store_status.ok());
  ASSERT_NE(std::find(r.transferred.begin(), r.transferred.end(), 1), r.transferred.end());
  EXPECT_FALSE(memory.inRam(1));
  g = GraphSnapshot();
  ASSERT_TRUE(store->loadGraph(&g).ok());
  EXPECT_EQ(g.nodes.at(1).map_pose.x, 20.0);
  EXPECT_NEAR(g.nodes.at(1).map_pose.theta, 0.4, 1e-12);
  // A global-map result for LTM nodes (node 1) is stored; RAM nodes (4, the STM's) and unknown ids are not.
  ASSERT_TRUE(memory.inRam(4));
  size_t stored = 0;
  ASSERT_TRUE(memory.storeLtmMapPoses({{1, Pose2D(30, 4, 0.5)}, {4, Pose2D(-5, -5, -1)}, {77, Pose2D()}}, &stored).ok());
  EXPECT_EQ(stored, 1u);
  g = GraphSnapshot();
  ASSERT_TRUE(store->loadGraph(&g).ok());
  EXPECT_EQ(g.nodes.at(1).map_pose.x, 30.0);
  EXPECT_NEAR(g.nodes.at(1).map_pose.theta, 0.5, 1e-12);
  EXPECT_FALSE(g.nodes.at(4).has_map_pose);
}

TEST(SqliteStore, ReadOnlyDatabaseRefusesWritesAndMemoryKeepsNodes) {
  TempDb tmp("readonly");
  {
    auto store = openOk(tmp.path());
    Node a = makeNode(0, 0, 0);
    a.id = 1;
    WriteBatch b;
    b.new_nodes = {&a};
    b.wm_entered = {1};
    ASSERT_TRUE(store->commit(b).ok());
  }
  SqliteStoreOptions ro;
  ro.read_only = true;
  std::shared_ptr<SqliteStore> store = openOk(tmp.path(), ro);
  ASSERT_TRUE(store);
  MemoryConfig cfg;
  cfg.time_limit = 0.001;
  Memory memory(cfg, store);
  ASSERT_TRUE(memory.init(0.0).ok());
  ASSERT_TRUE(memory.inWm(1));  // the WM of the last run is restored
  for (int i = 1; i <= 30; ++i) {
    ASSERT_TRUE(memory.addNode(makeNode(i, 0, 0)).added);
    const IterationResult r = memory.endIteration(1.0);  // over T: would transfer if it could
    EXPECT_EQ(r.store_status.code(), StatusCode::kIoError);
    EXPECT_NE(r.store_status.message().find("read-only"), std::string::npos)
        << r.store_status.message();
    EXPECT_TRUE(r.transferred.empty());
  }
  EXPECT_EQ(memory.nodes().size(), 31u);  // the restored node plus all 30: nothing lost
  EXPECT_GT(memory.pendingChanges(), 0u);
}

int64_t fileBytes(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 ? static_cast<int64_t>(st.st_size) : 0;
}

/** Adds node `i` with a blob of `bytes` and ends the iteration (one commit). */
Status commitBlobNode(Memory* memory, int i, size_t bytes) {
  Node n = makeNode(i, 0, 0);
  n.data.rgb_jpeg.assign(bytes, static_cast<uint8_t>(i));
  if (!memory->addNode(n).added) return Status(StatusCode::kInvalidArgument, "node not added");
  return memory->endIteration(0.0).store_status;
}

TEST(SqliteStore, BackgroundCheckpointsCopyTheWalIntoTheDatabase) {
  TempDb tmp("ckpt");
  std::shared_ptr<SqliteStore> store = openOk(tmp.path());
  MemoryConfig cfg;
  Memory memory(cfg, store);
  ASSERT_TRUE(memory.init(0.0).ok());
  const size_t blob = 40000;
  for (int i = 1; i <= 40; ++i) ASSERT_TRUE(commitBlobNode(&memory, i, blob).ok());
  // 40 commits at the default 16 per checkpoint: two requests (a request arriving while the
  // checkpointer still works on the previous one may be served by the same pass). Wait for one,
  // generously: a loaded CI machine may not schedule the checkpointer thread for seconds.
  for (int k = 0; k < 2400 && store->walStatus().background_checkpoints < 1; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  const WalStatus w = store->walStatus();
  ASSERT_GE(w.background_checkpoints, 1);
  EXPECT_GT(w.last_checkpointed_frames, 0) << "the checkpoint copied nothing back";
  // At least the first 16 nodes' blobs (16 x 40 kB) are now in the main file, not only in the WAL.
  EXPECT_GT(fileBytes(tmp.path()), static_cast<int64_t>(16 * blob));
  EXPECT_EQ(w.forced_checkpoints, 0);
}

TEST(SqliteStore, WalStaysWithinItsBoundAfterEveryCommit) {
  TempDb tmp("walbound");
  SqliteStoreOptions options;
  options.max_wal_bytes = 1 << 20;
  std::shared_ptr<SqliteStore> store = openOk(tmp.path(), options);
  MemoryConfig cfg;
  Memory memory(cfg, store);
  ASSERT_TRUE(memory.init(0.0).ok());
  const size_t blob = 40000;
  const int count = 200;  // 8 MB of blobs in all
  int64_t largest = 0;
  for (int i = 1; i <= count; ++i) {
    ASSERT_TRUE(commitBlobNode(&memory, i, blob).ok());
    largest = std::max(largest, fileBytes(tmp.path() + "-wal"));
  }
  // One transaction (a node of 40 kB plus its pages) may pass the bound before it is cut back.
  EXPECT_LE(largest, options.max_wal_bytes + 4 * static_cast<int64_t>(blob));
  StoreSummary sum;
  ASSERT_TRUE(store->summary(&sum).ok());
  EXPECT_EQ(sum.nodes, count);  // every iteration's node was committed
  std::vector<Node> loaded;
  ASSERT_TRUE(store->loadNodes({1, 100, static_cast<NodeId>(count)}, true, &loaded).ok());
  ASSERT_EQ(loaded.size(), 3u);
  for (const Node& n : loaded) {
    EXPECT_EQ(n.data.rgb_jpeg, std::vector<uint8_t>(blob, static_cast<uint8_t>(n.id)));
  }
  EXPECT_TRUE(store->checkIntegrity().ok());
}

TEST(SqliteStore, WalBoundHoldsWithoutTheBackgroundCheckpointer) {
  TempDb tmp("walbound_fg");
  SqliteStoreOptions options;
  options.background_checkpoint = false;
  options.max_wal_bytes = 1 << 20;
  std::shared_ptr<SqliteStore> store = openOk(tmp.path(), options);
  MemoryConfig cfg;
  Memory memory(cfg, store);
  ASSERT_TRUE(memory.init(0.0).ok());
  int64_t largest = 0;
  for (int i = 1; i <= 150; ++i) {
    ASSERT_TRUE(commitBlobNode(&memory, i, 40000).ok());
    largest = std::max(largest, fileBytes(tmp.path() + "-wal"));
  }
  EXPECT_LE(largest, options.max_wal_bytes + 4 * 40000);
  EXPECT_TRUE(store->checkIntegrity().ok());
}

TEST(SqliteStore, FullDiskFailsTheCommitCleanlyAndKeepsEarlierData) {
  TempDb tmp("full");
  SqliteStoreOptions options;
  options.max_size_bytes = 256 * 1024;
  std::shared_ptr<SqliteStore> store = openOk(tmp.path(), options);
  MemoryConfig cfg;
  Memory memory(cfg, store);
  ASSERT_TRUE(memory.init(0.0).ok());
  int committed = 0;
  Status failure;
  for (int i = 1; i <= 40 && failure.ok(); ++i) {
    Node n = makeNode(i, 0, 0);
    n.data.rgb_jpeg.assign(30000, static_cast<uint8_t>(i));
    ASSERT_TRUE(memory.addNode(n).added);
    const IterationResult r = memory.endIteration(0.0);
    if (r.store_status.ok()) ++committed; else failure = r.store_status;
  }
  ASSERT_FALSE(failure.ok()) << "the size cap was never reached";
  EXPECT_EQ(failure.code(), StatusCode::kIoError);
  EXPECT_NE(failure.message().find("disk full"), std::string::npos) << failure.message();
  EXPECT_EQ(memory.nodes().size(), static_cast<size_t>(committed + 1));  // the failed one stays
  StoreSummary sum;
  ASSERT_TRUE(store->summary(&sum).ok());
  EXPECT_EQ(sum.nodes, committed);  // the failed commit wrote nothing, earlier ones are all there
  std::vector<Node> loaded;
  ASSERT_TRUE(store->loadNodes({static_cast<NodeId>(committed)}, true, &loaded).ok());
  ASSERT_EQ(loaded.size(), 1u);
  EXPECT_EQ(loaded[0].data.rgb_jpeg, std::vector<uint8_t>(30000, static_cast<uint8_t>(committed)));
  EXPECT_TRUE(store->checkIntegrity().ok());
}

TEST(SqliteStore, SurvivesSigkillWithEveryCompletedIteration) {
  TempDb tmp("sigkill");
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(fds[0]);
    Status s;
    std::shared_ptr<SqliteStore> store(SqliteStore::open(tmp.path(), {}, &s).release());
    if (!store) _exit(2);
    MemoryConfig cfg;
    cfg.time_limit = 0.0;
    Memory memory(cfg, store);
    if (!memory.init(0.0).ok()) _exit(3);
    for (int32_t i = 1;; ++i) {
      Node n = makeNode(i, 0, 0, {i, i + 1});
      n.data.rgb_jpeg.assign(200000, static_cast<uint8_t>(i));
      memory.addNode(n);
      if (!memory.endIteration(0.0).store_status.ok()) _exit(4);
      if (write(fds[1], &i, sizeof(i)) != sizeof(i)) _exit(5);
    }
  }
  close(fds[1]);
  int32_t completed = 0, value = 0;
  while (completed < 40 && read(fds[0], &value, sizeof(value)) == sizeof(value)) completed = value;
  kill(child, SIGKILL);
  int wstatus = 0;
  waitpid(child, &wstatus, 0);
  while (read(fds[0], &value, sizeof(value)) == sizeof(value)) completed = value;  // reported before death
  close(fds[0]);
  ASSERT_TRUE(WIFSIGNALED(wstatus)) << "child ended on its own with " << WEXITSTATUS(wstatus);
  ASSERT_GE(completed, 40);

  auto store = openOk(tmp.path());
  ASSERT_TRUE(store);
  EXPECT_TRUE(store->checkIntegrity().ok());
  StoreSummary sum;
  ASSERT_TRUE(store->summary(&sum).ok());
  EXPECT_GE(sum.nodes, completed);
  std::vector<NodeId> ids;
  for (NodeId id = 1; id <= completed; ++id) ids.push_back(id);
  std::vector<Node> loaded;
  ASSERT_TRUE(store->loadNodes(ids, true, &loaded).ok());
  ASSERT_EQ(loaded.size(), static_cast<size_t>(completed));
  for (const Node& n : loaded) {
    EXPECT_EQ(n.data.rgb_jpeg.size(), 200000u);
    EXPECT_EQ(n.data.rgb_jpeg[0], static_cast<uint8_t>(n.id));
    EXPECT_EQ(n.words.size(), 2u);
  }
  GraphSnapshot g;
  ASSERT_TRUE(store->loadGraph(&g).ok());
  EXPECT_GE(g.links.size(), static_cast<size_t>(completed - 1));
}

}  // namespace
}  // namespace core
}  // namespace splam_mm
