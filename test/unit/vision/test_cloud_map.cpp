#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>

#include "splam_mm/core/vision/cloud_map.h"
#include "splam_mm/core/vision/image.h"

namespace splam_mm {
namespace core {
namespace {

/** A level camera 1 m up looking along base x, seeing a flat wall 2 m ahead (depth 2 m everywhere). */
Node wallNode() {
  Node n;
  CameraModel& c = n.data.camera;
  c.width = 64;
  c.height = 48;
  c.fx = c.fy = 50.0;
  c.cx = 31.5;
  c.cy = 23.5;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // optical z -> base x, x -> -y, y -> -z
  m.block<3, 1>(0, 3) << 0.1, 0.0, 1.0;
  c.local_transform = Rigid3::fromMatrix(m);
  DepthImage d;
  d.width = 64;
  d.height = 48;
  d.meters.assign(64 * 48, 2.0f);
  EXPECT_TRUE(encodeDepthPngMm(d, &n.data.depth_png).ok());
  return n;
}

TEST(CloudMap, DepthBackProjectsToTheWallInTheBaseFrame) {
  std::vector<Eigen::Vector3f> cloud;
  CloudMapConfig cfg;
  cfg.decimation = 4;
  ASSERT_TRUE(cloudOfNode(wallNode(), cfg, &cloud).ok());
  ASSERT_EQ(cloud.size(), 16u * 12u);
  for (const auto& p : cloud) EXPECT_NEAR(p.x(), 2.1, 1e-6);  // 2 m ahead of a camera 0.1 m ahead
  // Pixel (0, 0), the top-left, is up and to the left: +y (left) and +z (up) in the base frame.
  EXPECT_NEAR(cloud[0].y(), 31.5 * 2.0 / 50.0, 1e-5);
  EXPECT_NEAR(cloud[0].z(), 1.0 + 23.5 * 2.0 / 50.0, 1e-5);
  Node none;
  ASSERT_TRUE(cloudOfNode(none, cfg, &cloud).ok());
  EXPECT_TRUE(cloud.empty());
  cfg.decimation = 0;
  EXPECT_FALSE(cloudOfNode(wallNode(), cfg, &cloud).ok());
}

TEST(CloudMap, MapCloudAndOctoMap) {
  std::vector<Eigen::Vector3f> cloud;
  CloudMapConfig cfg;
  ASSERT_TRUE(cloudOfNode(wallNode(), cfg, &cloud).ok());
  // The robot at (5, 0) facing +y: the wall is at y = 2.1.
  const std::vector<PlacedCloud> placed = {{Pose2D(5, 0, M_PI / 2), &cloud, Eigen::Vector3f(0.1f, 0.f, 1.f)}};
  const std::vector<Eigen::Vector3f> map = mapCloud(placed);
  ASSERT_EQ(map.size(), cloud.size());
  for (const auto& p : map) EXPECT_NEAR(p.y(), 2.1, 1e-5);
  const std::string path = "/tmp/splam_octomap_test_" + std::to_string(::getpid()) + ".bt";
  size_t occupied = 0;
  ASSERT_TRUE(writeOctoMap(placed, cfg, path, &occupied).ok());
  EXPECT_GT(occupied, 10u);
  FILE* f = std::fopen(path.c_str(), "rb");
  ASSERT_TRUE(f != nullptr);
  char header[32] = {0};
  EXPECT_GT(std::fread(header, 1, sizeof(header) - 1, f), 10u);
  std::fclose(f);
  EXPECT_EQ(std::string(header).find("# Octomap OcTree binary file"), 0u);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace core
}  // namespace splam_mm
