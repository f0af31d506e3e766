#include "splam_mm/core/memory/sqlite_store.h"

#include <sqlite3.h>

#include <sstream>

#include "blob_codec.h"
#include "sqlite_checkpointer.h"
#include "sqlite_schema.h"
#include "sqlite_util.h"

namespace splam_mm {
namespace core {

using sqlite::Statement;

struct SqliteStore::Statements {
  explicit Statements(sqlite3* db)
      : insert_node(db, "INSERT OR REPLACE INTO nodes (id, map_id, weight, stamp, label, x, y, theta) "
                        "VALUES (?,?,?,?,?,?,?,?)"),
        insert_data(db, "INSERT OR REPLACE INTO sensor_data (node_id, rgb, depth, scan, camera) "
                        "VALUES (?,?,?,?,?)"),
        insert_node_words(db, "INSERT OR REPLACE INTO node_words (node_id, count, data) VALUES (?,?,?)"),
        update_node(db, "UPDATE nodes SET weight = ?, label = ? WHERE id = ?"),
        delete_node(db, "DELETE FROM nodes WHERE id = ?"),
        delete_data(db, "DELETE FROM sensor_data WHERE node_id = ?"),
        delete_node_words(db, "DELETE FROM node_words WHERE node_id = ?"),
        delete_node_links(db, "DELETE FROM links WHERE from_id = ?1 OR to_id = ?1"),
        insert_link(db, "INSERT OR REPLACE INTO links (from_id, to_id, type, x, y, theta, information) "
                        "VALUES (?,?,?,?,?,?,?)"),
        delete_link(db, "DELETE FROM links WHERE (from_id = ?1 AND to_id = ?2) OR "
                        "(from_id = ?2 AND to_id = ?1)"),
        insert_word(db, "INSERT OR REPLACE INTO words (id, descriptor) VALUES (?,?)"),
        insert_map(db, "INSERT OR REPLACE INTO maps (id, created) VALUES (?,?)"),
        insert_stats(db, "INSERT OR REPLACE INTO statistics (iteration, node_id, stamp, data) "
                         "VALUES (?,?,?,?)"),
        select_node(db, "SELECT map_id, weight, stamp, label, x, y, theta FROM nodes WHERE id = ?"),
        select_data(db, "SELECT rgb, depth, scan, camera FROM sensor_data WHERE node_id = ?"),
        select_node_words(db, "SELECT data FROM node_words WHERE node_id = ?"),
        select_links(db, "SELECT from_id, to_id, type, x, y, theta, information FROM links "
                         "WHERE from_id = ?1 UNION ALL SELECT from_id, to_id, type, x, y, theta, "
                         "information FROM links WHERE to_id = ?1"),
        select_word(db, "SELECT descriptor FROM words WHERE id = ?"),
        wm_enter(db, "INSERT OR IGNORE INTO working_memory (node_id) VALUES (?)"),
        wm_leave(db, "DELETE FROM working_memory WHERE node_id = ?") {}

  bool valid() const {
    for (const Statement* s : {&insert_node, &insert_data, &insert_node_words, &update_node,
                               &delete_node, &delete_data, &delete_node_words, &delete_node_links,
                               &insert_link, &delete_link, &insert_word, &insert_map, &insert_stats,
                               &select_node, &select_data, &select_node_words, &select_links,
                               &select_word, &wm_enter, &wm_leave}) {
      if (!s->valid()) return false;
    }
    return true;
  }

