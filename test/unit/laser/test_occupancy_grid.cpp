#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <unistd.h>

#include "splam_mm/core/laser/occupancy_grid.h"

namespace splam_mm {
namespace core {
namespace {

/** A wall at x = 2.025 m (a cell centre) seen by a laser at the origin, rays from -30 to +30 deg. */
LaserScan2D wallScan() {
  LaserScan2D s;
  for (int i = -30; i <= 30; ++i) {
    const double a = i * M_PI / 180.0;
    s.points.emplace_back(2.025f, static_cast<float>(2.025 * std::tan(a)));
  }
  return s;
}

TEST(OccupancyGrid, FreeAlongRaysOccupiedAtHitsUnknownBehind) {
  const LaserScan2D scan = wallScan();
  OccupancyGrid g;
  ASSERT_TRUE(buildOccupancyGrid({{Pose2D(), &scan}}, OccupancyGridConfig(), &g).ok());
  int c, r;
  ASSERT_TRUE(g.cellOf(2.025, 0.0, &c, &r));
  EXPECT_EQ(g.at(c, r), OccupancyGrid::kOccupied);
  ASSERT_TRUE(g.cellOf(1.0, 0.0, &c, &r));
  EXPECT_EQ(g.at(c, r), OccupancyGrid::kFree);
  ASSERT_TRUE(g.cellOf(1.0, 0.4, &c, &r));  // inside the +-30 deg fan
  EXPECT_EQ(g.at(c, r), OccupancyGrid::kFree);
  ASSERT_TRUE(g.cellOf(0.3, 1.0, &c, &r));  // outside the fan: never seen
  EXPECT_EQ(g.at(c, r), OccupancyGrid::kUnknown);
  EXPECT_FALSE(g.cellOf(2.5, 0.0, &c, &r));  // behind the wall: outside the grid's bounds
}

TEST(OccupancyGrid, ScansArePlacedAtTheirPoses) {
  // The robot at (10, 5) facing +y sees the wall 2.025 m ahead: at y = 7.025.
  const LaserScan2D scan = wallScan();
  OccupancyGrid g;
  ASSERT_TRUE(buildOccupancyGrid({{Pose2D(10, 5, M_PI / 2), &scan}}, OccupancyGridConfig(), &g).ok());
  int c, r;
  ASSERT_TRUE(g.cellOf(10.0, 7.025, &c, &r));
  EXPECT_EQ(g.at(c, r), OccupancyGrid::kOccupied);
  ASSERT_TRUE(g.cellOf(10.0, 6.0, &c, &r));
  EXPECT_EQ(g.at(c, r), OccupancyGrid::kFree);
}

TEST(OccupancyGrid, EmptyInputAndBadConfig) {
  OccupancyGrid g;
  EXPECT_TRUE(buildOccupancyGrid({}, OccupancyGridConfig(), &g).ok());
  EXPECT_EQ(g.width, 0);
  OccupancyGridConfig bad;
  bad.resolution = 0.0;
  EXPECT_FALSE(buildOccupancyGrid({}, bad, &g).ok());
  const LaserScan2D scan = wallScan();
  OccupancyGridConfig tiny;
  tiny.max_cells = 10;
  EXPECT_EQ(buildOccupancyGrid({{Pose2D(), &scan}}, tiny, &g).code(), StatusCode::kInvalidArgument);
}

TEST(OccupancyGrid, MapServerFiles) {
  const LaserScan2D scan = wallScan();
  OccupancyGrid g;
  ASSERT_TRUE(buildOccupancyGrid({{Pose2D(), &scan}}, OccupancyGridConfig(), &g).ok());
  const std::string prefix = "/tmp/splam_grid_test_" + std::to_string(::getpid());
  ASSERT_TRUE(writeMapServerFiles(g, prefix).ok());
  std::ifstream pgm(prefix + ".pgm", std::ios::binary);
  std::string magic;
  int w, h, maxv;
  pgm >> magic >> w >> h >> maxv;
  pgm.get();
  EXPECT_EQ(magic, "P5");
  EXPECT_EQ(w, g.width);
  EXPECT_EQ(h, g.height);
  std::vector<char> pixels(static_cast<size_t>(w) * h);
  pgm.read(pixels.data(), static_cast<std::streamsize>(pixels.size()));
  EXPECT_EQ(pgm.gcount(), static_cast<std::streamsize>(pixels.size()));
  EXPECT_NE(std::count(pixels.begin(), pixels.end(), static_cast<char>(0)), 0);  // occupied cells
  std::ifstream yaml(prefix + ".yaml");
  std::string text((std::istreambuf_iterator<char>(yaml)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("resolution: 0.05"), std::string::npos);
  std::remove((prefix + ".pgm").c_str());
  std::remove((prefix + ".yaml").c_str());
}

}  // namespace
}  // namespace core
}  // namespace splam_mm
