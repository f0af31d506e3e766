// The fast camera renderer (pitched: per-column spans, ColumnLists; level: one 2D cast per column)
// against the reference per-pixel cast over the column's wedge (CameraRenderer::renderReference),
// on poses of the office world (walls, doors, boxes, people) and of a small room at close range.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim_test_util.h"

namespace splam_mm {
namespace core {
namespace sim {
namespace {

std::string repoPath(const std::string& rel) {
  std::string f = __FILE__;  // .../test/unit/sim/test_camera_columns.cpp
  return f.substr(0, f.rfind("/test/unit/sim/")) + "/" + rel;
}

struct Diff {
  int pixels = 0, depth_differs = 0, rgb_differs = 0, with_depth = 0;
  int max_depth_mm = 0;  // over the pixels that have depth in both images
};

Diff compare(const RgbdImage& a, const RgbdImage& b) {
  Diff d;
  d.pixels = a.width * a.height;
  for (int i = 0; i < d.pixels; ++i) {
    const int za = a.depth_mm[i], zb = b.depth_mm[i];
    if (za != zb) ++d.depth_differs;
    if (za > 0 && zb > 0) d.max_depth_mm = std::max(d.max_depth_mm, std::abs(za - zb));
    if (za > 0) ++d.with_depth;
    for (int c = 0; c < 3; ++c) {
      if (std::abs(a.rgb[3 * i + c] - b.rgb[3 * i + c]) > 1) {
        ++d.rgb_differs;
        break;
      }
    }
  }
  return d;
}

/** Renders each pose with both paths at each pitch and checks they agree. */
void expectSameImages(const World& world, const std::vector<Pose2D>& poses, double step_seconds) {
  for (double pitch : {0.2, 0.35, -0.3, 0.0}) {
    SimulatorConfig config = test::exactConfig();
    config.camera.pitch = pitch;
    config.camera.width = 320;
    config.camera.height = 240;
    Simulator sim;
    ASSERT_TRUE(sim.init(world, config).ok());
    for (int k = 0; k < step_seconds * config.physics_rate; ++k) sim.step();  // people walk, doors move
    for (const Pose2D& p : poses) {
      ASSERT_TRUE(sim.teleport(p).ok()) << p.x << "," << p.y;
      CameraRenderer fast(config.camera, 5), reference(config.camera, 5);
      RgbdImage a, b;
      fast.render(sim.scene(), p, 1.0, &a);
      reference.renderReference(sim.scene(), p, 1.0, &b);
      const Diff d = compare(a, b);
      std::printf("pitch %5.2f pose (%5.1f, %5.1f, %4.0f deg): depth differs at %d of %d px (%d with depth), "
                  "max %d mm; rgb differs at %d px\n", pitch, p.x, p.y, p.theta * 180 / M_PI, d.depth_differs,
                  d.pixels, d.with_depth, d.max_depth_mm, d.rgb_differs);
      EXPECT_GT(d.with_depth, d.pixels / 10);  // the poses look at something within 4.5 m
      if (pitch != 0.0) {
        // Same primitives tried in the same order with the same arithmetic: the same image.
        EXPECT_EQ(d.depth_differs, 0);
        EXPECT_EQ(d.rgb_differs, 0);
      } else {
        // Level: a different but exact algorithm (sorted hits of one 2D cast per column) that
        // breaks ties the other way: where a wall's base meets the floor at the same distance
        // (up to rounding) it shows the wall, the reference the floor (measured: 0 to 79 px).
        EXPECT_EQ(d.depth_differs, 0);
        EXPECT_LE(d.rgb_differs, d.pixels / 500);
      }
    }
  }
}

TEST(CameraColumns, SameImageAsThePerPixelReferenceInTheOffice) {
  World world;
  ASSERT_TRUE(loadWorldFile(repoPath("config/worlds/office.yaml"), &world).ok());
  const double d = M_PI / 180.0;
  // Pallet room (boxes close by), corridors, doors, rooms; people walk by after 20 s.
  const std::vector<Pose2D> poses = {Pose2D(10, 13.4, -90 * d), Pose2D(3, 18, 0),      Pose2D(6, 12, -90 * d),
                                     Pose2D(13.5, 18, 30 * d),  Pose2D(31, 18, 0),     Pose2D(31, 33, 90 * d),
                                     Pose2D(58, 3, 180 * d),    Pose2D(31, 3, -135 * d)};
  expectSameImages(world, poses, 20.0);
}

TEST(CameraColumns, SameImageAtCloseRangeWithWallsBehindTheCamera) {
  // Wall 0.6 m ahead of the camera, a low box beside the robot, the room's walls passing behind
  // the image plane on both sides.
  const std::string extra = "obstacles:\n  - {center: [0.5, 0.9], size: [0.4, 0.4], height: 0.3, texture: wood}\n";
  World world;
  ASSERT_TRUE(parseWorld(test::wallWorld(0.9, extra), "test.yaml", &world).ok());
  const double d = M_PI / 180.0;
  const std::vector<Pose2D> poses = {Pose2D(0.2, 0, 0), Pose2D(0.2, 0, 25 * d), Pose2D(-4.4, -4.4, 45 * d),
                                     Pose2D(4.0, 4.0, 100 * d)};
  expectSameImages(world, poses, 0.0);
}

TEST(CameraColumns, SameNoisyImagesWithAnyNumberOfRenderingThreads) {
  // With the sensors' noise on, 1, 2 and 7 threads give byte-identical frames, frame after frame
  // (each column draws from its own stream); the noise is there (a noise-free render differs).
  World world;
  ASSERT_TRUE(loadWorldFile(repoPath("config/worlds/office.yaml"), &world).ok());
  SimulatorConfig config;  // default noise
  config.camera.width = 160;
  config.camera.height = 120;
  Simulator sim;
  ASSERT_TRUE(sim.init(world, config).ok());
  const std::vector<Pose2D> poses = {Pose2D(3, 18, 0), Pose2D(13.5, 18, 0.5), Pose2D(31, 3, -2.4)};
  std::vector<std::vector<uint8_t>> rgb;
  std::vector<std::vector<uint16_t>> depth;
  for (int threads : {1, 2, 7}) {
    config.camera.render_threads = threads;
    ASSERT_TRUE(config.camera.validate().ok());
    CameraRenderer camera(config.camera, 11);
    for (const Pose2D& p : poses) {
      RgbdImage img;
      camera.render(sim.scene(), p, 1.0, &img);
      rgb.push_back(img.rgb);
      depth.push_back(img.depth_mm);
    }
  }
  const size_t n = poses.size();
  for (size_t k = 0; k < n; ++k) {
    for (size_t t = 1; t < 3; ++t) {
      EXPECT_TRUE(rgb[k] == rgb[t * n + k]) << "pose " << k << ", run " << t;
      EXPECT_TRUE(depth[k] == depth[t * n + k]) << "pose " << k << ", run " << t;
    }
  }
  SimulatorConfig quiet = test::exactConfig();
  quiet.camera.width = 160;
  quiet.camera.height = 120;
  CameraRenderer noiseless(quiet.camera, 11);
  RgbdImage img;
  noiseless.render(sim.scene(), poses[0], 1.0, &img);
  EXPECT_FALSE(img.rgb == rgb[0]);
  EXPECT_FALSE(img.depth_mm == depth[0]);
  config.camera.render_threads = 0;
  EXPECT_FALSE(config.camera.validate().ok());
}

TEST(CameraColumns, NonFinitePoseGivesAnImageWithoutCrashing) {
  World world;
  ASSERT_TRUE(parseWorld(test::wallWorld(2.0), "test.yaml", &world).ok());
  SimulatorConfig config = test::exactConfig();
  config.camera.width = 64;
  config.camera.height = 48;
  Simulator sim;
  ASSERT_TRUE(sim.init(world, config).ok());
  CameraRenderer camera(config.camera, 1);
  RgbdImage img;
  camera.render(sim.scene(), Pose2D(std::nan(""), 0.0, 0.0), 1.0, &img);
  EXPECT_EQ(img.width, 64);
  EXPECT_EQ(img.depth_mm.size(), 64u * 48u);
  camera.render(sim.scene(), Pose2D(0.0, 0.0, 0.0), 1.0, &img);  // and renders normally afterwards
  // Pixel (32, 24) sees the wall x = 2, 1.9 m ahead of the camera: depth 1.9 / (cos p - yn sin p).
  const CameraModel m = sim.cameraModel();
  const double yn = (24 - m.cy) / m.fy, p = config.camera.pitch;
  EXPECT_NEAR(img.depth_mm[24 * 64 + 32] / 1000.0, 1.9 / (std::cos(p) - yn * std::sin(p)), 0.002);
}

}  // namespace
}  // namespace sim
}  // namespace core
}  // namespace splam_mm