  Statement insert_node, insert_data, insert_node_words, update_node, delete_node, delete_data,
      delete_node_words, delete_node_links, insert_link, delete_link, insert_word, insert_map,
      insert_stats, select_node, select_data, select_node_words, select_links, select_word,
      wm_enter, wm_leave;
};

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
  return s;
}

std::string encodeStatistics(const std::map<std::string, double>& values) {
  std::ostringstream out;
  out.precision(17);
  for (const auto& kv : values) out << kv.first << ' ' << kv.second << '\n';
  return out.str();
}

std::map<std::string, double> decodeStatistics(const std::string& text) {
  std::map<std::string, double> values;
  std::istringstream in(text);
  std::string name;
  double value;
  while (in >> name >> value) values[name] = value;
  return values;
}

Status readLink(sqlite3* db, const Statement& st, Link* link) {
  link->from = st.columnInt(0);
  link->to = st.columnInt(1);
  link->type = static_cast<LinkType>(st.columnInt(2));
  // Stored angles are already normalized: set the fields directly (this runs per link of the map).
  link->transform.x = st.columnDouble(3);
  link->transform.y = st.columnDouble(4);
  link->transform.theta = st.columnDouble(5);
  int bytes = 0;
  const void* info = st.columnBlobData(6, &bytes);
  if (!blob::decodeInformation(info, bytes, &link->information)) {
    (void)db;
    return Status(StatusCode::kCorrupt, "link " + std::to_string(link->from) + "->" +
                                            std::to_string(link->to) + " has a bad information blob");
  }
  return Status::Ok();
}

}  // namespace

