#include "splam_mm/core/memory/sqlite_store.h"

#include <sqlite3.h>
#include <sys/stat.h>

#include <algorithm>
#include <sstream>

#include "blob_codec.h"
#include "sqlite_checkpointer.h"
#include "sqlite_schema.h"
#include "sqlite_store_internal.h"
#include "sqlite_util.h"

namespace splam_mm {
namespace core {

using sqlite::Statement;

namespace {

Status configure(sqlite3* db, const SqliteStoreOptions& options) {
  sqlite3_busy_timeout(db, options.busy_timeout_ms);
  sqlite3_extended_result_codes(db, 1);
  if (options.read_only) return sqlite::exec(db, "PRAGMA query_only = 1");
  // WAL + synchronous=NORMAL: a killed process loses at most the transaction in flight and the
  // file stays consistent; sensor blobs make fsync per commit too costly for 1 Hz on small disks.
  Status s = sqlite::exec(db, "PRAGMA journal_mode = WAL; PRAGMA synchronous = NORMAL;"
                              "PRAGMA foreign_keys = OFF; PRAGMA cache_size = -16000");
  if (!s.ok()) return s;
  if (options.max_size_bytes > 0) {
    const int64_t pages = std::max<int64_t>(1, options.max_size_bytes / 4096);
    s = sqlite::exec(db, "PRAGMA max_page_count = " + std::to_string(pages));
  }
  if (s.ok() && options.max_wal_bytes > 0) {  // a reset WAL file is cut back to this size
    s = sqlite::exec(db, "PRAGMA journal_size_limit = " + std::to_string(options.max_wal_bytes / 4));
  }
  return s;
}

bool pathExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

/** An SQLite URI for a file path ('%', '?' and '#' escaped). */
std::string fileUri(const std::string& path, const char* query) {
  std::string uri = path.empty() || path[0] != '/' ? "file:" : "file://";
  for (char c : path) {
    if (c == '%') uri += "%25";
    else if (c == '?') uri += "%3f";
    else if (c == '#') uri += "%23";
    else uri += c;
  }
  return uri + "?" + query;
}

/** PRAGMA quick_check (every page's b-tree structure, linear in the file size: about 0.5 s for
 *  300 MB): a database with damaged pages is refused before anything reads or writes into it, also
 *  when the damage is in a table the open itself does not touch (sensor data, statistics). */
Status quickCheck(sqlite3* db, const std::string& path) {
  sqlite::Statement st(db, "PRAGMA quick_check(1)");
  const int rc = st.valid() ? st.step() : st.prepareError();
  std::string result = rc == SQLITE_ROW ? st.columnText(0) : sqlite3_errstr(rc);
  if (rc == SQLITE_ROW && result == "ok") return Status::Ok();
  std::replace(result.begin(), result.end(), '\n', ' ');
  return Status(StatusCode::kCorrupt, "'" + path + "' is damaged (PRAGMA quick_check: " + result +
                                          "); left untouched");
}

}  // namespace

int SqliteStore::openReadOnly(const std::string& path, sqlite3** db, bool* immutable) {
  // Without -wal, -shm and -journal beside it the database was closed cleanly and no connection is
  // attached (a WAL connection keeps both files while it is open): read it immutable, which takes
  // no lock and creates nothing (works in a read-only folder or mount, leaves no empty -wal/-shm).
  // Otherwise read through the existing WAL files, read-only.
  *immutable = !pathExists(path + "-wal") && !pathExists(path + "-shm") && !pathExists(path + "-journal");
  const std::string uri = fileUri(path, *immutable ? "immutable=1" : "mode=ro");
  return sqlite3_open_v2(uri.c_str(), db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI | SQLITE_OPEN_NOMUTEX, nullptr);
}

namespace {

std::string encodeStatistics(const std::map<std::string, double>& values) {
  std::ostringstream out;
  out.precision(17);
  for (const auto& kv : values) out << kv.first << ' ' << kv.second << '\n';
  return out.str();
}

}  // namespace

std::unique_ptr<SqliteStore> SqliteStore::open(const std::string& path,
                                               const SqliteStoreOptions& options, Status* status) {
  int flags = SQLITE_OPEN_NOMUTEX | SQLITE_OPEN_READWRITE;
  if (options.create_if_missing) flags |= SQLITE_OPEN_CREATE;
  sqlite3* db = nullptr;
  bool immutable = false;
  int rc = options.read_only ? openReadOnly(path, &db, &immutable) : sqlite3_open_v2(path.c_str(), &db, flags, nullptr);
  auto fail = [&](const Status& s) {
    *status = s;
    sqlite3_close_v2(db);
    return std::unique_ptr<SqliteStore>();
  };
  if (rc != SQLITE_OK) {
    return fail(Status(StatusCode::kIoError, "cannot open database '" + path + "': " +
                                                 (db ? sqlite3_errmsg(db) : sqlite3_errstr(rc))));
  }
  int version = 0;
  Status s = sqlite::readVersion(db, &version);
  if (!s.ok()) {
    return fail(s.code() == StatusCode::kCorrupt
                    ? Status(StatusCode::kCorrupt, "'" + path + "' is not a database")
                    : s);
  }
  if (options.read_only && (version < sqlite::kMinReadOnlyVersion || version > sqlite::kSchemaVersion)) {
    int probed = 0;  // another application's database or one without tables: say so
    if (!(s = sqlite::probe(db, path, &probed)).ok()) return fail(s);
    return fail(Status(StatusCode::kVersion, "'" + path + "' has schema version " +
                                                 std::to_string(version) + "; read-only opening "
                                                 "needs version " +
                                                 std::to_string(sqlite::kMinReadOnlyVersion) + " to " +
                                                 std::to_string(sqlite::kSchemaVersion)));
  }
  if (!(s = quickCheck(db, path)).ok()) return fail(s);
  if (!options.read_only && !(s = sqlite::migrate(db, path)).ok()) return fail(s);
  if (!(s = configure(db, options)).ok()) return fail(s);
  std::unique_ptr<SqliteStore> store(new SqliteStore(db, path));
  store->immutable_ = immutable;
  if (!store->stmts_->valid()) {
    *status = Status(StatusCode::kCorrupt, "'" + path + "' lacks the tables of schema version " +
                                               std::to_string(sqlite::kSchemaVersion));
    return nullptr;
  }
  store->max_wal_bytes_ = options.read_only ? 0 : std::max<int64_t>(0, options.max_wal_bytes);
  if (!options.read_only && options.background_checkpoint) {
    store->checkpointer_.reset(new Checkpointer(path, store->max_wal_bytes_ / 4));
    if (store->checkpointer_->ok()) {
      sqlite::exec(db, "PRAGMA wal_autocheckpoint = 0");
      store->checkpoint_every_ = std::max(1, options.checkpoint_every_commits);
    } else {
      store->checkpointer_.reset();  // SQLite's automatic checkpoints remain
    }
  }
  *status = Status::Ok();
  return store;
}

Status SqliteStore::probe(const std::string& path, int* version) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return Status(StatusCode::kNotFound, "no file '" + path + "'");
  if (!S_ISREG(st.st_mode)) return Status(StatusCode::kCorrupt, "'" + path + "' is not a regular file");
  if (st.st_size == 0) return Status(StatusCode::kCorrupt, "'" + path + "' is not a splam_mm database (an empty file)");
  sqlite3* db = nullptr;
  bool immutable = false;
  if (openReadOnly(path, &db, &immutable) != SQLITE_OK) {
    sqlite3_close_v2(db);
    return Status(StatusCode::kCorrupt, "'" + path + "' cannot be read as a database");
  }
  const Status s = sqlite::probe(db, path, version);
  sqlite3_close_v2(db);
  return s;
}

SqliteStore::SqliteStore(sqlite3* db, std::string path)
    : db_(db), path_(std::move(path)), stmts_(new Statements(db)) {}

SqliteStore::~SqliteStore() {
  checkpointer_.reset();  // joins its thread
  stmts_.reset();         // finalize statements before closing
  sqlite3_close_v2(db_);  // the last connection: SQLite checkpoints and removes the WAL
}

int SqliteStore::schemaVersion() const {
  int v = 0;
  sqlite::readVersion(db_, &v);
  return v;
}

Status SqliteStore::checkIntegrity() {
  Statement st(db_, "PRAGMA integrity_check");
  if (!st.valid()) return sqlite::toStatus(db_, st.prepareError(), "integrity check");
  if (st.step() != SQLITE_ROW) return sqlite::toStatus(db_, SQLITE_CORRUPT, "integrity check");
  const std::string result = st.columnText(0);
  if (result != "ok") return Status(StatusCode::kCorrupt, "integrity check: " + result);
  return Status::Ok();
}

Status SqliteStore::checkpoint() {
  const int rc = sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr);
  return sqlite::toStatus(db_, rc, "checkpoint");
}

