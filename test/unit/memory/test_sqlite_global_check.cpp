// SqliteStore's GlobalCheckRecord (schema 5): the safety-check state of the global-map result
// stored at a session's end (issue 16).
#include <gtest/gtest.h>
#include <sqlite3.h>

#include "splam_mm/core/memory/sqlite_store.h"
#include "test_helpers.h"

namespace splam_mm {
namespace core {
namespace {

using test::TempDb;

std::unique_ptr<SqliteStore> openOk(const std::string& path, SqliteStoreOptions options = {}) {
  Status s;
  auto store = SqliteStore::open(path, options, &s);
  EXPECT_TRUE(s.ok()) << s.toString();
  return store;
}

void execSql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err), SQLITE_OK) << (err ? err : "");
  sqlite3_free(err);
  sqlite3_close(db);
}

// The global check's record: stored with a batch, replaced whole by the next one, kept across a
// reopen; a batch without it leaves it alone.
TEST(SqliteStore, TheGlobalCheckRecordIsReplacedWholeAndSurvivesAReopen) {
  TempDb tmp("global_check");
  auto store = openOk(tmp.path());
  ASSERT_TRUE(store);
  WriteBatch first;
  first.set_global_check = true;
  first.global_check.checked_through = 120;
  first.global_check.rejected = {LinkKey{120, 7, LinkType::kLoopClosure}, LinkKey{90, 12, LinkType::kProximity}};
  ASSERT_FALSE(first.empty());
  ASSERT_TRUE(store->commit(first).ok());
  WriteBatch second;
  second.set_global_check = true;
  second.global_check.checked_through = 300;
  second.global_check.rejected = {LinkKey{250, 40, LinkType::kVisualProximity}};
  ASSERT_TRUE(store->commit(second).ok());
  WriteBatch unrelated;
  unrelated.wm_left = {5};
  ASSERT_TRUE(store->commit(unrelated).ok());
  store.reset();
  store = openOk(tmp.path());
  GlobalCheckRecord r;
  bool found = false;
  ASSERT_TRUE(store->loadGlobalCheck(&r, &found).ok());
  ASSERT_TRUE(found);
  EXPECT_EQ(r.checked_through, 300);
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_TRUE(r.rejected[0] == (LinkKey{250, 40, LinkType::kVisualProximity}));
  // A stored type out of range is a clear error, not a cast.
  store.reset();
  execSql(tmp.path(), "INSERT INTO global_rejected_links VALUES (1, 2, 99);");
  store = openOk(tmp.path());
  const Status s = store->loadGlobalCheck(&r, &found);
  EXPECT_EQ(s.code(), StatusCode::kCorrupt) << s.toString();
}

// A version-4 file opened read-only (never migrated) has no global check: none, not an error.
TEST(SqliteStore, AReadOnlyVersion4FileHasNoGlobalCheck) {
  TempDb tmp("global_check_v4");
  { ASSERT_TRUE(openOk(tmp.path())); }
  execSql(tmp.path(), "DROP TABLE global_check; DROP TABLE global_rejected_links; PRAGMA user_version = 4;");
  SqliteStoreOptions ro;
  ro.read_only = true;
  auto store = openOk(tmp.path(), ro);
  ASSERT_TRUE(store);
  EXPECT_EQ(store->schemaVersion(), 4);
  GlobalCheckRecord r;
  bool found = true;
  EXPECT_TRUE(store->loadGlobalCheck(&r, &found).ok());
  EXPECT_FALSE(found);
}

}  // namespace
}  // namespace core
}  // namespace splam_mm
