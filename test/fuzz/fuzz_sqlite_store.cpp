// libFuzzer target: the database open path. The bytes are a database file (seeds: a small splam_mm
// database written by fuzz_sqlite_seed); SqliteStore::probe, then SqliteStore::open read-only and
// every read (summary, graph, nodes with data, links, words, parameters, statistics, WM ids,
// integrity check); then open read-write on a fresh copy (schema check or migration), the same
// reads and one commit. An error Status is a pass; a crash, a sanitizer report, a hang or an
// allocation beyond -rss_limit_mb is a finding. Built and run by scripts/fuzz.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "splam_mm/core/memory/sqlite_store.h"

namespace {

using namespace splam_mm::core;

void removeDb(const std::string& path) {
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::remove((path + suffix).c_str());
}

void readEverything(SqliteStore* store) {
  StoreSummary summary;
  (void)store->summary(&summary);
  GraphSnapshot graph;
  if (store->loadGraph(&graph).ok()) {
    std::vector<NodeId> ids;
    for (const auto& kv : graph.nodes) {
      if (ids.size() >= 64) break;
      ids.push_back(kv.first);
    }
    std::vector<Node> nodes;
    (void)store->loadNodes(ids, true, &nodes);
    std::vector<WordId> words;
    for (const Node& n : nodes) {
      for (const VisualWord& w : n.words) {
        if (words.size() < 64) words.push_back(w.word_id);
      }
    }
    std::vector<std::pair<WordId, std::vector<uint8_t>>> descriptors;
    (void)store->loadWords(words, &descriptors);
    if (!ids.empty()) {
      std::vector<Link> links;
      (void)store->loadLinks(ids.front(), &links);
    }
  }
  std::map<std::string, std::string> parameters;
  (void)store->loadParameters(&parameters);
  std::vector<IterationStatistics> statistics;
  (void)store->loadStatistics(&statistics);
  std::vector<NodeId> wm;
  (void)store->loadWorkingMemoryIds(&wm);
  GlobalCheckRecord check;
  bool found = false;
  (void)store->loadGlobalCheck(&check, &found);
  (void)store->checkIntegrity();
}

void commitOne(SqliteStore* store) {
  StoreSummary summary;
  if (!store->summary(&summary).ok()) return;
  // The harness's own arithmetic must not overflow on a hostile file's figures.
  constexpr int64_t kMax = std::numeric_limits<int64_t>::max() - 1;
  if (summary.last_node_id >= kMax || summary.last_iteration >= kMax) return;
  Node n;
  n.id = summary.last_node_id + 1;
  if (n.id < 1) n.id = 1;
  n.map_id = summary.last_map_id;
  n.pose = Pose2D(1.0, 2.0, 0.5);
  n.data.scan.points = {Eigen::Vector2f(1.f, 0.f)};
  WriteBatch batch;
  batch.new_nodes.push_back(&n);
  batch.wm_entered.push_back(n.id);
  IterationStatistics it;
  it.iteration = summary.last_iteration + 1;
  it.node_id = n.id;
  it.values["fuzz"] = 1.0;
  batch.statistics.push_back(it);
  if (summary.nodes > 0 && summary.last_node_id != kNoNode) {
    batch.added_links.emplace_back(summary.last_node_id, n.id, LinkType::kNeighbor,
                                   Pose2D(1.0, 0.0, 0.0), Eigen::Matrix3d::Identity());
  }
  (void)store->commit(batch);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const splam_mm_fuzz::TempInput input("sqlite", ".db");
  const std::string& path = input.path();
  removeDb(path);
  if (!input.write(data, size)) return 0;
  int version = 0;
  (void)SqliteStore::probe(path, &version);
  SqliteStoreOptions ro;
  ro.read_only = true;
  ro.create_if_missing = false;
  ro.background_checkpoint = false;
  Status st;
  if (auto store = SqliteStore::open(path, ro, &st)) readEverything(store.get());
  if (!st.ok() && st.message().empty()) std::abort();  // every error names its cause

  removeDb(path);  // a fresh copy for the read-write open
  if (!input.write(data, size)) return 0;
  SqliteStoreOptions rw;
  rw.create_if_missing = false;
  rw.background_checkpoint = false;
  rw.max_size_bytes = 64 << 20;  // a hostile file cannot make the store grow without bound
  if (auto store = SqliteStore::open(path, rw, &st)) {
    readEverything(store.get());
    commitOne(store.get());
    readEverything(store.get());
  }
  if (!st.ok() && st.message().empty()) std::abort();
  removeDb(path);
  return 0;
}
