#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>

#include <opencv2/imgcodecs.hpp>

#include "splam_mm/core/vision/cloud_map.h"
#include "splam_mm/core/vision/image.h"
#include "splam_mm/core/vision/octo_map.h"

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

TEST(CloudMap, ColouredPointsTakeTheirPixelsColourAtTheColourImagesScale) {
  Node n = wallNode();
  CloudMapConfig cfg;
  cfg.decimation = 4;
  ColoredCloud grey;
  ASSERT_TRUE(coloredCloudOfNode(n, cfg, &grey).ok());
  ASSERT_EQ(grey.size(), 16u * 12u);
  for (const auto& c : grey) EXPECT_TRUE(c.r == kNoColour && c.g == kNoColour && c.b == kNoColour);
  // Colour at half the depth's size (32 x 24): left half red, right half blue (BGR), lossless PNG.
  cv::Mat bgr(24, 32, CV_8UC3, cv::Scalar(255, 0, 0));
  bgr(cv::Rect(0, 0, 16, 24)).setTo(cv::Scalar(0, 0, 255));
  std::vector<uchar> png;
  ASSERT_TRUE(cv::imencode(".png", bgr, png));
  n.data.rgb_jpeg.assign(png.begin(), png.end());
  ColoredCloud cloud;
  ASSERT_TRUE(coloredCloudOfNode(n, cfg, &cloud).ok());
  ASSERT_EQ(cloud.size(), 16u * 12u);
  for (size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_FLOAT_EQ(cloud[i].p.x(), grey[i].p.x());
    const bool left = i % 16 < 8;  // depth columns 0..28 -> colour columns 0..14
    EXPECT_EQ(cloud[i].r, left ? 255 : 0) << i;
    EXPECT_EQ(cloud[i].g, 0) << i;
    EXPECT_EQ(cloud[i].b, left ? 0 : 255) << i;
  }
  n.data.rgb_jpeg = {1, 2, 3};  // corrupt colour: a status, no crash
  EXPECT_FALSE(coloredCloudOfNode(n, cfg, &cloud).ok());
}

TEST(CloudMap, VoxelFilterAveragesPositionAndColourPerVoxel) {
  ColoredCloud in(4);
  in[0].p = Eigen::Vector3f(0.01f, 0.01f, 0.01f), in[0].r = 10, in[0].g = 20, in[0].b = 30;
  in[1].p = Eigen::Vector3f(0.04f, 0.02f, 0.03f), in[1].r = 20, in[1].g = 40, in[1].b = 61;
  in[2].p = Eigen::Vector3f(-0.01f, 0.f, 0.f), in[2].r = 7;  // voxel (-1, 0, 0): first in order
  in[3].p = Eigen::Vector3f(std::nanf(""), 0.f, 0.f);      // dropped
  const ColoredCloud out = voxelFilter(in, 0.05);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_FLOAT_EQ(out[0].p.x(), -0.01f);
  EXPECT_EQ(out[0].r, 7);
  EXPECT_NEAR(out[1].p.x(), 0.025, 1e-6);
  EXPECT_NEAR(out[1].p.y(), 0.015, 1e-6);
  EXPECT_NEAR(out[1].p.z(), 0.02, 1e-6);
  EXPECT_EQ(out[1].r, 15);
  EXPECT_EQ(out[1].g, 30);
  EXPECT_EQ(out[1].b, 46);  // 45.5 rounded
  EXPECT_EQ(voxelFilter(in, 0.0).size(), 4u);  // 0: unfiltered
  // Two copies of one cloud at the same pose collapse to one cloud's voxels.
  const std::vector<PlacedColoredCloud> twice = {{Pose2D(1, 0, 0), &in}, {Pose2D(1, 0, 0), &in}};
  const ColoredCloud map = mapColoredCloud(twice, 0.05);
  ASSERT_EQ(map.size(), 2u);
  EXPECT_NEAR(map[0].p.x(), 0.99, 1e-6);
  EXPECT_NEAR(map[1].p.x(), 1.025, 1e-6);
  CloudMapConfig cfg;
  cfg.voxel_size = -1.0;
  EXPECT_FALSE(cfg.validate().ok());
}

TEST(CloudMap, OctoMapCellsLieOnTheWall) {
  std::vector<Eigen::Vector3f> cloud;
  CloudMapConfig cfg;
  ASSERT_TRUE(cloudOfNode(wallNode(), cfg, &cloud).ok());
  OctoMap tree(0.05);
  EXPECT_EQ(tree.treeDepth(), 16);
  EXPECT_DOUBLE_EQ(tree.cellSize(16), 0.05);
  EXPECT_DOUBLE_EQ(tree.cellSize(15), 0.1);
  tree.finish();
  EXPECT_TRUE(tree.occupiedCells().empty());
  const std::string empty_path = "/tmp/splam_octomap_empty_" + std::to_string(::getpid()) + ".bt";
  EXPECT_TRUE(tree.write(empty_path).ok());  // an empty map is still a valid file
  std::remove(empty_path.c_str());
  tree.insert(Pose2D(5, 0, M_PI / 2), cloud, Eigen::Vector3f(0.1f, 0.f, 1.f), 5.0);  // wall at y = 2.1
  tree.finish();
  const std::vector<OccupiedCell> cells = tree.occupiedCells();
  ASSERT_GT(cells.size(), 10u);
  EXPECT_EQ(cells.size(), tree.occupiedLeaves());
  for (const OccupiedCell& c : cells) {
    EXPECT_FLOAT_EQ(c.size, static_cast<float>(tree.cellSize(c.depth)));
    EXPECT_NEAR(c.center.y(), 2.1, c.size);  // the cell holding a wall point
    EXPECT_NEAR(c.center.x(), 5.0, 1.4 + c.size);  // wall points span x in 5 +- 31.5 * 2 / 50
  }
  EXPECT_FALSE(tree.write("/nonexistent_dir/x.bt").ok());
}

}  // namespace
}  // namespace core
}  // namespace splam_mm
