#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "splam_mm/core/laser/carmen_log.h"

using namespace splam_mm::core;

namespace {
const std::string kAces = std::string(SPLAM_DATA_DIR) + "/carmen/aces-corrected.log.gz";

std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST(CarmenLog, ReadsTheAcesLog) {
  std::vector<CarmenScan> scans;
  ASSERT_TRUE(readCarmenLog(kAces, &scans).ok());
  // `zcat aces-corrected.log.gz | grep -c ^FLASER` = 440; the comment line naming FLASER is skipped.
  ASSERT_EQ(scans.size(), 440u);
  const CarmenScan& s = scans[0];
  ASSERT_EQ(s.ranges.size(), 180u);
  EXPECT_FLOAT_EQ(s.ranges[0], 6.66f);
  EXPECT_NEAR(s.pose.x, 0.89706, 1e-9);
  EXPECT_NEAR(s.pose.y, -0.180771, 1e-9);
  EXPECT_NEAR(s.pose.theta, -0.454003, 1e-9);
  EXPECT_NEAR(s.stamp, 21.0199, 1e-9);
  EXPECT_NEAR(s.angle_min, -M_PI / 2, 1e-12);
  EXPECT_NEAR(s.angle_increment, M_PI / 180, 1e-12);
  // Scan 40 as printed by awk on the raw file.
  EXPECT_NEAR(scans[40].pose.x, 20.273, 1e-9);
  EXPECT_NEAR(scans[40].pose.y, -0.287056, 1e-9);
}

TEST(CarmenLog, ParsesFlaserGeometry) {
  // 181 readings cover -90..+90 deg in 1 deg steps: reading 0 is on the right (-y), 90 straight
  // ahead (+x), 180 on the left (+y).
  std::string line = "FLASER 181";
  for (int i = 0; i < 181; ++i) line += (i == 0 || i == 90 || i == 180) ? " 2.0" : " 81.91";
  line += " 1 2 0.5 1 2 0.5 12.5 host 12.6";
  CarmenScan s;
  ASSERT_TRUE(parseCarmenLine(line, 7, &s).ok());
  const LaserScan2D scan = toLaserScan(s);
  ASSERT_EQ(scan.points.size(), 3u);  // 81.91 "no return" readings dropped
  EXPECT_NEAR(scan.points[0].x(), 0.0, 1e-5);
  EXPECT_NEAR(scan.points[0].y(), -2.0, 1e-5);
  EXPECT_NEAR(scan.points[1].x(), 2.0, 1e-5);
  EXPECT_NEAR(scan.points[1].y(), 0.0, 1e-5);
  EXPECT_NEAR(scan.points[2].y(), 2.0, 1e-5);
  EXPECT_NEAR(s.pose.theta, 0.5, 1e-12);
}

TEST(CarmenLog, ParsesRobotLaser1) {
  // start -pi/2, fov pi, resolution pi/2: 3 readings at -90, 0, +90 deg; 0 remissions.
  const std::string line =
      "ROBOTLASER1 0 -1.5707963 3.1415926 1.5707963 8.0 0.01 0 3 1.0 2.0 9.0 0 "
      "0.1 0.2 0.3 0.0 0.0 0.3 0 0 0 0 0 55.5 host 55.6";
  CarmenScan s;
  ASSERT_TRUE(parseCarmenLine(line, 1, &s).ok());
  EXPECT_NEAR(s.pose.x, 0.1, 1e-12);
  EXPECT_NEAR(s.odom.theta, 0.3, 1e-12);
  EXPECT_NEAR(s.stamp, 55.5, 1e-12);
  const LaserScan2D scan = toLaserScan(s);
  ASSERT_EQ(scan.points.size(), 2u);  // 9.0 is beyond the 8 m maximum range of the line
  EXPECT_NEAR(scan.points[1].x(), 2.0, 1e-5);
}

TEST(CarmenLog, MalformedLineIsAnErrorWithItsLineNumber) {
  const std::string path = writeTemp("bad.log",
      "# comment\nODOM 0 0 0 0 0 0 1 h 1\nFLASER 3 1.0 1.0 0 0 0 0 0 0 1 h 1\nFLASER 3 1 2 x 0 0 0 0 0 0 1 h 1\n");
  std::vector<CarmenScan> scans;
  const Status st = readCarmenLog(path, &scans);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kCorrupt);
  EXPECT_NE(st.message().find("line 3"), std::string::npos) << st.message();
  std::remove(path.c_str());
}

