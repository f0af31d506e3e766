// Private to the SqliteStore implementation: its prepared statements and the row decoders shared
// by the write (sqlite_store.cpp) and read (sqlite_store_reads.cpp) halves.
#pragma once

#include <sqlite3.h>

#include <map>
#include <string>

#include "splam_mm/core/memory/sqlite_store.h"
#include "sqlite_util.h"

namespace splam_mm {
namespace core {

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
        select_node(db, "SELECT map_id, weight, stamp, label, x, y, theta, map_x, map_y, map_theta FROM nodes "
                        "WHERE id = ?"),
        select_data(db, "SELECT rgb, depth, scan, camera FROM sensor_data WHERE node_id = ?"),
        select_node_words(db, "SELECT data FROM node_words WHERE node_id = ?"),
        select_links(db, "SELECT from_id, to_id, type, x, y, theta, information FROM links "
                         "WHERE from_id = ?1 UNION ALL SELECT from_id, to_id, type, x, y, theta, "
                         "information FROM links WHERE to_id = ?1"),
        select_word(db, "SELECT descriptor FROM words WHERE id = ?"),
        wm_enter(db, "INSERT OR IGNORE INTO working_memory (node_id) VALUES (?)"),
        wm_leave(db, "DELETE FROM working_memory WHERE node_id = ?"),
        update_map_pose(db, "UPDATE nodes SET map_x = ?, map_y = ?, map_theta = ? WHERE id = ?") {}

  bool valid() const {
    for (const sqlite::Statement* s : {&insert_node, &insert_data, &insert_node_words, &update_node,
                               &delete_node, &delete_data, &delete_node_words, &delete_node_links,
                               &insert_link, &delete_link, &insert_word, &insert_map, &insert_stats,
                               &select_node, &select_data, &select_node_words, &select_links,
                               &select_word, &wm_enter, &wm_leave, &update_map_pose}) {
      if (!s->valid()) return false;
    }
    return true;
  }

  sqlite::Statement insert_node, insert_data, insert_node_words, update_node, delete_node, delete_data,
      delete_node_words, delete_node_links, insert_link, delete_link, insert_word, insert_map,
      insert_stats, select_node, select_data, select_node_words, select_links, select_word,
      wm_enter, wm_leave, update_map_pose;
};

namespace sqlite_rows {

std::map<std::string, double> decodeStatistics(const std::string& text);
Status readLink(sqlite3* db, const sqlite::Statement& st, Link* link);

}  // namespace sqlite_rows
}  // namespace core
}  // namespace splam_mm
