// The offline tools' --db (src/tools/output_database.h) and SqliteStore::probe: nothing that is not a
// splam_mm database is ever removed or written; a splam_mm database is continued or, on request,
// replaced.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include <fstream>

#include "../../../src/tools/output_database.h"
#include "splam_mm/core/memory/memory.h"
#include "test_helpers.h"

namespace splam_mm {
namespace core {
namespace {

using test::TempDb;

bool exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

std::string contents(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void makeSplamDb(const std::string& path, int nodes) {
  Status s;
  std::shared_ptr<SqliteStore> store(SqliteStore::open(path, {}, &s).release());
  ASSERT_TRUE(store) << s.toString();
  Memory memory(MemoryConfig(), store);
  ASSERT_TRUE(memory.init(0.0).ok());
  for (int i = 1; i <= nodes; ++i) {
    ASSERT_TRUE(memory.addNode(test::makeNode(i, 0, 0)).added);
    ASSERT_TRUE(memory.endIteration(0.0).store_status.ok());
  }
}

TEST(OutputDatabase, AnotherApplicationsDatabaseIsRefusedAndKept) {
  TempDb tmp("other");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(tmp.path().c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE customers(id INTEGER PRIMARY KEY, name TEXT);"
                             "INSERT INTO customers VALUES (1, 'ada')", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  const std::string before = contents(tmp.path());
  int version = -1;
  EXPECT_EQ(SqliteStore::probe(tmp.path(), &version).code(), StatusCode::kCorrupt);
  for (bool overwrite : {false, true}) {
    const Status s = tools::prepareOutputDatabase("test", tmp.path(), overwrite);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
    EXPECT_NE(s.message().find("another application"), std::string::npos) << s.message();
  }
  EXPECT_EQ(contents(tmp.path()), before);
}

TEST(OutputDatabase, NonDatabaseEmptyFileAndFolderAreRefusedAndKept) {
  TempDb garbage("garbage"), empty("empty");
  std::ofstream(garbage.path()) << "not a database at all, but somebody's notes\n";
  std::ofstream(empty.path()).close();
  for (const std::string& p : {garbage.path(), empty.path(), std::string("/tmp")}) {
    const std::string before = p == "/tmp" ? "" : contents(p);
    EXPECT_EQ(tools::prepareOutputDatabase("test", p, true).code(), StatusCode::kInvalidArgument) << p;
    if (p != "/tmp") EXPECT_EQ(contents(p), before) << p;
  }
}

TEST(OutputDatabase, MissingPathIsCreatedBySplamDbContinuedOrReplaced) {
  TempDb tmp("ours");
  EXPECT_TRUE(tools::prepareOutputDatabase("test", tmp.path(), false).ok());
  EXPECT_FALSE(exists(tmp.path()));  // nothing created before the open
  makeSplamDb(tmp.path(), 5);
  int version = 0;
  ASSERT_TRUE(SqliteStore::probe(tmp.path(), &version).ok());
  EXPECT_GT(version, 0);
  // Kept: the run continues it (its 5 nodes stay).
  ASSERT_TRUE(tools::prepareOutputDatabase("test", tmp.path(), false).ok());
  Status s;
  {
    auto store = SqliteStore::open(tmp.path(), {}, &s);
    ASSERT_TRUE(store);
    StoreSummary sum;
    ASSERT_TRUE(store->summary(&sum).ok());
    EXPECT_EQ(sum.nodes, 5);
  }
  // An evaluation that needs an empty map refuses it unless told to replace it.
  EXPECT_EQ(tools::prepareOutputDatabase("test", tmp.path(), false, true).code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(exists(tmp.path()));
  ASSERT_TRUE(tools::prepareOutputDatabase("test", tmp.path(), true, true).ok());
  EXPECT_FALSE(exists(tmp.path()));
  EXPECT_FALSE(exists(tmp.path() + "-wal"));
}

}  // namespace
}  // namespace core
}  // namespace splam_mm