TEST(CarmenLog, KeepsTheOdomLinesBeforeEachScan) {
  const std::string path = writeTemp("odom.log",
      "ODOM 1 2 0.1 0 0 0 1 h 1\nODOM 1.5 2 0.1 0 0 0 1.1 h 1.1\n"
      "FLASER 3 1 1 1 2 2 0.2 2 2 0.2 1.2 h 1.2\n"
      "ODOM 2.5 2 0.2 0.1 0 0 1.3 h 1.3\n"
      "FLASER 3 1 1 1 3 2 0.3 3 2 0.3 1.4 h 1.4\n"
      "FLASER 3 1 1 1 4 2 0.3 4 2 0.3 1.5 h 1.5\n"
      "ODOM 9 9 9 0 0 0 1.6 h 1.6\n");
  std::vector<CarmenScan> scans;
  ASSERT_TRUE(readCarmenLog(path, &scans).ok());
  ASSERT_EQ(scans.size(), 3u);
  ASSERT_EQ(scans[0].odom_before.size(), 2u);
  EXPECT_DOUBLE_EQ(scans[0].odom_before[0].x, 1.0);
  EXPECT_DOUBLE_EQ(scans[0].odom_before[1].x, 1.5);
  EXPECT_NEAR(scans[0].odom_before[1].theta, 0.1, 1e-12);
  ASSERT_EQ(scans[1].odom_before.size(), 1u);
  EXPECT_DOUBLE_EQ(scans[1].odom_before[0].x, 2.5);
  EXPECT_NEAR(scans[1].odom_before[0].theta, 0.2, 1e-12);
  EXPECT_TRUE(scans[2].odom_before.empty());  // and the ODOM line after the last scan is dropped
  std::remove(path.c_str());
}

TEST(CarmenLog, ReadsTheAcesOdometryStream) {
  std::vector<CarmenScan> scans;
  ASSERT_TRUE(readCarmenLog(kAces, &scans).ok());
  size_t n = 0;
  for (const CarmenScan& s : scans) n += s.odom_before.size();
  // awk '$1=="ODOM"{c++} $1=="FLASER"{n=c} END{print n, c}': 7625 of the 7814 ODOM lines come before
  // the last FLASER line; 7 lie between the first two scans, the first of them at the first scan's pose.
  EXPECT_EQ(n, 7625u);
  ASSERT_EQ(scans[1].odom_before.size(), 7u);
  EXPECT_NEAR(scans[1].odom_before[0].x, 0.89706, 1e-9);
  EXPECT_NEAR(scans[1].odom_before[0].theta, -0.454003, 1e-9);
}

TEST(CarmenLog, MalformedOdomLineIsAnErrorWithItsLineNumber) {
  const std::string path = writeTemp("bad_odom.log",
      "FLASER 3 1 1 1 2 2 0.2 2 2 0.2 1.2 h 1.2\nODOM 1 2 0 0 0 0 1 h 1\nODOM 1 y 0 0 0 0 1 h 1\n");
  std::vector<CarmenScan> scans;
  const Status st = readCarmenLog(path, &scans);
  EXPECT_EQ(st.code(), StatusCode::kCorrupt);
  EXPECT_NE(st.message().find("line 3"), std::string::npos) << st.message();
  Pose2D p;
  EXPECT_EQ(parseCarmenOdom("ODOM 1 2 nan 0 0 0 1 h 1", 1, &p).code(), StatusCode::kCorrupt);
  EXPECT_EQ(parseCarmenOdom("FLASER 1 1.0 0 0 0 0 0 0 1 h 1", 1, &p).code(), StatusCode::kNotFound);
  ASSERT_TRUE(parseCarmenOdom("ODOM 1 2 0.5 0 0 0 1 h 1", 1, &p).ok());
  EXPECT_DOUBLE_EQ(p.y, 2.0);
  EXPECT_NEAR(p.theta, 0.5, 1e-12);
  std::remove(path.c_str());
}

