// The output database of an offline tool (--db PATH): a tool never deletes or writes into a file that
// is not a splam_mm database, and never before everything else was validated (call this last,
// right before SqliteStore::open).
#pragma once

#include <cstdio>
#include <string>

#include "splam_mm/core/memory/sqlite_store.h"

namespace splam_mm {
namespace tools {

/** Prepares `path` for SqliteStore::open. Nothing there: the open creates it. A splam_mm database:
 *  continued (Memory::init starts a new session in it, as the Slam nodelet does), or removed with
 *  its -wal / -shm files first when `overwrite`. Anything else (another application's database, a
 *  corrupt, empty or non-database file, a folder): kInvalidArgument naming it, nothing changed.
 *  `fresh_only` (evaluations that score their own sessions): a splam_mm database is refused too
 *  unless `overwrite`. Says on stderr, prefixed by `tool`, which of these it did. */
inline core::Status prepareOutputDatabase(const char* tool, const std::string& path, bool overwrite,
                                          bool fresh_only = false) {
  using core::Status;
  using core::StatusCode;
  int version = 0;
  const Status p = core::SqliteStore::probe(path, &version);
  if (p.code() == StatusCode::kNotFound) return Status::Ok();
  if (!p.ok()) {
    return Status(StatusCode::kInvalidArgument,
                  "refusing --db: " + p.message() + " (left untouched; give a new path)");
  }
  if (!overwrite && fresh_only) {
    return Status(StatusCode::kInvalidArgument,
                  "'" + path + "' is a splam_mm database already; " + tool +
                      " scores the sessions it runs from an empty map: give a new --db or --overwrite");
  }
  if (!overwrite) {
    std::fprintf(stderr, "%s: continuing the splam_mm database '%s' (schema version %d) as a new session; "
                 "--overwrite replaces it\n", tool, path.c_str(), version);
    return Status::Ok();
  }
  for (const char* suffix : {"", "-wal", "-shm"}) {
    const std::string f = path + suffix;
    if (std::remove(f.c_str()) != 0 && suffix[0] == '\0') {
      return Status(StatusCode::kIoError, "--overwrite: cannot remove '" + f + "'");
    }
  }
  std::fprintf(stderr, "%s: --overwrite: replaced the splam_mm database '%s'\n", tool, path.c_str());
  return Status::Ok();
}

}  // namespace tools
}  // namespace splam_mm
