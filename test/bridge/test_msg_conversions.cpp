#include <gtest/gtest.h>

#include <cmath>

#include "splam_mm/bridge/msg_conversions.h"

namespace splam_mm {
namespace bridge {
namespace {

TEST(MsgConversions, ScanToBaseFramePointsSkippingInvalidRanges) {
  sensor_msgs::LaserScan scan;
  scan.angle_min = -M_PI / 2;
  scan.angle_increment = M_PI / 2;
  scan.range_min = 0.1f;
  scan.range_max = 4.0f;
  scan.ranges = {1.0f, 2.0f, std::nanf(""), 0.05f, 4.0f};  // -90, 0, 90, 180, 270 deg
  size_t invalid = 0;
  // The laser 0.2 m ahead of the base, mounted upside down would flip y; here: rotated +90 deg.
  const core::LaserScan2D s = fromMsg(scan, core::Pose2D(0.2, 0.0, M_PI / 2), &invalid);
  EXPECT_EQ(invalid, 3u);
  ASSERT_EQ(s.points.size(), 2u);
  // Beam at -90 deg, 1 m: laser (0, -1) -> rotated +90: (1, 0) -> + (0.2, 0): (1.2, 0).
  EXPECT_NEAR(s.points[0].x(), 1.2, 1e-6);
  EXPECT_NEAR(s.points[0].y(), 0.0, 1e-6);
  // Beam at 0 deg, 2 m: laser (2, 0) -> (0, 2) -> (0.2, 2).
  EXPECT_NEAR(s.points[1].x(), 0.2, 1e-6);
  EXPECT_NEAR(s.points[1].y(), 2.0, 1e-6);
  EXPECT_FLOAT_EQ(s.max_range, 4.0f);
}

TEST(MsgConversions, GridAndTransforms) {
  core::OccupancyGrid g;
  g.resolution = 0.05;
  g.origin_x = -1.0;
  g.origin_y = 2.0;
  g.width = 2;
  g.height = 1;
  g.cells = {core::OccupancyGrid::kOccupied, core::OccupancyGrid::kUnknown};
  nav_msgs::OccupancyGrid msg;
  toMsg(g, &msg);
  EXPECT_EQ(msg.info.width, 2u);
  EXPECT_DOUBLE_EQ(msg.info.origin.position.y, 2.0);
  EXPECT_EQ(msg.data[0], 100);
  EXPECT_EQ(msg.data[1], -1);
  const core::Pose2D p(1.0, -2.0, 2.5);
  const geometry_msgs::Transform t = toTransform(p);
  EXPECT_NEAR(std::hypot(t.rotation.z, t.rotation.w), 1.0, 1e-12);
  const core::Pose2D back = fromTransform(t);
  EXPECT_NEAR(back.x, 1.0, 1e-12);
  EXPECT_NEAR(back.theta, 2.5, 1e-12);
}

}  // namespace
}  // namespace bridge
}  // namespace splam_mm
