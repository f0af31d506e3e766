// Internal: small RAII helpers over the SQLite C API, used by the store and its schema code.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <string>
#include <vector>

#include "splam_mm/core/common/status.h"

namespace splam_mm {
namespace core {
namespace sqlite {

/** Maps an SQLite result code to a Status with the context and SQLite's own message. */
Status toStatus(sqlite3* db, int rc, const std::string& context);

/** Executes SQL without results. */
Status exec(sqlite3* db, const std::string& sql);

class Statement {
 public:
  Statement() = default;
  Statement(sqlite3* db, const char* sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  bool valid() const { return stmt_ != nullptr; }
  int prepareError() const { return prepare_rc_; }
  void reset();  // reset and clear bindings, ready for the next use
  void bind(int index, int64_t value);
  void bind(int index, double value);
  void bind(int index, const std::string& value);
  void bindBlob(int index, const std::vector<uint8_t>& value);
  void bindNull(int index);
  /** SQLITE_ROW, SQLITE_DONE or an error code. */
  int step();
  int64_t columnInt(int col) const;
  double columnDouble(int col) const;
  std::string columnText(int col) const;
  std::vector<uint8_t> columnBlob(int col) const;
  const void* columnBlobData(int col, int* bytes) const;
  bool columnIsNull(int col) const;

 private:
  sqlite3_stmt* stmt_ = nullptr;
  int prepare_rc_ = SQLITE_OK;
};

/** Runs a statement to completion; kIoError etc. with context on failure. */
Status run(sqlite3* db, Statement* stmt, const char* context);

}  // namespace sqlite
}  // namespace core
}  // namespace splam_mm