WalStatus SqliteStore::walStatus() const {
  WalStatus w;
  struct stat st;
  if (::stat((path_ + "-wal").c_str(), &st) == 0) w.wal_bytes = static_cast<int64_t>(st.st_size);
  if (checkpointer_) {
    w.background_checkpoints = checkpointer_->completed();
    w.last_checkpointed_frames = checkpointer_->lastCheckpointedFrames();
  }
  w.forced_checkpoints = forced_checkpoints_;
  return w;
}

void SqliteStore::boundWal() {
  if (max_wal_bytes_ <= 0) return;
  struct stat st;
  if (::stat((path_ + "-wal").c_str(), &st) != 0 || st.st_size <= max_wal_bytes_) return;
  // The checkpointer fell behind (or cannot run): copy and truncate here, once, so the WAL stays
  // within one transaction of its bound. A failure is harmless: the data stay in the WAL.
  // SQLite refuses a second checkpoint while one runs (SQLITE_BUSY, no busy handler), so wait for the
  // background one to finish first.
  auto truncate = [this] {
    sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr);
  };
  if (checkpointer_) checkpointer_->exclusive(truncate); else truncate();
  ++forced_checkpoints_;
}

Status SqliteStore::insertNode(const Node& n) {
  Statements& q = *stmts_;
  q.insert_node.bind(1, static_cast<int64_t>(n.id));
  q.insert_node.bind(2, static_cast<int64_t>(n.map_id));
  q.insert_node.bind(3, static_cast<int64_t>(n.weight));
  q.insert_node.bind(4, n.stamp);
  if (n.label.empty()) q.insert_node.bindNull(5); else q.insert_node.bind(5, n.label);
  q.insert_node.bind(6, n.pose.x);
  q.insert_node.bind(7, n.pose.y);
  q.insert_node.bind(8, n.pose.theta);
  Status s = sqlite::run(db_, &q.insert_node, "inserting a node");
  if (!s.ok()) return s;
  if (n.has_data) {
    const std::vector<uint8_t> scan = blob::encodeScan(n.data.scan);
    const std::vector<uint8_t> camera = blob::encodeCamera(n.data.camera);
    q.insert_data.bind(1, static_cast<int64_t>(n.id));
    q.insert_data.bindBlob(2, n.data.rgb_jpeg);
    q.insert_data.bindBlob(3, n.data.depth_png);
    q.insert_data.bindBlob(4, scan);
    q.insert_data.bindBlob(5, camera);
    if (!(s = sqlite::run(db_, &q.insert_data, "inserting sensor data")).ok()) return s;
  }
  const std::vector<uint8_t> words = blob::encodeWords(n.words);
  q.insert_node_words.bind(1, static_cast<int64_t>(n.id));
  q.insert_node_words.bind(2, static_cast<int64_t>(n.words.size()));
  q.insert_node_words.bindBlob(3, words);
  return sqlite::run(db_, &q.insert_node_words, "inserting node words");
}

