#include "sqlite_util.h"

namespace splam_mm {
namespace core {
namespace sqlite {

Status toStatus(sqlite3* db, int rc, const std::string& context) {
  if (rc == SQLITE_OK || rc == SQLITE_DONE || rc == SQLITE_ROW) return Status::Ok();
  const std::string what = context + ": " + (db ? sqlite3_errmsg(db) : sqlite3_errstr(rc));
  switch (rc & 0xff) {
    case SQLITE_NOTADB:
    case SQLITE_CORRUPT:
      return Status(StatusCode::kCorrupt, what);
    case SQLITE_FULL:
      return Status(StatusCode::kIoError, what + " (disk full)");
    case SQLITE_READONLY:
      return Status(StatusCode::kIoError, what + " (read-only)");
    case SQLITE_CANTOPEN:
    case SQLITE_IOERR:
    case SQLITE_PERM:
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return Status(StatusCode::kIoError, what);
    case SQLITE_CONSTRAINT:
    case SQLITE_MISMATCH:
    case SQLITE_RANGE:
      return Status(StatusCode::kInvalidArgument, what);
    default:
      return Status(StatusCode::kInternal, what);
  }
}

Status exec(sqlite3* db, const std::string& sql) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
  if (err) sqlite3_free(err);
  return toStatus(db, rc, "executing \"" + sql.substr(0, 60) + "\"");
}

Statement::Statement(sqlite3* db, const char* sql) {
  prepare_rc_ = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr);
  if (prepare_rc_ != SQLITE_OK) {
    sqlite3_finalize(stmt_);
    stmt_ = nullptr;
  }
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

void Statement::bind(int i, int64_t v) { sqlite3_bind_int64(stmt_, i, v); }
void Statement::bind(int i, double v) { sqlite3_bind_double(stmt_, i, v); }
void Statement::bind(int i, const std::string& v) {
  sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
}
void Statement::bindBlob(int i, const std::vector<uint8_t>& v) {
  // A zero-length blob, not NULL, so that "empty" and "missing" stay distinct.
  sqlite3_bind_blob(stmt_, i, v.empty() ? "" : static_cast<const void*>(v.data()),
                    static_cast<int>(v.size()), SQLITE_STATIC);
}
void Statement::bindNull(int i) { sqlite3_bind_null(stmt_, i); }

int Statement::step() { return sqlite3_step(stmt_); }

int64_t Statement::columnInt(int c) const { return sqlite3_column_int64(stmt_, c); }
double Statement::columnDouble(int c) const { return sqlite3_column_double(stmt_, c); }
std::string Statement::columnText(int c) const {
  const unsigned char* t = sqlite3_column_text(stmt_, c);
  return t ? std::string(reinterpret_cast<const char*>(t), sqlite3_column_bytes(stmt_, c))
           : std::string();
}
std::vector<uint8_t> Statement::columnBlob(int c) const {
  int n = 0;
  const auto* p = static_cast<const uint8_t*>(columnBlobData(c, &n));
  return p ? std::vector<uint8_t>(p, p + n) : std::vector<uint8_t>();
}
const void* Statement::columnBlobData(int c, int* bytes) const {
  const void* p = sqlite3_column_blob(stmt_, c);
  *bytes = sqlite3_column_bytes(stmt_, c);
  return p;
}
bool Statement::columnIsNull(int c) const { return sqlite3_column_type(stmt_, c) == SQLITE_NULL; }

Status run(sqlite3* db, Statement* stmt, const char* context) {
  const int rc = stmt->step();
  const Status s = toStatus(db, rc, context);
  stmt->reset();
  return s;
}

}  // namespace sqlite
}  // namespace core
}  // namespace splam_mm
