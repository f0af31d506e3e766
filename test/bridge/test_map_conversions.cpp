#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "splam_mm/bridge/map_conversions.h"

namespace splam_mm {
namespace bridge {
namespace {

float floatAt(const sensor_msgs::PointCloud2& m, size_t point, size_t offset) {
  float v = 0.f;
  std::memcpy(&v, &m.data[point * m.point_step + offset], sizeof(v));
  return v;
}

uint32_t bitsAt(const sensor_msgs::PointCloud2& m, size_t point, size_t offset) {
  uint32_t v = 0;
  std::memcpy(&v, &m.data[point * m.point_step + offset], sizeof(v));
  return v;
}

void expectColor(const std_msgs::ColorRGBA& c, double r, double g, double b) {
  EXPECT_NEAR(c.r, r, 1e-6);
  EXPECT_NEAR(c.g, g, 1e-6);
  EXPECT_NEAR(c.b, b, 1e-6);
  EXPECT_FLOAT_EQ(c.a, 1.f);
}

TEST(MapConversions, GridToStampedOccupancyGridInTheMapFrame) {
  core::OccupancyGrid g;  // 3 x 2 cells of 0.05 m, corner at (-1, 2.5)
  g.resolution = 0.05;
  g.origin_x = -1.0, g.origin_y = 2.5;
  g.width = 3, g.height = 2;
  g.cells = {-1, 0, 100, 0, 0, -1};  // row 0 then row 1
  const nav_msgs::OccupancyGrid m = toGridMsg(g, "map", ros::Time(42.25));
  EXPECT_EQ(m.header.frame_id, "map");
  EXPECT_DOUBLE_EQ(m.header.stamp.toSec(), 42.25);
  EXPECT_DOUBLE_EQ(m.info.map_load_time.toSec(), 42.25);
  EXPECT_FLOAT_EQ(m.info.resolution, 0.05f);
  EXPECT_EQ(m.info.width, 3u);
  EXPECT_EQ(m.info.height, 2u);
  EXPECT_DOUBLE_EQ(m.info.origin.position.x, -1.0);
  EXPECT_DOUBLE_EQ(m.info.origin.position.y, 2.5);
  EXPECT_DOUBLE_EQ(m.info.origin.position.z, 0.0);
  EXPECT_DOUBLE_EQ(m.info.origin.orientation.w, 1.0);  // no rotation
  EXPECT_DOUBLE_EQ(m.info.origin.orientation.z, 0.0);
  const std::vector<int8_t> expected = {-1, 0, 100, 0, 0, -1};
  EXPECT_EQ(m.data, expected);
  // The map point (-0.875, 2.575), the centre of column 2, row 1 -> index 1 * width + 2 = 5.
  const int col = static_cast<int>(std::floor((-0.875 - m.info.origin.position.x) / m.info.resolution));
  const int row = static_cast<int>(std::floor((2.575 - m.info.origin.position.y) / m.info.resolution));
  EXPECT_EQ(col, 2);
  EXPECT_EQ(row, 1);
  EXPECT_EQ(m.data[static_cast<size_t>(row * static_cast<int>(m.info.width) + col)], g.at(2, 1));
}

TEST(MapConversions, ColoredCloudToPointCloud2) {
  core::ColoredCloud cloud(2);
  cloud[0].p = Eigen::Vector3f(1.f, 2.f, 3.f);
  cloud[0].r = 255, cloud[0].g = 0, cloud[0].b = 10;
  cloud[1].p = Eigen::Vector3f(-0.5f, 0.f, 4.25f);
  cloud[1].r = 1, cloud[1].g = 2, cloud[1].b = 3;
  sensor_msgs::PointCloud2 m;
  toMsg(cloud, &m);
  EXPECT_EQ(m.height, 1u);
  EXPECT_EQ(m.width, 2u);
  EXPECT_EQ(m.point_step, 16u);
  EXPECT_EQ(m.row_step, 32u);
  EXPECT_EQ(m.data.size(), 32u);
  EXPECT_FALSE(m.is_bigendian);
  EXPECT_TRUE(m.is_dense);
  ASSERT_EQ(m.fields.size(), 4u);
  const char* names[] = {"x", "y", "z", "rgb"};
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(m.fields[i].name, names[i]);
    EXPECT_EQ(m.fields[i].offset, 4 * i);
    EXPECT_EQ(m.fields[i].datatype, sensor_msgs::PointField::FLOAT32);
    EXPECT_EQ(m.fields[i].count, 1u);
  }
  EXPECT_FLOAT_EQ(floatAt(m, 0, 0), 1.f);
  EXPECT_FLOAT_EQ(floatAt(m, 0, 4), 2.f);
  EXPECT_FLOAT_EQ(floatAt(m, 0, 8), 3.f);
  EXPECT_EQ(bitsAt(m, 0, 12), 0x00FF000Au);
  EXPECT_FLOAT_EQ(floatAt(m, 1, 0), -0.5f);
  EXPECT_FLOAT_EQ(floatAt(m, 1, 4), 0.f);
  EXPECT_FLOAT_EQ(floatAt(m, 1, 8), 4.25f);
  EXPECT_EQ(bitsAt(m, 1, 12), 0x00010203u);