// Inside commit()'s transaction: the record replaces the stored one.
Status SqliteStore::writeGlobalCheck(const GlobalCheckRecord& record) {
  Status s = sqlite::exec(db_, "DELETE FROM global_rejected_links");
  if (!s.ok()) return s;
  Statement head(db_, "INSERT OR REPLACE INTO global_check (id, checked_through) VALUES (1, ?)");
  head.bind(1, static_cast<int64_t>(record.checked_through));
  if (!(s = sqlite::run(db_, &head, "recording the global check")).ok()) return s;
  Statement link(db_, "INSERT OR IGNORE INTO global_rejected_links (from_id, to_id, type) VALUES (?, ?, ?)");
  for (const LinkKey& k : record.rejected) {
    link.bind(1, static_cast<int64_t>(k.from));
    link.bind(2, static_cast<int64_t>(k.to));
    link.bind(3, static_cast<int64_t>(k.type));
    if (!(s = sqlite::run(db_, &link, "recording a globally rejected link")).ok()) return s;
  }
  return Status::Ok();
}

Status SqliteStore::commit(const WriteBatch& b) {
  if (b.empty()) return Status::Ok();
  Statements& q = *stmts_;
  Status s = sqlite::exec(db_, "BEGIN IMMEDIATE");
  if (!s.ok()) return s;
  for (const auto& m : b.new_maps) {
    if (!s.ok()) break;
    q.insert_map.bind(1, static_cast<int64_t>(m.first));
    q.insert_map.bind(2, m.second);
    s = sqlite::run(db_, &q.insert_map, "inserting a map");
  }
  for (size_t i = 0; s.ok() && i < b.new_nodes.size(); ++i) s = insertNode(*b.new_nodes[i]);
  for (size_t i = 0; s.ok() && i < b.updated_nodes.size(); ++i) {
    const Node& n = *b.updated_nodes[i];
    q.update_node.bind(1, static_cast<int64_t>(n.weight));
    if (n.label.empty()) q.update_node.bindNull(2); else q.update_node.bind(2, n.label);
    q.update_node.bind(3, static_cast<int64_t>(n.id));
    s = sqlite::run(db_, &q.update_node, "updating a node");
  }
  for (size_t i = 0; s.ok() && i < b.removed_links.size(); ++i) {
    q.delete_link.bind(1, static_cast<int64_t>(b.removed_links[i].first));
    q.delete_link.bind(2, static_cast<int64_t>(b.removed_links[i].second));
    s = sqlite::run(db_, &q.delete_link, "removing a link");
  }
  for (size_t i = 0; s.ok() && i < b.added_links.size(); ++i) {
    const Link& l = b.added_links[i];
    q.delete_link.bind(1, static_cast<int64_t>(l.from));
    q.delete_link.bind(2, static_cast<int64_t>(l.to));
    if (!(s = sqlite::run(db_, &q.delete_link, "replacing a link")).ok()) break;
    const std::vector<uint8_t> info = blob::encodeInformation(l.information);
    q.insert_link.bind(1, static_cast<int64_t>(l.from));
    q.insert_link.bind(2, static_cast<int64_t>(l.to));
    q.insert_link.bind(3, static_cast<int64_t>(l.type));
    q.insert_link.bind(4, l.transform.x);
    q.insert_link.bind(5, l.transform.y);
    q.insert_link.bind(6, l.transform.theta);
    q.insert_link.bindBlob(7, info);
    s = sqlite::run(db_, &q.insert_link, "inserting a link");
  }
  for (size_t i = 0; s.ok() && i < b.removed_nodes.size(); ++i) {
    for (Statement* st : {&q.delete_node, &q.delete_data, &q.delete_node_words, &q.delete_node_links,
                          &q.wm_leave}) {
      st->bind(1, static_cast<int64_t>(b.removed_nodes[i]));
      if (!(s = sqlite::run(db_, st, "removing a node")).ok()) break;
    }
  }
  for (size_t i = 0; s.ok() && i < b.new_words.size(); ++i) {
    q.insert_word.bind(1, static_cast<int64_t>(b.new_words[i].first));
    q.insert_word.bindBlob(2, b.new_words[i].second);
    s = sqlite::run(db_, &q.insert_word, "inserting a word");
  }
  for (size_t i = 0; s.ok() && i < b.statistics.size(); ++i) {
    const IterationStatistics& st = b.statistics[i];
    q.insert_stats.bind(1, st.iteration);
    q.insert_stats.bind(2, static_cast<int64_t>(st.node_id));
    q.insert_stats.bind(3, st.stamp);
    q.insert_stats.bind(4, encodeStatistics(st.values));
    s = sqlite::run(db_, &q.insert_stats, "inserting statistics");
  }
  for (size_t i = 0; s.ok() && i < b.wm_entered.size(); ++i) {
    q.wm_enter.bind(1, static_cast<int64_t>(b.wm_entered[i]));
    s = sqlite::run(db_, &q.wm_enter, "recording working memory");
  }
  for (size_t i = 0; s.ok() && i < b.wm_left.size(); ++i) {
    q.wm_leave.bind(1, static_cast<int64_t>(b.wm_left[i]));
    s = sqlite::run(db_, &q.wm_leave, "recording a transfer");
  }
  for (size_t i = 0; s.ok() && i < b.map_poses.size(); ++i) {
    const Pose2D& m = b.map_poses[i].second;
    q.update_map_pose.bind(1, m.x);
    q.update_map_pose.bind(2, m.y);
    q.update_map_pose.bind(3, m.theta);
    q.update_map_pose.bind(4, static_cast<int64_t>(b.map_poses[i].first));
    s = sqlite::run(db_, &q.update_map_pose, "recording a map pose");
  }
  if (s.ok() && b.set_global_check) s = writeGlobalCheck(b.global_check);
  if (s.ok()) s = sqlite::exec(db_, "COMMIT");
  if (!s.ok()) {
    sqlite::exec(db_, "ROLLBACK");
    return Status(s.code(), "commit to '" + path_ + "' failed, nothing of it was written: " + s.message());
  }
  if (checkpointer_ && ++commits_since_checkpoint_ >= checkpoint_every_) {
    commits_since_checkpoint_ = 0;
    checkpointer_->request();
  }
  boundWal();
  return s;
}

}  // namespace core
}  // namespace splam_mm
