#include <gtest/gtest.h>
#include <ros/serialization.h>

#include <cmath>
#include <cstring>

#include "splam_mm/bridge/msg_conversions.h"
#include "splam_mm/core/laser/scan_filter.h"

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

TEST(MsgConversions, HugeFiniteRangesAreClampedToThePhysicalLimit) {
  sensor_msgs::LaserScan scan;
  scan.angle_min = 0.f;
  scan.angle_increment = 0.01f;
  scan.range_min = 0.1f;
  scan.range_max = 1e21f;  // as declared by the faulty driver
  scan.ranges = {1e20f, 2.0f, 1e20f, 3.0f, 99.0f};
  size_t invalid = 0;
  const core::LaserScan2D s = fromMsg(scan, core::Pose2D(), &invalid);
  EXPECT_EQ(invalid, 2u);
  ASSERT_EQ(s.points.size(), 3u);  // 2 m, 3 m and 99 m (below the 100 m limit)
  EXPECT_FLOAT_EQ(s.max_range, core::kMaxLaserRange);
  for (const auto& p : s.points) EXPECT_LT(p.norm(), 100.f);
}

TEST(MsgConversions, InfiniteRangesBadAnglesAndEmptyScansGiveNoPoints) {
  sensor_msgs::LaserScan scan;
  scan.angle_min = 0.f;
  scan.angle_increment = 0.1f;
  scan.range_min = 0.1f;
  scan.range_max = 4.0f;
  scan.ranges = {INFINITY, -INFINITY, 1.0f};
  size_t invalid = 0;
  core::LaserScan2D s = fromMsg(scan, core::Pose2D(), &invalid);
  EXPECT_EQ(invalid, 2u);
  ASSERT_EQ(s.points.size(), 1u);
  EXPECT_NEAR(s.points[0].x(), std::cos(0.2), 1e-6);  // the third beam, at 0.2 rad
  EXPECT_NEAR(s.points[0].y(), std::sin(0.2), 1e-6);
  scan.angle_increment = std::nanf("");
  s = fromMsg(scan, core::Pose2D(), &invalid);
  EXPECT_TRUE(s.empty());
  EXPECT_EQ(invalid, 3u);
  scan.angle_increment = 0.1f;
  scan.ranges.clear();
  s = fromMsg(scan, core::Pose2D(), &invalid);
  EXPECT_TRUE(s.empty());
  EXPECT_EQ(invalid, 0u);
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

namespace splam_mm {
namespace bridge {
namespace {

TEST(MsgConversions, ColourImagesBecomeBgrAndBadEncodingsAreRefused) {
  sensor_msgs::Image msg;
  msg.width = 2;
  msg.height = 1;
  msg.encoding = "rgb8";
  msg.step = 8;  // padded rows
  msg.data = {10, 20, 30, 40, 50, 60, 0, 0};
  core::ImageU8 img;
  ASSERT_TRUE(fromMsg(msg, &img).ok());
  EXPECT_EQ(img.channels, 3);
  EXPECT_EQ(img.data, (std::vector<uint8_t>{30, 20, 10, 60, 50, 40}));
  msg.encoding = "yuv422";
  EXPECT_EQ(fromMsg(msg, &img).code(), core::StatusCode::kInvalidArgument);
  msg.encoding = "rgb8";
  msg.data.resize(3);
  EXPECT_FALSE(fromMsg(msg, &img).ok());
}

TEST(MsgConversions, DepthInMillimetresOrMetres) {
  sensor_msgs::Image msg;
  msg.width = 2;
  msg.height = 1;
  msg.encoding = "16UC1";
  msg.step = 4;
  msg.data = {0xE8, 0x03, 0x00, 0x00};  // 1000 mm, 0 (unknown); little-endian
  core::DepthImage d;
  ASSERT_TRUE(depthFromMsg(msg, &d).ok());
  EXPECT_FLOAT_EQ(d.meters[0], 1.0f);
  EXPECT_FLOAT_EQ(d.meters[1], 0.0f);
  msg.encoding = "32FC1";
  msg.step = 8;
  const float v[2] = {2.5f, std::nanf("")};
  msg.data.resize(8);
  std::memcpy(msg.data.data(), v, 8);
  ASSERT_TRUE(depthFromMsg(msg, &d).ok());
  EXPECT_FLOAT_EQ(d.meters[0], 2.5f);
  EXPECT_FLOAT_EQ(d.meters[1], 0.0f);  // NaN: unknown
  sensor_msgs::CameraInfo info;
  core::CameraModel cam;
  EXPECT_FALSE(fromMsg(info, core::Rigid3(), &cam).ok());  // missing intrinsics
  info.K = {525, 0, 319.5, 0, 525, 239.5, 0, 0, 1};
  info.width = 640;
  info.height = 480;
  ASSERT_TRUE(fromMsg(info, core::Rigid3(), &cam).ok());
  EXPECT_DOUBLE_EQ(cam.cy, 239.5);
}

// fuzz_ros_frame's finding: a 46-byte sensor_msgs/Image (1 row of 0x55555556 rgb8 pixels, step
// 2, 2 bytes of data), as serialized on the wire. Its row size 3 x 0x55555556 wrapped to 2 in 32
// bits, the size check passed and the conversion allocated 4 GB, then read past the 2 bytes.
TEST(MsgConversions, ImageSizesWhoseRowBytesWrapIn32BitsAreRefused) {
  std::vector<uint8_t> wire = {
      0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,  // header: seq, stamp
      3, 0, 0, 0, 'c', 'a', 'm',           // frame_id
      1, 0, 0, 0, 0x56, 0x55, 0x55, 0x55,  // height 1, width 0x55555556
      4, 0, 0, 0, 'r', 'g', 'b', '8',      // encoding
      0, 2, 0, 0, 0,                       // is_bigendian, step 2
      2, 0, 0, 0, 1, 2};                   // data
  sensor_msgs::Image msg;
  ros::serialization::IStream stream(wire.data(), static_cast<uint32_t>(wire.size()));
  ros::serialization::deserialize(stream, msg);
  ASSERT_EQ(msg.width, 0x55555556u);
  ASSERT_EQ(msg.data.size(), 2u);
  core::ImageU8 img;
  EXPECT_EQ(fromMsg(msg, &img).code(), core::StatusCode::kInvalidArgument);
  EXPECT_TRUE(img.data.empty());
  msg.encoding = "rgba8";  // 4 x 0x40000000 wraps to 0
  msg.width = 0x40000000;
  msg.step = 1;
  EXPECT_EQ(fromMsg(msg, &img).code(), core::StatusCode::kInvalidArgument);
  msg.encoding = "mono8";  // wider than an int, no row: refused, not a negative width
  msg.width = 0x80000000u;
  msg.step = 0x80000000u;
  msg.height = 0;
  EXPECT_EQ(fromMsg(msg, &img).code(), core::StatusCode::kInvalidArgument);
  msg.encoding = "32FC1";
  core::DepthImage depth;
  EXPECT_EQ(depthFromMsg(msg, &depth).code(), core::StatusCode::kInvalidArgument);
  // The same sizes that do fit still convert: 2 x 1 rgba8 with a padded row.
  msg.encoding = "rgba8";
  msg.width = 2;
  msg.height = 1;
  msg.step = 12;
  msg.data = {1, 2, 3, 4, 5, 6, 7, 8, 0, 0, 0, 0};
  ASSERT_TRUE(fromMsg(msg, &img).ok());
  EXPECT_EQ(img.data, (std::vector<uint8_t>{3, 2, 1, 7, 6, 5}));
}

}  // namespace
}  // namespace bridge
}  // namespace splam_mm
