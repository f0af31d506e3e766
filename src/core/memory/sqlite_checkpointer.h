// Internal: a thread with its own SQLite connection that copies the WAL back into the database
// (PASSIVE checkpoints: they never block the writer), so commits never pay for it.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <cstdint>
#include <string>
#include <thread>

#include "splam_mm/core/memory/sqlite_store.h"

struct sqlite3;

namespace splam_mm {
namespace core {

class SqliteStore::Checkpointer {
 public:
  /** Opens the second connection; `ok()` is false if it could not (the store then falls back to
   *  SQLite's automatic checkpoints). */
  /** After each PASSIVE checkpoint, a WAL file still larger than `truncate_above_bytes` (> 0) is
   *  truncated (TRUNCATE: waits for the writer's current commit, then copies only what the PASSIVE
   *  pass could not). Without it, a writer that commits back to back never lets the WAL restart. */
  Checkpointer(const std::string& path, int64_t truncate_above_bytes);
  ~Checkpointer();
  bool ok() const { return db_ != nullptr; }
  void request();  // wakes the thread; returns at once
  int completed() const;
  /** Runs `f` while no background checkpoint runs (blocks until the current one, if any, ends). */
  void exclusive(const std::function<void()>& f);
  /** Frames copied by the last completed checkpoint (-1 before the first). */
  int64_t lastCheckpointedFrames() const;

 private:
  void run();
  sqlite3* db_ = nullptr;
  std::string wal_path_;
  int64_t truncate_above_ = 0;
  std::thread thread_;
  mutable std::mutex mutex_;
  std::mutex run_mutex_;  // held while a checkpoint runs
  std::condition_variable wake_;
  bool requested_ = false;
  bool stop_ = false;
  int completed_ = 0;
  int64_t last_checkpointed_ = -1;
};

}  // namespace core
}  // namespace splam_mm
