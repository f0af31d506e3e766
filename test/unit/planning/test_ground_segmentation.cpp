#include <gtest/gtest.h>

#include <cmath>

#include "splam_mm/core/planning/ground_segmentation.h"

using namespace splam_mm::core;

namespace {

// Floor x in [0.5, 2.5), y in [-1, 1) every 0.02 m; a 0.3 m cube on it at x in [1.35, 1.65],
// y in [-0.15, 0.15] (four sides and the top, every 0.02 m); a shelf at 0.8 m (above U).
struct Scene {
  std::vector<Eigen::Vector3f> floor, box_high, box_top, shelf;
};

bool underBox(float x, float y, float margin) {
  return x > 1.35f - margin && x < 1.65f + margin && y > -0.15f - margin && y < 0.15f + margin;
}

Scene scene() {
  Scene s;
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j) {
      const float x = 0.5f + 0.02f * i, y = -1.0f + 0.02f * j;
      if (!underBox(x, y, 0.0f)) s.floor.emplace_back(x, y, 0.0f);
    }
  for (int k = 1; k <= 15; ++k) {
    const float z = 0.02f * k;
    for (int i = 0; i <= 15; ++i) {
      const float t = -0.15f + 0.02f * i;
      for (const Eigen::Vector3f& p : {Eigen::Vector3f(1.35f, t, z), Eigen::Vector3f(1.65f, t, z),
                                       Eigen::Vector3f(1.5f + t, -0.15f, z), Eigen::Vector3f(1.5f + t, 0.15f, z)}) {
        if (z > 0.1f) s.box_high.push_back(p);
      }
    }
  }
  for (int i = 1; i < 15; ++i)
    for (int j = 1; j < 15; ++j) s.box_top.emplace_back(1.35f + 0.02f * i, -0.15f + 0.02f * j, 0.3f);
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) s.shelf.emplace_back(2.0f + 0.02f * i, 0.5f + 0.02f * j, 0.8f);
  return s;
}

bool contains(const std::vector<Eigen::Vector3f>& set, const Eigen::Vector3f& p) {
  for (const auto& q : set)
    if ((q - p).norm() < 1e-6f) return true;
  return false;
}

}  // namespace

TEST(GroundSegmentation, FloorIsGroundBoxIsObstacleShelfIsIgnored) {
  const Scene s = scene();
  std::vector<Eigen::Vector3f> cloud;
  for (const auto* part : {&s.floor, &s.box_high, &s.box_top, &s.shelf}) cloud.insert(cloud.end(), part->begin(), part->end());
  cloud.emplace_back(std::nanf(""), 0.f, 0.f);
  GroundSegmentation out;
  GroundSegmentationConfig config;  // Z = 0.1 rad, U = 0.4 m
  ASSERT_TRUE(segmentGround(cloud, config, &out).ok());
  // Floor points farther than the normal radius from the box have a vertical normal: ground.
  size_t far_floor = 0;
  for (const auto& p : s.floor) {
    if (underBox(p.x(), p.y(), 0.1f)) continue;
    ++far_floor;
    EXPECT_TRUE(contains(out.ground, p)) << p.transpose();
  }
  EXPECT_GT(far_floor, 9000u);
  // The box's sides (horizontal normals) and its top (higher than max_ground_height) are obstacles.
  for (const auto& p : s.box_high) EXPECT_TRUE(contains(out.obstacles, p)) << p.transpose();
  for (const auto& p : s.box_top) EXPECT_TRUE(contains(out.obstacles, p)) << p.transpose();
  // Nothing above U, nothing non-finite; everything else is in one of the two sets.
  for (const auto* set : {&out.ground, &out.obstacles})
    for (const auto& p : *set) {
      EXPECT_LE(p.z(), 0.4f);
      EXPECT_TRUE(p.allFinite());
    }
  EXPECT_EQ(out.ground.size() + out.obstacles.size(), s.floor.size() + s.box_high.size() + s.box_top.size());
  // With Z = 0 nothing noisy passes, with max_height below the box top the top is ignored.
  config.max_height = 0.2;
  ASSERT_TRUE(segmentGround(cloud, config, &out).ok());
  for (const auto& p : s.box_top) EXPECT_FALSE(contains(out.obstacles, p));
}

TEST(GroundSegmentation, DepthToBaseFrame) {
  // A camera 0.5 m above the floor looking along +x: optical x = -y, optical y = -z, optical z = x.
  Eigen::Matrix3d r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  CameraModel camera;
  camera.fx = camera.fy = 2.0;
  camera.cx = camera.cy = 1.0;
  camera.width = camera.height = 3;
  camera.local_transform = Rigid3(Eigen::Quaterniond(r), Eigen::Vector3d(0, 0, 0.5));
  DepthImage depth;
  depth.width = depth.height = 3;
  depth.meters.assign(9, 0.0f);
  depth.meters[1 * 3 + 1] = 2.0f;  // centre pixel
  depth.meters[1 * 3 + 2] = 2.0f;  // one to the right: optical x = (2 - 1) * 2 / 2 = 1
  depth.meters[0] = 9.0f;          // beyond max_depth
  GroundSegmentationConfig config;
  config.decimation = 1;
  std::vector<Eigen::Vector3f> points;
  ASSERT_TRUE(depthToBasePoints(depth, camera, config, &points).ok());
  ASSERT_EQ(points.size(), 2u);
  EXPECT_TRUE(points[0].isApprox(Eigen::Vector3f(2, 0, 0.5), 1e-6f)) << points[0].transpose();
  EXPECT_TRUE(points[1].isApprox(Eigen::Vector3f(2, -1, 0.5), 1e-6f)) << points[1].transpose();
  EXPECT_EQ(depthToBasePoints(DepthImage(), camera, config, &points).code(), StatusCode::kInvalidArgument);
  config.max_ground_height = 1.0;  // above U
  EXPECT_FALSE(config.validate().ok());
  GroundSegmentation out;
  EXPECT_EQ(segmentGround(points, config, &out).code(), StatusCode::kInvalidArgument);
}