  toMsg(core::ColoredCloud(), &m);  // reused message, empty cloud
  EXPECT_EQ(m.width, 0u);
  EXPECT_EQ(m.row_step, 0u);
  EXPECT_TRUE(m.data.empty());
  EXPECT_EQ(m.fields.size(), 4u);
}

TEST(MapConversions, HeightColorGoesAroundTheHueCircle) {
  expectColor(heightColor(0.0), 1, 0, 0);
  expectColor(heightColor(1.0 / 6), 1, 1, 0);
  expectColor(heightColor(0.25), 0.5, 1, 0);  // sector 1, halfway: red falls
  expectColor(heightColor(1.0 / 3), 0, 1, 0);
  expectColor(heightColor(0.5), 0, 1, 1);
  expectColor(heightColor(2.0 / 3), 0, 0, 1);
  expectColor(heightColor(0.8), 0.8, 0, 1);  // sector 4 at 0.8: red rises to 0.8
  expectColor(heightColor(1.0), 1, 0, 0);    // wraps
  expectColor(heightColor(-0.5), 0, 1, 1);
}

TEST(MapConversions, OccupiedCellsToCubeListsPerDepth) {
  const std::vector<double> sizes = {0.4, 0.2, 0.1};  // depths 0, 1, 2
  std::vector<core::OccupiedCell> cells(4);
  cells[0].center = Eigen::Vector3f(0.05f, 0.05f, 0.f), cells[0].size = 0.1f, cells[0].depth = 2;
  cells[1].center = Eigen::Vector3f(0.1f, 0.3f, 0.5f), cells[1].size = 0.2f, cells[1].depth = 1;
  cells[2].center = Eigen::Vector3f(-0.05f, 1.f, 1.f), cells[2].size = 0.1f, cells[2].depth = 2;
  cells[3].center = Eigen::Vector3f(9.f, 9.f, 0.5f), cells[3].depth = 7;  // no such depth: left out
  const visualization_msgs::MarkerArray a = toMarkers(cells, sizes, "map", ros::Time(12.5));
  ASSERT_EQ(a.markers.size(), 3u);
  for (size_t d = 0; d < 3; ++d) {
    const visualization_msgs::Marker& m = a.markers[d];
    EXPECT_EQ(m.header.frame_id, "map");
    EXPECT_DOUBLE_EQ(m.header.stamp.toSec(), 12.5);
    EXPECT_EQ(m.ns, "occupied_cells");
    EXPECT_EQ(m.id, static_cast<int32_t>(d));
    EXPECT_EQ(m.type, visualization_msgs::Marker::CUBE_LIST);
    EXPECT_DOUBLE_EQ(m.scale.x, sizes[d]);
    EXPECT_DOUBLE_EQ(m.scale.z, sizes[d]);
    EXPECT_DOUBLE_EQ(m.pose.orientation.w, 1.0);
    EXPECT_EQ(m.points.size(), m.colors.size());
  }
  EXPECT_EQ(a.markers[0].action, visualization_msgs::Marker::DELETE);
  EXPECT_TRUE(a.markers[0].points.empty());
  ASSERT_EQ(a.markers[1].points.size(), 1u);
  EXPECT_EQ(a.markers[1].action, visualization_msgs::Marker::ADD);
  EXPECT_NEAR(a.markers[1].points[0].y, 0.3, 1e-6);
  // z range of the cells: 0 .. 1. z 0.5: h = 0.8 * 0.5 = 0.4 (sector 2: green, blue rising to 0.4).
  expectColor(a.markers[1].colors[0], 0, 1, 0.4);
  ASSERT_EQ(a.markers[2].points.size(), 2u);
  EXPECT_NEAR(a.markers[2].points[1].x, -0.05, 1e-6);
  expectColor(a.markers[2].colors[0], 0.8, 0, 1);  // the bottom: h 0.8
  expectColor(a.markers[2].colors[1], 1, 0, 0);    // the top: h 0

  const visualization_msgs::MarkerArray flat = toMarkers({cells[0]}, sizes, "map", ros::Time(1.0));
  ASSERT_EQ(flat.markers[2].colors.size(), 1u);
  expectColor(flat.markers[2].colors[0], 0.8, 0, 1);  // one height: h 0.8
  const visualization_msgs::MarkerArray none = toMarkers({}, sizes, "map", ros::Time(1.0));
  ASSERT_EQ(none.markers.size(), 3u);
  for (const auto& m : none.markers) EXPECT_EQ(m.action, visualization_msgs::Marker::DELETE);
}

}  // namespace
}  // namespace bridge
}  // namespace splam_mm
