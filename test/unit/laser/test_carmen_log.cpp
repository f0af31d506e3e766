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

TEST(CarmenLog, NonFinitePoseIsRejectedAndMissingFileIsNotFound) {
  CarmenScan s;
  EXPECT_FALSE(parseCarmenLine("FLASER 1 1.0 nan 0 0 0 0 0 1 h 1", 1, &s).ok());
  std::vector<CarmenScan> scans;
  EXPECT_EQ(readCarmenLog("/nonexistent/file.log", &scans).code(), StatusCode::kNotFound);
  CarmenScan other;
  EXPECT_EQ(parseCarmenLine("ODOM 1 2 3", 1, &other).code(), StatusCode::kNotFound);
}
