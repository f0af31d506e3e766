#include "sqlite_checkpointer.h"

#include <sqlite3.h>
#include <sys/stat.h>

namespace splam_mm {
namespace core {

SqliteStore::Checkpointer::Checkpointer(const std::string& path, int64_t truncate_above_bytes)
    : wal_path_(path + "-wal"), truncate_above_(truncate_above_bytes) {
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX, nullptr) !=
      SQLITE_OK) {
    sqlite3_close_v2(db_);
    db_ = nullptr;
    return;
  }
  sqlite3_busy_timeout(db_, 100);
  // A connection that has never read the database has not opened its WAL either: a checkpoint on it
  // is a no-op (SQLITE_OK, log size -1). One read makes it see the WAL.
  if (sqlite3_exec(db_, "SELECT count(*) FROM sqlite_master", nullptr, nullptr, nullptr) !=
      SQLITE_OK) {
    sqlite3_close_v2(db_);
    db_ = nullptr;
    return;
  }
  thread_ = std::thread([this] { run(); });
}

SqliteStore::Checkpointer::~Checkpointer() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  if (thread_.joinable()) thread_.join();
  sqlite3_close_v2(db_);
}

void SqliteStore::Checkpointer::request() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    requested_ = true;
  }
  wake_.notify_one();
}

int SqliteStore::Checkpointer::completed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return completed_;
}

void SqliteStore::Checkpointer::exclusive(const std::function<void()>& f) {
  std::lock_guard<std::mutex> run(run_mutex_);
  f();
}

int64_t SqliteStore::Checkpointer::lastCheckpointedFrames() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_checkpointed_;
}

void SqliteStore::Checkpointer::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return requested_ || stop_; });
    if (stop_) return;
    requested_ = false;
    lock.unlock();
    // A failed or partial checkpoint is harmless: the WAL keeps the data and the next one retries.
    int log_frames = -1, checkpointed = -1, rc = SQLITE_OK;
    {
      std::lock_guard<std::mutex> run(run_mutex_);
      rc = sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_PASSIVE, &log_frames,
                                     &checkpointed);
      struct stat st;
      if (rc == SQLITE_OK && truncate_above_ > 0 && ::stat(wal_path_.c_str(), &st) == 0 &&
          st.st_size > truncate_above_) {
        sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr);
      }
    }
    lock.lock();
    ++completed_;
    last_checkpointed_ = rc == SQLITE_OK ? checkpointed : -1;
  }
}

}  // namespace core
}  // namespace splam_mm
