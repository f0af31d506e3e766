// Internal: a thread with its own SQLite connection that copies the WAL back into the database
// (PASSIVE checkpoints: they never block the writer), so commits never pay for it.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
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
  explicit Checkpointer(const std::string& path);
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
