// Seed writer of the fuzz_sqlite_store target (not a fuzzer): a small but complete splam_mm
// database (nodes with words and sensor data, links, a vocabulary, statistics, parameters, WM ids
// and map poses) written through SqliteStore, then rewritten with 512-byte pages and a rollback
// journal so that the file stays a few KB. Run by scripts/fuzz.
// usage: fuzz_sqlite_seed OUT.db
#include <sqlite3.h>

#include <cstdio>
#include <string>

#include "memory/test_helpers.h"  // test/unit: makeNode
#include "splam_mm/core/memory/sqlite_store.h"

int main(int argc, char** argv) {
  using namespace splam_mm::core;
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_sqlite_seed OUT.db\n");
    return 2;
  }
  const std::string path = argv[1];
  for (const char* suffix : {"", "-wal", "-shm"}) std::remove((path + suffix).c_str());
  Status st;
  {
    SqliteStoreOptions options;
    options.background_checkpoint = false;
    auto store = SqliteStore::open(path, options, &st);
    if (!store) {
      std::fprintf(stderr, "fuzz_sqlite_seed: %s\n", st.message().c_str());
      return 1;
    }
    std::vector<Node> nodes;
    for (int i = 0; i < 4; ++i) {
      nodes.push_back(test::makeNode(i, 0.5 * i, 0.1 * i, {WordId(2 * i + 1), WordId(2 * i + 2)}));
      nodes.back().id = i + 1;
      nodes.back().map_id = 1;
    }
    WriteBatch batch;
    for (const Node& n : nodes) {
      batch.new_nodes.push_back(&n);
      batch.wm_entered.push_back(n.id);
      batch.new_words.push_back({n.words[0].word_id, n.words[0].descriptor});
    }
    for (int i = 1; i < 4; ++i) {
      batch.added_links.emplace_back(i, i + 1, LinkType::kNeighbor, Pose2D(1.0, 0.5, 0.1),
                                     Eigen::Matrix3d::Identity() * 100.0);
    }
    batch.added_links.emplace_back(1, 4, LinkType::kLoopClosure, Pose2D(3.0, 1.5, 0.3),
                                   Eigen::Matrix3d::Identity() * 10.0);
    batch.new_maps.push_back({1, 0.0});
    IterationStatistics it;
    it.iteration = 1;
    it.node_id = 4;
    it.stamp = 3.0;
    it.values["time_total"] = 0.05;
    batch.statistics.push_back(it);
    batch.wm_left.push_back(1);
    batch.map_poses.push_back({1, Pose2D(0.0, 0.0, 0.0)});
    st = store->commit(batch);
    if (st.ok())
      st = store->saveParameters({{"memory/stm_size", "10"}, {"memory/time_limit", "0.2"}});
    if (!st.ok()) {
      std::fprintf(stderr, "fuzz_sqlite_seed: %s\n", st.message().c_str());
      return 1;
    }
  }
  sqlite3* db = nullptr;
  const char* shrink = "PRAGMA journal_mode=DELETE; PRAGMA page_size=512; VACUUM;";
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK ||
      sqlite3_exec(db, shrink, nullptr, nullptr, nullptr) != SQLITE_OK) {
    std::fprintf(stderr, "fuzz_sqlite_seed: %s\n", sqlite3_errmsg(db));
    sqlite3_close(db);
    return 1;
  }
  sqlite3_close(db);
  return 0;
}
