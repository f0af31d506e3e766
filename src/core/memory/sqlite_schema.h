// Internal: the LTM schema and its migrations. PRAGMA user_version holds the schema version;
// migration k brings a database from version k to k + 1 inside one transaction.
// History:
//   1  nodes, links, sensor data, vocabulary words, node-word references, maps.
//   2  node labels, per-iteration statistics, parameters, the working-memory set, index of links
//      by their `to` end.
//   3  the last optimized map-frame pose of each node (map_x, map_y, map_theta).
//   4  index nodes_map_x (LTM nodes near a pose: proximity retrieval).
#pragma once

#include <sqlite3.h>

#include "splam_mm/core/common/status.h"

namespace splam_mm {
namespace core {
namespace sqlite {

constexpr int kSchemaVersion = 5;
/** The oldest version a read-only opening accepts: 4 only adds an index (LTM queries are slower
 *  without it, the data are the same), 5 the global check's tables (read as empty before it). */
constexpr int kMinReadOnlyVersion = 3;
/** PRAGMA application_id of splam_mm databases ("SPLM"). */
constexpr int kApplicationId = 0x53504C4D;

/** Reads user_version; kCorrupt if the file is not an SQLite database. */
Status readVersion(sqlite3* db, int* version);
/** Brings the database to kSchemaVersion (a new file: creates it). Refuses newer versions and
 *  SQLite files of other applications, without modifying them. */
Status migrate(sqlite3* db, const std::string& path);
/** Whether `db` is a splam_mm database: Ok with its version, kCorrupt (naming `path`) for an
 *  SQLite file of another application, one without tables or not a database. Reads only. */
Status probe(sqlite3* db, const std::string& path, int* version);
/** Applies the single migration from `from_version` to from_version + 1 (exposed for tests). */
Status applyMigration(sqlite3* db, int from_version);

}  // namespace sqlite
}  // namespace core
}  // namespace splam_mm
