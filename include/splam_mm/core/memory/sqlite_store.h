// SqliteStore: LTM in one SQLite file (WAL journal; one transaction per commit).
// Schema and migrations: src/core/memory/sqlite_schema.cpp (PRAGMA user_version).
#pragma once

#include <memory>
#include <string>

#include "splam_mm/core/memory/long_term_store.h"

struct sqlite3;

namespace splam_mm {
namespace core {

struct SqliteStoreOptions {
  /** Open an existing database for inspection only. Nothing is created or changed: a database
   *  with no -wal, -shm or -journal file beside it (closed cleanly, no connection attached) is
   *  opened immutable (SQLite URI immutable=1: no lock, no -shm; readable in a read-only folder,
   *  from a read-only file or mount), else read-only through its existing WAL files. A writer that
   *  attaches to an immutable-opened database while it is read may make the reader see an
   *  inconsistent state (an error or stale figures in the reader; the file is never changed). */
  bool read_only = false;
  bool create_if_missing = true;
  int64_t max_size_bytes = 0;      // 0: unlimited; else writes past it fail with "disk full"
  int busy_timeout_ms = 2000;
  /** Copy the WAL back into the database from a thread of the store's own, every
   *  `checkpoint_every_commits` commits, instead of inside a commit (keeps the p99 of an iteration
   *  low). False: SQLite's automatic checkpoints, inside commits. */
  bool background_checkpoint = true;
  int checkpoint_every_commits = 16;
  /** Bound of the write-ahead log (bytes). The background checkpoints keep it near
   *  `checkpoint_every_commits` commits (a PASSIVE pass, then TRUNCATE when the file is still over a
   *  quarter of the bound); should it still pass this bound after a commit (the
   *  checkpointer lagging or refused), the commit checkpoints it itself (TRUNCATE), so the WAL never
   *  exceeds the bound by more than one transaction. SQLite also truncates the reused WAL file to a
   *  quarter of it (journal_size_limit). 0: no bound. */
  int64_t max_wal_bytes = 64LL * 1024 * 1024;
};

/** State of the write-ahead log, for benchmarks and statistics. */
struct WalStatus {
  int64_t wal_bytes = 0;                 // size of the -wal file now
  int background_checkpoints = 0;        // completed by the checkpointer thread
  int64_t last_checkpointed_frames = -1; // frames the last background checkpoint copied (-1: none)
  int forced_checkpoints = 0;            // run inside a commit because the WAL passed its bound
};

class SqliteStore : public LongTermStore {
 public:
  /** Opens (and creates or migrates) a database. On failure returns null and sets `status`:
   *  kCorrupt for a file that is not a splam_mm database, kVersion for a newer schema, kIoError
   *  for a path that cannot be opened or created. The file is never modified on failure. */
  static std::unique_ptr<SqliteStore> open(const std::string& path,
                                           const SqliteStoreOptions& options, Status* status);
  /** What is at `path`, read only (nothing is created or changed): kNotFound when there is no
   *  file, Ok (and its schema version) for a splam_mm database of any version, kCorrupt for
   *  anything else (another application's database, an empty or non-database file). */
  static Status probe(const std::string& path, int* version);
  ~SqliteStore() override;
  SqliteStore(const SqliteStore&) = delete;
  SqliteStore& operator=(const SqliteStore&) = delete;

  Status commit(const WriteBatch& batch) override;
  Status loadNodes(const std::vector<NodeId>& ids, bool with_data,
                   std::vector<Node>* nodes) override;
  Status loadLinks(NodeId id, std::vector<Link>* links) override;
  Status loadGraph(GraphSnapshot* graph) override;
  Status loadWords(const std::vector<WordId>& ids,
                   std::vector<std::pair<WordId, std::vector<uint8_t>>>* words) override;
  Status summary(StoreSummary* summary) override;
  Status saveParameters(const std::map<std::string, std::string>& parameters) override;
  Status loadParameters(std::map<std::string, std::string>* parameters) override;
  Status loadStatistics(std::vector<IterationStatistics>* statistics) override;
  Status loadWorkingMemoryIds(std::vector<NodeId>* ids) override;
  Status loadNodesNear(MapId map, double x, double y, double radius, size_t max_count,
                       std::vector<NodeId>* ids) override;
  Status loadGlobalCheck(GlobalCheckRecord* record, bool* found) override;

  const std::string& path() const { return path_; }
  /** True when opened read-only with SQLite's immutable=1 (see SqliteStoreOptions::read_only). */
  bool immutable() const { return immutable_; }
  int schemaVersion() const;
  /** Runs PRAGMA integrity_check; ok when the database is sound. */
  Status checkIntegrity();
  /** Writes the WAL back into the main file (also done when the store is closed). */
  Status checkpoint();
  /** Size of the WAL file and checkpoint counters (cheap: one stat). */
  WalStatus walStatus() const;

 private:
  SqliteStore(sqlite3* db, std::string path);
  /** The read-only open of SqliteStoreOptions::read_only (an sqlite3_open_v2 result code). */
  static int openReadOnly(const std::string& path, sqlite3** db, bool* immutable);
  Status insertNode(const Node& node);
  Status writeGlobalCheck(const GlobalCheckRecord& record);
  Status loadNodeRow(NodeId id, bool with_data, Node* node, bool* found);

  sqlite3* db_ = nullptr;
  std::string path_;
  struct Statements;
  std::unique_ptr<Statements> stmts_;
  class Checkpointer;  // sqlite_checkpointer.cpp
  std::unique_ptr<Checkpointer> checkpointer_;
  int commits_since_checkpoint_ = 0;
  int checkpoint_every_ = 16;
  int64_t max_wal_bytes_ = 0;
  int forced_checkpoints_ = 0;
  bool immutable_ = false;
  void boundWal();
};

}  // namespace core
}  // namespace splam_mm
