// Read-only opens of SqliteStore (issue 17 item 5): a cleanly closed database is readable from a
// read-only folder or file, nothing is left beside it, and a file that is not ours is named so.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <iterator>

#include "splam_mm/core/memory/sqlite_store.h"
#include "test_helpers.h"

namespace splam_mm {
namespace core {
namespace {

bool exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

std::string contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/** A fresh folder under /tmp (mode 0755) holding `db.db`; restores the mode and removes it all. */
class TempFolder {
 public:
  TempFolder() {
    char tmpl[] = "/tmp/splam_test_ro_XXXXXX";
    dir_ = ::mkdtemp(tmpl);
    ::chmod(dir_.c_str(), 0755);
  }
  ~TempFolder() {
    ::chmod(dir_.c_str(), 0755);
    for (const char* suffix : {"", "-wal", "-shm", "-journal"})
      std::remove((db() + suffix).c_str());
    ::rmdir(dir_.c_str());
  }
  const std::string& dir() const { return dir_; }
  std::string db() const { return dir_ + "/db.db"; }

 private:
  std::string dir_;
};

/** Writes two nodes and a link with a regular (writable) store, then closes it. */
void writeSmallDatabase(const std::string& path) {
  Status s;
  auto store = SqliteStore::open(path, {}, &s);
  ASSERT_TRUE(store) << s.toString();
  Node a = test::makeNode(0, 0, 0), b = test::makeNode(1, 0, 0);
  a.id = 1;
  b.id = 2;
  a.map_id = b.map_id = 1;
  WriteBatch batch;
  batch.new_nodes = {&a, &b};
  batch.added_links = {
      Link(1, 2, LinkType::kNeighbor, Pose2D(1, 0, 0), Eigen::Matrix3d::Identity())};
  batch.new_maps = {{1, 0.0}};
  ASSERT_TRUE(store->commit(batch).ok());
}

/** What splam_export reads first: 0 when the read-only store opens immutable and holds the graph.
 */
int readBack(const std::string& path) {
  SqliteStoreOptions ro;
  ro.read_only = true;
  Status s;
  auto store = SqliteStore::open(path, ro, &s);
  if (!store) {
    std::fprintf(stderr, "open: %s\n", s.toString().c_str());
    return 2;
  }
  if (!store->immutable()) return 3;
  GraphSnapshot g;
  StoreSummary sum;
  if (!store->loadGraph(&g).ok() || !store->summary(&sum).ok()) return 4;
  if (g.nodes.size() != 2 || g.links.size() != 1 || sum.nodes != 2) return 5;
  return 0;
}

/** readBack as user nobody (uid/gid 65534) in a child: root ignores the folder's mode. Returns
 *  the child's exit code; 10 when nobody could still write the folder (no test possible). */
int readBackAsNobody(const std::string& path, const std::string& dir) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(11);
    if (::access(dir.c_str(), W_OK) == 0) ::_exit(10);
    ::_exit(readBack(path));
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 100;
}

TEST(SqliteStoreReadOnly, CleanlyClosedDatabaseInAReadOnlyFolderIsReadAndNothingIsLeft) {
  TempFolder tmp;
  writeSmallDatabase(tmp.db());
  ASSERT_FALSE(exists(tmp.db() + "-wal"));  // the writer's clean close removed its WAL files
  ASSERT_FALSE(exists(tmp.db() + "-shm"));
  const std::string before = contents(tmp.db());
  ASSERT_EQ(::chmod(tmp.dir().c_str(), 0555), 0);
  if (::geteuid() == 0) {
    // Root writes anyway: check the read-only folder as nobody, then the open mode as root.
    EXPECT_EQ(readBackAsNobody(tmp.db(), tmp.dir()), 0);
  }
  EXPECT_EQ(readBack(tmp.db()), 0);
  EXPECT_FALSE(exists(tmp.db() + "-wal"));
  EXPECT_FALSE(exists(tmp.db() + "-shm"));
  EXPECT_EQ(contents(tmp.db()), before);
}

TEST(SqliteStoreReadOnly, ReadOnlyFileInAWritableFolderIsReadAndNothingIsLeft) {
  TempFolder tmp;
  writeSmallDatabase(tmp.db());
  ASSERT_EQ(::chmod(tmp.db().c_str(), 0444), 0);
  if (::geteuid() == 0) {
    ASSERT_EQ(::chmod(tmp.dir().c_str(), 0777), 0);  // nobody may create files beside it
    const pid_t pid = ::fork();
    if (pid == 0) {
      if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(11);
      if (::access(tmp.db().c_str(), W_OK) == 0) ::_exit(10);
      ::_exit(readBack(tmp.db()));
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  }
  EXPECT_EQ(readBack(tmp.db()), 0);
  EXPECT_FALSE(exists(tmp.db() + "-wal"));
  EXPECT_FALSE(exists(tmp.db() + "-shm"));
}

TEST(SqliteStoreReadOnly, DatabaseWithAWriterAttachedIsReadThroughItsWal) {
  TempFolder tmp;
  Status s;
  auto writer = SqliteStore::open(tmp.db(), {}, &s);
  ASSERT_TRUE(writer) << s.toString();
  Node a = test::makeNode(0, 0, 0);
  a.id = 1;
  WriteBatch batch;
  batch.new_nodes = {&a};
  ASSERT_TRUE(writer->commit(batch).ok());
  ASSERT_TRUE(exists(tmp.db() + "-wal"));
  SqliteStoreOptions ro;
  ro.read_only = true;
  auto reader = SqliteStore::open(tmp.db(), ro, &s);
  ASSERT_TRUE(reader) << s.toString();
  EXPECT_FALSE(reader->immutable());  // the writer's committed WAL frames are seen
  StoreSummary sum;
  ASSERT_TRUE(reader->summary(&sum).ok());
  EXPECT_EQ(sum.nodes, 1);
}

/** A valid SQLite file with user_version 0 and none of our tables, written with plain SQLite. */
void writeForeign(const std::string& path, const char* sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
}

TEST(SqliteStoreReadOnly, SchemaZeroFileIsNotASplamDatabaseAndIsLeftUntouched) {
  // A writable open of a file without tables creates our schema in it (as in a new, empty file),
  // so that case is checked read-only only.
  const struct {
    const char* sql;
    const char* why;
    bool writable_refused;
  } cases[] = {{"CREATE TABLE customers(id INTEGER PRIMARY KEY, name TEXT); INSERT INTO customers "
                "VALUES (1, 'a');",
                "(an SQLite database of another application)", true},
               {"CREATE TABLE t(a); DROP TABLE t;", "(an SQLite database without tables)", false}};
  for (const auto& c : cases) {
    TempFolder tmp;
    writeForeign(tmp.db(), c.sql);
    const std::string before = contents(tmp.db());
    struct stat st0;
    ASSERT_EQ(::stat(tmp.db().c_str(), &st0), 0);
    ::usleep(20000);  // a write now would show in the mtime
    for (bool read_only : {true, false}) {
      if (!read_only && !c.writable_refused) continue;
      SqliteStoreOptions o;
      o.read_only = read_only;
      Status s;
      EXPECT_FALSE(SqliteStore::open(tmp.db(), o, &s));
      EXPECT_EQ(s.code(), StatusCode::kCorrupt) << s.toString();
      EXPECT_NE(s.message().find("' is not a splam_mm database " + std::string(c.why)),
                std::string::npos)
          << s.message();
    }
    int version = -1;
    const Status p = SqliteStore::probe(tmp.db(), &version);
    EXPECT_NE(p.message().find("is not a splam_mm database"), std::string::npos) << p.message();
    struct stat st1;
    ASSERT_EQ(::stat(tmp.db().c_str(), &st1), 0);
    EXPECT_EQ(contents(tmp.db()), before);
    EXPECT_EQ(st1.st_mtim.tv_sec, st0.st_mtim.tv_sec);
    EXPECT_EQ(st1.st_mtim.tv_nsec, st0.st_mtim.tv_nsec);
    EXPECT_FALSE(exists(tmp.db() + "-wal"));
    EXPECT_FALSE(exists(tmp.db() + "-shm"));
    EXPECT_FALSE(exists(tmp.db() + "-journal"));
  }
}

/** Overwrites the b-tree page header of `table`'s root page (its type byte becomes invalid). */
void damageRootPage(const std::string& path, const char* table) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  const std::string sql = std::string("SELECT rootpage, (SELECT page_size FROM pragma_page_size) FROM sqlite_master "
                                      "WHERE name = '") + table + "'";
  ASSERT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  const long page = sqlite3_column_int64(st, 0), size = sqlite3_column_int64(st, 1);
  sqlite3_finalize(st);
  sqlite3_close(db);
  ASSERT_GT(page, 1);
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp((page - 1) * size);
  f.write("\x00\xff\xff\xff\xff\xff\xff\xff", 8);
}

// Issue 17: a file whose statistics (or sensor data) pages were damaged passed every check of the
// open, which reads neither table; splam_replay --db then continued it, splam_export read it (exit 0).
TEST(SqliteStoreReadOnly, DamagedPagesAreRefusedByEveryOpenAndLeftUntouched) {
  TempFolder tmp;
  writeSmallDatabase(tmp.db());
  damageRootPage(tmp.db(), "statistics");
  const std::string before = contents(tmp.db());
  for (bool read_only : {true, false}) {
    SqliteStoreOptions o;
    o.read_only = read_only;
    Status s;
    EXPECT_FALSE(SqliteStore::open(tmp.db(), o, &s)) << "read_only " << read_only;
    EXPECT_EQ(s.code(), StatusCode::kCorrupt) << s.toString();
    EXPECT_NE(s.message().find("' is damaged (PRAGMA quick_check: "), std::string::npos) << s.message();
  }
  EXPECT_EQ(contents(tmp.db()), before);
  EXPECT_FALSE(exists(tmp.db() + "-wal"));
  EXPECT_FALSE(exists(tmp.db() + "-shm"));
}

}  // namespace
}  // namespace core
}  // namespace splam_mm