std::unique_ptr<SqliteStore> SqliteStore::open(const std::string& path,
                                               const SqliteStoreOptions& options, Status* status) {
  int flags = SQLITE_OPEN_NOMUTEX;
  flags |= options.read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
  if (!options.read_only && options.create_if_missing) flags |= SQLITE_OPEN_CREATE;
  sqlite3* db = nullptr;
  int rc = sqlite3_open_v2(path.c_str(), &db, flags, nullptr);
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
  if (options.read_only && version != sqlite::kSchemaVersion) {
    return fail(Status(StatusCode::kVersion, "'" + path + "' has schema version " +
                                                 std::to_string(version) + "; read-only opening "
                                                 "needs version " +
                                                 std::to_string(sqlite::kSchemaVersion)));
  }
  if (!options.read_only && !(s = sqlite::migrate(db, path)).ok()) return fail(s);
  if (!(s = configure(db, options)).ok()) return fail(s);
  std::unique_ptr<SqliteStore> store(new SqliteStore(db, path));
  if (!store->stmts_->valid()) {
    *status = Status(StatusCode::kCorrupt, "'" + path + "' lacks the tables of schema version " +
                                               std::to_string(sqlite::kSchemaVersion));
    return nullptr;
  }
  if (!options.read_only && options.background_checkpoint) {
    store->checkpointer_.reset(new Checkpointer(path));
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
  if (s.ok()) s = sqlite::exec(db_, "COMMIT");
  if (!s.ok()) {
    sqlite::exec(db_, "ROLLBACK");
    return Status(s.code(), "commit to '" + path_ + "' failed, nothing of it was written: " + s.message());
  }
  if (checkpointer_ && ++commits_since_checkpoint_ >= checkpoint_every_) {
    commits_since_checkpoint_ = 0;
    checkpointer_->request();
  }
  return s;
}

Status SqliteStore::loadNodeRow(NodeId id, bool with_data, Node* n, bool* found) {
  Statements& q = *stmts_;
  q.select_node.bind(1, static_cast<int64_t>(id));
  int rc = q.select_node.step();
  *found = rc == SQLITE_ROW;
  if (rc == SQLITE_ROW) {
    n->id = id;
    n->map_id = static_cast<MapId>(q.select_node.columnInt(0));
    n->weight = static_cast<int32_t>(q.select_node.columnInt(1));
    n->stamp = q.select_node.columnDouble(2);
    n->label = q.select_node.columnText(3);
    n->pose = Pose2D(q.select_node.columnDouble(4), q.select_node.columnDouble(5),
                     q.select_node.columnDouble(6));
  }
  q.select_node.reset();
  if (rc != SQLITE_ROW) return sqlite::toStatus(db_, rc, "loading node " + std::to_string(id));
  const std::string where = "node " + std::to_string(id);
  q.select_node_words.bind(1, static_cast<int64_t>(id));
  rc = q.select_node_words.step();
  bool ok = true;
  if (rc == SQLITE_ROW) {
    int bytes = 0;
    const void* p = q.select_node_words.columnBlobData(0, &bytes);
    ok = blob::decodeWords(p, bytes, &n->words);
  }
  q.select_node_words.reset();
  if (!ok) return Status(StatusCode::kCorrupt, where + ": bad words blob");
  n->has_data = with_data;
  if (!with_data) return Status::Ok();
  q.select_data.bind(1, static_cast<int64_t>(id));
  rc = q.select_data.step();
  if (rc == SQLITE_ROW) {
    n->data.rgb_jpeg = q.select_data.columnBlob(0);
    n->data.depth_png = q.select_data.columnBlob(1);
    int bytes = 0;
    const void* scan = q.select_data.columnBlobData(2, &bytes);
    ok = blob::decodeScan(scan, bytes, &n->data.scan);
    const void* cam = q.select_data.columnBlobData(3, &bytes);
    ok = ok && blob::decodeCamera(cam, bytes, &n->data.camera);
  }
  q.select_data.reset();
  if (!ok) return Status(StatusCode::kCorrupt, where + ": bad sensor data blob");
  return Status::Ok();
}

Status SqliteStore::loadNodes(const std::vector<NodeId>& ids, bool with_data, std::vector<Node>* nodes) {
  Status s = sqlite::exec(db_, "BEGIN");  // one read snapshot for all of them
  if (!s.ok()) return s;
  for (NodeId id : ids) {
    Node n;
    bool found = false;
    if (!(s = loadNodeRow(id, with_data, &n, &found)).ok()) break;
    if (!found) continue;
    std::vector<Link> links;
    if (!(s = loadLinks(id, &links)).ok()) break;
    for (Link& l : links) n.links[l.to] = l;
    nodes->push_back(std::move(n));
  }
  sqlite::exec(db_, "COMMIT");
  return s;
}

Status SqliteStore::loadLinks(NodeId id, std::vector<Link>* links) {
  Statement& st = stmts_->select_links;
  st.bind(1, static_cast<int64_t>(id));
  int rc;
  Status s;
  while (s.ok() && (rc = st.step()) == SQLITE_ROW) {
    Link l;
    s = readLink(db_, st, &l);
    if (s.ok()) links->push_back(l.from == id ? l : l.inverse());
  }
  st.reset();
  if (!s.ok()) return s;
  return sqlite::toStatus(db_, rc, "loading links of node " + std::to_string(id));
}

Status SqliteStore::loadGraph(GraphSnapshot* g) {
  Status s = sqlite::exec(db_, "BEGIN");
  if (!s.ok()) return s;
  Statement nodes(db_, "SELECT id, map_id, weight, stamp, label, x, y, theta FROM nodes");
  Statement links(db_, "SELECT from_id, to_id, type, x, y, theta, information FROM links");
  int rc = SQLITE_DONE;
  auto hint = g->nodes.end();
  while (nodes.valid() && (rc = nodes.step()) == SQLITE_ROW) {
    GraphNode n;
    n.id = nodes.columnInt(0);
    n.map_id = static_cast<MapId>(nodes.columnInt(1));
    n.weight = static_cast<int32_t>(nodes.columnInt(2));
    n.stamp = nodes.columnDouble(3);
    if (!nodes.columnIsNull(4)) n.label = nodes.columnText(4);
    n.pose.x = nodes.columnDouble(5);
    n.pose.y = nodes.columnDouble(6);
    n.pose.theta = nodes.columnDouble(7);
    hint = g->nodes.emplace_hint(hint, n.id, std::move(n));  // rows come in id order
  }
  if (!nodes.valid() || rc != SQLITE_DONE) s = sqlite::toStatus(db_, nodes.valid() ? rc : nodes.prepareError(), "reading nodes");
  {
    Statement count(db_, "SELECT count(*) FROM links");
    if (count.valid() && count.step() == SQLITE_ROW) {
      g->links.reserve(g->links.size() + static_cast<size_t>(count.columnInt(0)));
    }
  }
  while (s.ok() && links.valid() && (rc = links.step()) == SQLITE_ROW) {
    g->links.emplace_back();
    s = readLink(db_, links, &g->links.back());
  }
  if (s.ok() && (!links.valid() || rc != SQLITE_DONE)) {
    s = sqlite::toStatus(db_, links.valid() ? rc : links.prepareError(), "reading links");
  }
  sqlite::exec(db_, "COMMIT");
  return s;
}

Status SqliteStore::loadWords(const std::vector<WordId>& ids,
                              std::vector<std::pair<WordId, std::vector<uint8_t>>>* words) {
  Statement& st = stmts_->select_word;
  for (WordId id : ids) {
    st.bind(1, static_cast<int64_t>(id));
    const int rc = st.step();
    if (rc == SQLITE_ROW) words->emplace_back(id, st.columnBlob(0));
    st.reset();
    if (rc != SQLITE_ROW && rc != SQLITE_DONE) return sqlite::toStatus(db_, rc, "loading words");
  }
  return Status::Ok();
}

Status SqliteStore::summary(StoreSummary* out) {
  Statement st(db_, "SELECT (SELECT count(*) FROM nodes), (SELECT count(*) FROM links), "
                    "(SELECT count(*) FROM words), (SELECT ifnull(max(id), 0) FROM nodes), "
                    "(SELECT ifnull(max(id), 0) FROM maps), "
                    "(SELECT ifnull(max(iteration), 0) FROM statistics)");
  if (!st.valid()) return sqlite::toStatus(db_, st.prepareError(), "summary");
  const int rc = st.step();
  if (rc != SQLITE_ROW) return sqlite::toStatus(db_, rc, "summary");
  out->nodes = st.columnInt(0);
  out->links = st.columnInt(1);
  out->words = st.columnInt(2);
  out->last_node_id = st.columnInt(3);
  out->last_map_id = static_cast<MapId>(st.columnInt(4));
  out->last_iteration = st.columnInt(5);
  return Status::Ok();
}

Status SqliteStore::saveParameters(const std::map<std::string, std::string>& parameters) {
  Status s = sqlite::exec(db_, "BEGIN IMMEDIATE");
  Statement st(db_, "INSERT OR REPLACE INTO parameters (name, value) VALUES (?,?)");
  for (auto it = parameters.begin(); s.ok() && it != parameters.end(); ++it) {
    st.bind(1, it->first);
    st.bind(2, it->second);
    s = sqlite::run(db_, &st, "saving parameters");
  }
  if (s.ok()) return sqlite::exec(db_, "COMMIT");
  sqlite::exec(db_, "ROLLBACK");
  return s;
}

Status SqliteStore::loadParameters(std::map<std::string, std::string>* parameters) {
  Statement st(db_, "SELECT name, value FROM parameters");
  int rc;
  while ((rc = st.step()) == SQLITE_ROW) (*parameters)[st.columnText(0)] = st.columnText(1);
  return sqlite::toStatus(db_, rc, "loading parameters");
}

Status SqliteStore::loadStatistics(std::vector<IterationStatistics>* statistics) {
  Statement st(db_, "SELECT iteration, node_id, stamp, data FROM statistics ORDER BY iteration");
  int rc;
  while ((rc = st.step()) == SQLITE_ROW) {
    IterationStatistics it;
    it.iteration = st.columnInt(0);
    it.node_id = st.columnInt(1);
    it.stamp = st.columnDouble(2);
    it.values = decodeStatistics(st.columnText(3));
    statistics->push_back(std::move(it));
  }
  return sqlite::toStatus(db_, rc, "loading statistics");
}

Status SqliteStore::loadWorkingMemoryIds(std::vector<NodeId>* ids) {
  Statement st(db_, "SELECT node_id FROM working_memory ORDER BY node_id");
  int rc;
  while ((rc = st.step()) == SQLITE_ROW) ids->push_back(st.columnInt(0));
  return sqlite::toStatus(db_, rc, "loading the working memory set");
}

}  // namespace core
}  // namespace splam_mm