TEST(CarmenLog, NonFinitePoseIsRejectedAndMissingFileIsNotFound) {
  CarmenScan s;
  EXPECT_FALSE(parseCarmenLine("FLASER 1 1.0 nan 0 0 0 0 0 1 h 1", 1, &s).ok());
  std::vector<CarmenScan> scans;
  EXPECT_EQ(readCarmenLog("/nonexistent/file.log", &scans).code(), StatusCode::kNotFound);
  CarmenScan other;
  EXPECT_EQ(parseCarmenLine("ODOM 1 2 3", 1, &other).code(), StatusCode::kNotFound);
}

TEST(CarmenLog, WrittenLogReadsBackToTheSameScans) {
  std::vector<CarmenScan> scans;
  ASSERT_TRUE(readCarmenLog(kAces, &scans, {20}).ok());
  ASSERT_EQ(scans.size(), 20u);
  // Replace the poses as splam_replay --write-noisy-log does, and add a ROBOTLASER1-shaped scan.
  for (size_t i = 0; i < scans.size(); ++i) {
    scans[i].pose = scans[i].odom = Pose2D(0.1 * i + 1.0 / 3.0, -0.2 * i, 0.01 * i - M_PI / 7);
  }
  CarmenScan r;
  ASSERT_TRUE(parseCarmenLine("ROBOTLASER1 0 -2.0943951 4.1887902 0.0061359 5.6 0.01 0 3 1.0 2.0 "
                              "9.0 0 0.1 0.2 0.3 0.0 0.0 0.3 0 0 0 0 0 55.5 host 55.6", 7, &r).ok());
  scans.push_back(r);
  const std::string path = ::testing::TempDir() + "splam_written.log";
  ASSERT_TRUE(writeCarmenLog(path, scans).ok());
  std::vector<CarmenScan> back;
  ASSERT_TRUE(readCarmenLog(path, &back).ok());
  ASSERT_EQ(back.size(), scans.size());
  for (size_t i = 0; i < scans.size(); ++i) {
    EXPECT_EQ(back[i].ranges, scans[i].ranges) << i;
    EXPECT_EQ(back[i].angle_min, scans[i].angle_min) << i;
    EXPECT_EQ(back[i].angle_increment, scans[i].angle_increment) << i;
    EXPECT_EQ(back[i].max_range, scans[i].max_range) << i;
    EXPECT_EQ(back[i].pose.x, scans[i].pose.x) << i;
    EXPECT_EQ(back[i].odom.theta, scans[i].odom.theta) << i;
    EXPECT_EQ(back[i].stamp, scans[i].stamp) << i;
    EXPECT_TRUE(back[i].odom_before.empty());
  }
  EXPECT_FALSE(writeCarmenLog("/nonexistent_dir/x.log", scans).ok());
  std::remove(path.c_str());
}

TEST(CarmenLog, AWrongReadingCountANonFiniteStampAndAbsurdPosesAreErrors) {
  // 5 ranges but a count of 3: two ranges would be read as pose fields.
  CarmenScan s;
  Status st = parseCarmenLine("FLASER 3 1.0 2.0 3.0 4.0 5.0 1 2 0.5 1 2 0.5 12.5 host 12.6", 9, &s);
  EXPECT_EQ(st.code(), StatusCode::kCorrupt);
  EXPECT_NE(st.message().find("line 9"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("reading count"), std::string::npos) << st.message();
  EXPECT_TRUE(parseCarmenLine("FLASER 5 1.0 2.0 3.0 4.0 5.0 1 2 0.5 1 2 0.5 12.5 host 12.6", 9, &s).ok());
  EXPECT_EQ(parseCarmenLine("FLASER 3 1.0 2.0 3.0 1 2 0.5 1 2 0.5 nan host 12.6", 4, &s).code(), StatusCode::kCorrupt);
  EXPECT_EQ(parseCarmenLine("FLASER 3 1.0 2.0 3.0 1 2 0.5 1 2 0.5 inf host 12.6", 4, &s).code(), StatusCode::kCorrupt);
  EXPECT_EQ(parseCarmenLine("FLASER 3 1.0 2.0 3.0 1 2 0.5 1e300 2 0.5 12.5 host 12.6", 4, &s).code(), StatusCode::kCorrupt);
  Pose2D odom;
  EXPECT_EQ(parseCarmenOdom("ODOM 1e300 0 0 0 0 0 12.5 host 12.6", 3, &odom).code(), StatusCode::kCorrupt);
}
