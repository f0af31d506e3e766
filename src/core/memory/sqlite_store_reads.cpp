// SqliteStore: the read half (nodes, links, the whole graph, words, parameters, statistics).
#include <sqlite3.h>

#include <algorithm>
#include <cmath>

#include <sstream>

#include "blob_codec.h"
#include "splam_mm/core/memory/sqlite_store.h"
#include "sqlite_store_internal.h"
#include "sqlite_util.h"

namespace splam_mm {
namespace core {

using sqlite::Statement;

namespace sqlite_rows {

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

}  // namespace sqlite_rows

using sqlite_rows::decodeStatistics;
using sqlite_rows::readLink;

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
    n->has_map_pose = !q.select_node.columnIsNull(7);
    if (n->has_map_pose) {
      n->map_pose = Pose2D(q.select_node.columnDouble(7), q.select_node.columnDouble(8),
                           q.select_node.columnDouble(9));
    }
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
  Statement nodes(db_, "SELECT id, map_id, weight, stamp, label, x, y, theta, map_x, map_y, map_theta FROM nodes");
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
    n.has_map_pose = !nodes.columnIsNull(8);
    if (n.has_map_pose) n.map_pose = Pose2D(nodes.columnDouble(8), nodes.columnDouble(9), nodes.columnDouble(10));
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

Status SqliteStore::loadNodesNear(MapId map, double x, double y, double radius, size_t max_count,
                                  std::vector<NodeId>* ids) {
  ids->clear();
  if (!(radius >= 0.0 && std::isfinite(radius) && std::isfinite(x) && std::isfinite(y)) || max_count == 0) {
    return Status::Ok();
  }
  // nodes_map_x (schema 4) bounds the scan to the strip |map_x - x| <= radius.
  Statement st(db_,
               "SELECT id FROM nodes WHERE map_x BETWEEN ?1 AND ?2 AND map_y BETWEEN ?3 AND ?4 AND map_id = ?5 "
               "AND (map_x - ?6) * (map_x - ?6) + (map_y - ?7) * (map_y - ?7) <= ?8 "
               "ORDER BY (map_x - ?6) * (map_x - ?6) + (map_y - ?7) * (map_y - ?7), id LIMIT ?9");
  if (!st.valid()) return sqlite::toStatus(db_, st.prepareError(), "querying nodes near a pose");
  st.bind(1, x - radius);
  st.bind(2, x + radius);
  st.bind(3, y - radius);
  st.bind(4, y + radius);
  st.bind(5, static_cast<int64_t>(map));
  st.bind(6, x);
  st.bind(7, y);
  st.bind(8, radius * radius);
  st.bind(9, static_cast<int64_t>(std::min<size_t>(max_count, 1u << 30)));
  int rc;
  while ((rc = st.step()) == SQLITE_ROW) ids->push_back(st.columnInt(0));
  return sqlite::toStatus(db_, rc, "querying nodes near a pose");
}

Status SqliteStore::loadGlobalCheck(GlobalCheckRecord* record, bool* found) {
  *record = GlobalCheckRecord();
  *found = false;
  if (schemaVersion() < 5) return Status::Ok();  // a read-only opening of an older file: none stored
  Statement head(db_, "SELECT checked_through FROM global_check WHERE id = 1");
  if (!head.valid()) return sqlite::toStatus(db_, head.prepareError(), "loading the global check");
  int rc = head.step();
  if (rc == SQLITE_DONE) return Status::Ok();
  if (rc != SQLITE_ROW) return sqlite::toStatus(db_, rc, "loading the global check");
  record->checked_through = head.columnInt(0);
  Statement links(db_, "SELECT from_id, to_id, type FROM global_rejected_links ORDER BY from_id, to_id, type");
  if (!links.valid()) return sqlite::toStatus(db_, links.prepareError(), "loading the globally rejected links");
  while ((rc = links.step()) == SQLITE_ROW) {
    const int64_t type = links.columnInt(2);
    if (type < 0 || type >= kLinkTypeCount) {
      return Status(StatusCode::kCorrupt, "'" + path_ + "': a globally rejected link has type " + std::to_string(type));
    }
    record->rejected.push_back(LinkKey{links.columnInt(0), links.columnInt(1), static_cast<LinkType>(type)});
  }
  if (rc != SQLITE_DONE) return sqlite::toStatus(db_, rc, "loading the globally rejected links");
  *found = true;
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
