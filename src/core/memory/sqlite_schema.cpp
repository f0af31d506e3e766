#include "sqlite_schema.h"

#include <string>

#include "sqlite_util.h"

namespace splam_mm {
namespace core {
namespace sqlite {
namespace {

// Version 1. Graph tables hold no blobs so that the global graph reads without touching them.
const char* kSchemaV1 = R"sql(
CREATE TABLE maps (
  id INTEGER PRIMARY KEY,
  created REAL NOT NULL);
CREATE TABLE nodes (
  id INTEGER PRIMARY KEY,
  map_id INTEGER NOT NULL,
  weight INTEGER NOT NULL,
  stamp REAL NOT NULL,
  x REAL NOT NULL, y REAL NOT NULL, theta REAL NOT NULL);
CREATE TABLE links (
  from_id INTEGER NOT NULL,
  to_id INTEGER NOT NULL,
  type INTEGER NOT NULL,
  x REAL NOT NULL, y REAL NOT NULL, theta REAL NOT NULL,
  information BLOB NOT NULL,
  PRIMARY KEY (from_id, to_id)) WITHOUT ROWID;
CREATE TABLE sensor_data (
  node_id INTEGER PRIMARY KEY,
  rgb BLOB, depth BLOB, scan BLOB, camera BLOB);
CREATE TABLE words (
  id INTEGER PRIMARY KEY,
  descriptor BLOB NOT NULL);
CREATE TABLE node_words (
  node_id INTEGER PRIMARY KEY,
  count INTEGER NOT NULL,
  data BLOB NOT NULL);
)sql";

const char* kMigration1To2 = R"sql(
ALTER TABLE nodes ADD COLUMN label TEXT;
CREATE INDEX links_to ON links (to_id);
CREATE INDEX nodes_label ON nodes (label) WHERE label IS NOT NULL;
CREATE TABLE statistics (
  iteration INTEGER PRIMARY KEY,
  node_id INTEGER NOT NULL,
  stamp REAL NOT NULL,
  data TEXT NOT NULL);
CREATE TABLE parameters (
  name TEXT PRIMARY KEY,
  value TEXT NOT NULL);
CREATE TABLE working_memory (
  node_id INTEGER PRIMARY KEY);
)sql";

// Version 3: the last optimized map-frame pose of each node (NULL until the node leaves WM), so
// the global map starts from the local maps' optimizations instead of chained links.
const char* kMigration2To3 = R"sql(
ALTER TABLE nodes ADD COLUMN map_x REAL;
ALTER TABLE nodes ADD COLUMN map_y REAL;
ALTER TABLE nodes ADD COLUMN map_theta REAL;
)sql";

// Version 4: the map-frame x index of loadNodesNear (proximity retrieval from LTM).
const char* kMigration3To4 = R"sql(
CREATE INDEX nodes_map_x ON nodes (map_x) WHERE map_x IS NOT NULL;
)sql";

// Version 5: the safety-check state of the stored global-map optimization (GlobalCheckRecord).
const char* kMigration4To5 = R"sql(
CREATE TABLE global_check (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  checked_through INTEGER NOT NULL);
CREATE TABLE global_rejected_links (
  from_id INTEGER NOT NULL,
  to_id INTEGER NOT NULL,
  type INTEGER NOT NULL,
  PRIMARY KEY (from_id, to_id, type)) WITHOUT ROWID;
)sql";

Status hasTables(sqlite3* db, bool* any) {
  Statement st(db, "SELECT count(*) FROM sqlite_master");
  if (!st.valid()) return toStatus(db, st.prepareError(), "reading the schema");
  const int rc = st.step();
  if (rc != SQLITE_ROW) return toStatus(db, rc, "reading the schema");
  *any = st.columnInt(0) > 0;
  return Status::Ok();
}

Status readApplicationId(sqlite3* db, int* id) {
  Statement st(db, "PRAGMA application_id");
  if (!st.valid()) return toStatus(db, st.prepareError(), "reading application_id");
  const int rc = st.step();
  if (rc != SQLITE_ROW) return toStatus(db, rc, "reading application_id");
  *id = static_cast<int>(st.columnInt(0));
  return Status::Ok();
}

}  // namespace

Status readVersion(sqlite3* db, int* version) {
  Statement st(db, "PRAGMA user_version");
  if (!st.valid()) return toStatus(db, st.prepareError(), "reading user_version");
  const int rc = st.step();
  if (rc != SQLITE_ROW) return toStatus(db, rc, "reading user_version");
  *version = static_cast<int>(st.columnInt(0));
  return Status::Ok();
}

Status applyMigration(sqlite3* db, int from_version) {
  std::string sql;
  switch (from_version) {
    case 0:
      sql = std::string(kSchemaV1) + "PRAGMA application_id = " + std::to_string(kApplicationId) + ";";
      break;
    case 1: sql = kMigration1To2; break;
    case 2: sql = kMigration2To3; break;
    case 3: sql = kMigration3To4; break;
    case 4: sql = kMigration4To5; break;
    default:
      return Status(StatusCode::kInternal, "no migration from version " + std::to_string(from_version));
  }
  sql = "BEGIN IMMEDIATE;" + sql + "PRAGMA user_version = " + std::to_string(from_version + 1) + ";";
  Status s = exec(db, sql);
  if (!s.ok()) {
    exec(db, "ROLLBACK");
    return Status(s.code(), "migration " + std::to_string(from_version) + " -> " +
                                std::to_string(from_version + 1) + " failed: " + s.message());
  }
  return exec(db, "COMMIT");
}

Status migrate(sqlite3* db, const std::string& path) {
  int version = 0;
  Status s = readVersion(db, &version);
  if (!s.ok()) {
    if (s.code() == StatusCode::kCorrupt) {
      return Status(StatusCode::kCorrupt, "'" + path + "' is not a database: " + s.message());
    }
    return s;
  }
  if (version > kSchemaVersion) {
    return Status(StatusCode::kVersion, "'" + path + "' has schema version " +
                                            std::to_string(version) + ", newer than this build's " +
                                            std::to_string(kSchemaVersion) +
                                            "; open it with a newer splam_mm");
  }
  bool any_table = false;
  if (!(s = hasTables(db, &any_table)).ok()) return s;
  int app_id = 0;
  if (!(s = readApplicationId(db, &app_id)).ok()) return s;
  if (any_table && app_id != kApplicationId) {
    return Status(StatusCode::kCorrupt,
                  "'" + path + "' is not a splam_mm database (an SQLite database of another application)");
  }
  for (int v = version; v < kSchemaVersion; ++v) {
    if (!(s = applyMigration(db, v)).ok()) return s;
  }
  return Status::Ok();
}

Status probe(sqlite3* db, const std::string& path, int* version) {
  Status s = readVersion(db, version);
  if (!s.ok()) return Status(StatusCode::kCorrupt, "'" + path + "' is not a database");
  bool any_table = false;
  int app_id = 0;
  if (!(s = hasTables(db, &any_table)).ok() || !(s = readApplicationId(db, &app_id)).ok()) {
    return Status(StatusCode::kCorrupt, "'" + path + "' is not a database: " + s.message());
  }
  if (!any_table) {
    return Status(StatusCode::kCorrupt,
                  "'" + path + "' is not a splam_mm database (an SQLite database without tables)");
  }
  if (app_id != kApplicationId) {
    return Status(StatusCode::kCorrupt,
                  "'" + path + "' is not a splam_mm database (an SQLite database of another application)");
  }
  return Status::Ok();
}

}  // namespace sqlite
}  // namespace core
}  // namespace splam_mm
