// For the engine tests that run a CARMEN log: the log itself, a laser-only configuration
// with splam_replay's profile for the logs' long-range lasers, and a fresh database.
#pragma once

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "splam_mm/core/engine.h"
#include "splam_mm/core/laser/carmen_log.h"
#include "splam_mm/core/memory/sqlite_store.h"
#include "../../../src/tools/replay_options.h"

namespace splam_mm {
namespace core {
namespace test {

/** The scans of ../shared/data/carmen/<name>-corrected.log.gz (the first `max_scans` of them). */
inline std::vector<CarmenScan> carmenScans(const std::string& name, size_t max_scans = static_cast<size_t>(-1)) {
  std::vector<CarmenScan> scans;
  const Status s = readCarmenLog(std::string(SPLAM_DATA_DIR) + "/carmen/" + name + "-corrected.log.gz", &scans);
  EXPECT_TRUE(s.ok()) << s.toString();
  if (scans.size() > max_scans) scans.resize(max_scans);
  return scans;
}

/** Laser only, every frame taken, T = time_limit, and proximity detection with splam_replay's
 *  --carmen profile (docs/evaluation.md). */
inline EngineConfig carmenLaserConfig(double time_limit) {
  EngineConfig c;
  c.use_vision = false;
  c.acquisition_period = 0.0;
  c.memory.time_limit = time_limit;
  c.proximity.icp = c.icp;
  tools::applyCarmenProfile(&c.proximity);
  return c;
}

inline void removeDatabase(const std::string& db) {
  for (const char* suffix : {"", "-wal", "-shm"}) std::remove((db + suffix).c_str());
}

/** A store on a new database at `db` (an earlier one is removed first); null on failure. */
inline std::shared_ptr<SqliteStore> freshStore(const std::string& db) {
  removeDatabase(db);
  Status s;
  std::shared_ptr<SqliteStore> store(SqliteStore::open(db, SqliteStoreOptions(), &s).release());
  EXPECT_TRUE(store) << s.toString();
  return store;
}

}  // namespace test
}  // namespace core
}  // namespace splam_mm
