// Issue 17 item 5: a directory given where a log is expected (`--mines DIR`) read as an empty log
// (0 frames, exit 0); the readers now refuse it naming the path.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "splam_mm/core/common/input_file.h"
#include "splam_mm/core/laser/carmen_log.h"
#include "splam_mm/core/laser/mines_log.h"

using namespace splam_mm::core;

namespace {

/** A fresh empty folder under /tmp, removed on destruction. */
struct TempDir {
  TempDir() {
    char tmpl[] = "/tmp/splam_test_dir_XXXXXX";
    path = ::mkdtemp(tmpl);
  }
  ~TempDir() { ::rmdir(path.c_str()); }
  std::string path;
};

}  // namespace

TEST(InputFiles, MinesLogOnADirectoryIsAnErrorNamingThePath) {
  TempDir dir;
  std::vector<MinesRecord> records;
  const Status s = readMinesLog(dir.path, MinesKinematics(), &records);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "Mines log '" + dir.path + "' is a directory, not a file");
  EXPECT_TRUE(records.empty());
}

TEST(InputFiles, CarmenLogOnADirectoryIsAnErrorNamingThePath) {
  TempDir dir;
  std::vector<CarmenScan> scans;
  const Status s = readCarmenLog(dir.path, &scans);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "CARMEN log '" + dir.path + "' is a directory, not a file");
}

TEST(InputFiles, MissingFileIsNotFoundAndARegularFileOrAPipeIsAccepted) {
  EXPECT_EQ(checkInputFile("/nonexistent_splam/x.log", "log").code(), StatusCode::kNotFound);
  EXPECT_EQ(checkInputFile("/nonexistent_splam/x.log", "log").message(),
            "log '/nonexistent_splam/x.log' does not exist");
  EXPECT_TRUE(
      checkInputFile(std::string(SPLAM_DATA_DIR) + "/urg04lx_mines/exp1.dat", "Mines log").ok());
  EXPECT_TRUE(checkInputFile("/dev/null", "log").ok());
  std::vector<MinesRecord> records;
  EXPECT_EQ(readMinesLog("/nonexistent_splam/x.dat", MinesKinematics(), &records).code(),
            StatusCode::kNotFound);
}
