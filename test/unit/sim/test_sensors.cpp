// Ray caster: depth and laser ranges against geometry worked out by hand; textures stick to walls.
#include <cmath>

#include <gtest/gtest.h>

#include "sim_test_util.h"

namespace splam_mm {
namespace core {
namespace sim {
namespace {

using test::exactConfig;
using test::levelConfig;
using test::initOrDie;
using test::wallWorld;

/** Back-projection of pixel (u, v) with depth d (m) to the world frame: the formula of DESIGN.md
 *  §1 (P = [(u-cx)d/fx, (v-cy)d/fy, d]) then the camera mount and the robot pose. */
Eigen::Vector3d backProject(const CameraModel& m, const Pose2D& base, int u, int v, double d) {
  const Eigen::Vector3d p((u - m.cx) * d / m.fx, (v - m.cy) * d / m.fy, d);
  return Rigid3::fromPose2D(base) * (m.local_transform * p);
}

TEST(CameraRender, PerpendicularWallHasConstantDepth) {
  Simulator sim;
  initOrDie(&sim, wallWorld(3.0), levelConfig());
  RgbdImage img;
  sim.renderCamera(&img);
  ASSERT_EQ(img.width, 640);
  ASSERT_EQ(img.height, 480);
  // Camera 0.1 m ahead of the robot at the origin, wall at x = 3: depth 2.9 m on the whole wall.
  const int cu = 320, cv = 240;
  EXPECT_EQ(img.depth_mm[cv * 640 + cu], 2900);
  EXPECT_EQ(img.depth_mm[100 * 640 + 50], 2900);   // upper left, still the wall (y = +2.3 m)
  EXPECT_EQ(img.depth_mm[300 * 640 + 600], 2900);
}

/** Every depth pixel, back-projected through the camera's full 3D mount, lies on the oblique wall,
 *  the floor or the ceiling; the counts of each. */
void checkPixelsOnSurfaces(double pitch, int* on_wall, int* on_floor, int* on_ceiling) {
  // An oblique wall x + y = 4 inside the room [-5, 5]^2.
  const std::string yaml = test::worldYaml(
      "walls:\n  - {polyline: [[-5, -5], [5, -5], [5, 5], [-5, 5], [-5, -5]]}\n"
      "  - {from: [4.5, -0.5], to: [-0.5, 4.5]}\nstart_pose: [0.3, -0.2, 10]\n");
  Simulator sim;
  SimulatorConfig config = exactConfig();
  config.camera.pitch = pitch;
  initOrDie(&sim, yaml, config);
  RgbdImage img;
  sim.renderCamera(&img);
  const CameraModel m = sim.cameraModel();
  *on_wall = *on_floor = *on_ceiling = 0;
  for (int v = 0; v < img.height; v += 7) {
    for (int u = 0; u < img.width; u += 7) {
      const uint16_t mm = img.depth_mm[v * img.width + u];
      if (mm == 0) continue;
      const Eigen::Vector3d p = backProject(m, sim.groundTruth(), u, v, mm / 1000.0);
      const double wall = std::abs(p.x() + p.y() - 4.0) / std::sqrt(2.0);
      const double tol = 0.002 + 0.0005 * mm / 1000.0;  // mm rounding, at grazing angles a bit more
      const bool room_wall = std::abs(std::abs(p.x()) - 5.0) < 0.01 || std::abs(std::abs(p.y()) - 5.0) < 0.01;
      if (wall < 0.01) ++*on_wall;
      else if (room_wall) continue;
      else if (std::abs(p.z()) < tol) ++*on_floor;
      else if (std::abs(p.z() - 2.6) < tol) ++*on_ceiling;
      else ADD_FAILURE() << "pitch " << pitch << ", pixel " << u << "," << v << " at " << p.transpose();
    }
  }
}

TEST(CameraRender, EveryDepthPixelLiesOnAWallFloorOrCeiling) {
  int wall = 0, floor = 0, ceiling = 0;
  checkPixelsOnSurfaces(0.0, &wall, &floor, &ceiling);  // level
  EXPECT_GT(wall, 1000);
  EXPECT_GT(floor, 100);
  EXPECT_GT(ceiling, 10);
  checkPixelsOnSurfaces(0.35, &wall, &floor, &ceiling);  // looking down: more floor, no ceiling
  EXPECT_GT(wall, 1000);
  EXPECT_GT(floor, 1000);
  checkPixelsOnSurfaces(-0.3, &wall, &floor, &ceiling);  // looking up
  EXPECT_GT(wall, 1000);
  EXPECT_GT(ceiling, 1000);
}

TEST(CameraRender, FloorDepthFollowsTheCameraHeight) {
  Simulator sim;
  initOrDie(&sim, wallWorld(4.9), levelConfig());
  RgbdImage img;
  sim.renderCamera(&img);
  const CameraModel m = sim.cameraModel();
  // Bottom row: a ray down at (v - cy) / fy meets the floor 1.0 m below the camera at depth
  // 1.0 * fy / (v - cy).
  const int v = 479;
  const double expected = 1.0 * m.fy / (v - m.cy);
  EXPECT_NEAR(img.depth_mm[v * 640 + 320] / 1000.0, expected, 0.0006);
}

TEST(CameraRender, DepthOutOfRangeIsZeroAndNoiseGrowsWithDistance) {
  SimulatorConfig noisy;  // default noise model, level camera
  noisy.camera.pitch = 0.0;
  double sd_near = 0.0, sd_far = 0.0;
  for (double x : {1.6, 4.1}) {
    Simulator sim;
    initOrDie(&sim, wallWorld(x), noisy);
    RgbdImage img;
    sim.renderCamera(&img);
    const double z = x - 0.1;
    double sum = 0, sum2 = 0;
    int n = 0;
    for (int v = 200; v < 280; ++v) {
      for (int u = 280; u < 360; ++u) {
        const double d = img.depth_mm[v * 640 + u] / 1000.0 - z;
        sum += d;
        sum2 += d * d;
        ++n;
      }
    }
    const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    const double model = noisy.camera.depth_noise_a + noisy.camera.depth_noise_b * z * z;
    EXPECT_NEAR(mean, 0.0, 0.002) << "z " << z;
    EXPECT_NEAR(sd, std::sqrt(model * model + 1.0 / 12e6), 0.15 * model) << "z " << z;
    (x < 2 ? sd_near : sd_far) = sd;
  }
  EXPECT_GT(sd_far, 3.0 * sd_near);
  Simulator far;
  initOrDie(&far, wallWorld(4.8), levelConfig());  // wall at 4.7 m > depth_max 4.5
  RgbdImage img;
  far.renderCamera(&img);
  EXPECT_EQ(img.depth_mm[240 * 640 + 320], 0);
}

TEST(Laser, RangesToAKnownWall) {
  Simulator sim;
  initOrDie(&sim, wallWorld(3.0), exactConfig());
  LaserScanData scan;
  sim.scan(&scan);
  ASSERT_EQ(scan.ranges.size(), 683u);
  EXPECT_NEAR(scan.angle_min, -120.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(scan.angle_min + 682 * scan.angle_increment, 120.0 * M_PI / 180.0, 1e-9);
  // Laser 0.15 m ahead of the robot: 2.85 m to the wall straight ahead, 2.85 / cos(a) off axis.
  EXPECT_NEAR(scan.ranges[341], 2.85, 1e-6);
  for (int i : {300, 341, 380, 400}) {
    const double a = scan.angle_min + i * scan.angle_increment;
    EXPECT_NEAR(scan.ranges[i], 2.85 / std::cos(a), 1e-5) << "beam " << i;
  }
  // Straight back (beyond +-120 deg there is no beam); at +-90 deg the side walls are 5 m away,
  // beyond the 4 m range: no return.
  const int side = static_cast<int>(std::lround((M_PI / 2 - scan.angle_min) / scan.angle_increment));
  EXPECT_TRUE(std::isinf(scan.ranges[side]));
}

TEST(Laser, SeesPeopleAndDoorsButNotLowObstacles) {
  const std::string extra =
      "obstacles:\n  - {center: [2.4, 0], size: [0.4, 0.4], height: 0.2, texture: wood}\n"
      "people:\n  - {name: p, speed: 0.5, waypoints: [[2.0, -1.0], [2.0, -1.01]]}\n"
      "doors:\n  - {name: d, hinge: [1.0, 0.5], end: [1.0, 1.5], texture: wood, open: false, open_angle: -90}\n";
  Simulator sim;
  initOrDie(&sim, wallWorld(3.0, extra), levelConfig());
  LaserScanData scan;
  sim.scan(&scan);
  EXPECT_NEAR(scan.ranges[341], 2.85, 1e-6);  // the 0.2 m box is below the 0.4 m scan plane
  // Beam towards the person at (2, -1) from the laser at (0.15, 0): first contact at the
  // distance to the centre minus the radius 0.25.
  const double a = std::atan2(-1.0, 1.85);
  const int i = static_cast<int>(std::lround((a - scan.angle_min) / scan.angle_increment));
  const double ai = scan.angle_min + i * scan.angle_increment;
  const Eigen::Vector2d d(std::cos(ai), std::sin(ai)), q = Eigen::Vector2d(0.15, 0) - Eigen::Vector2d(2, -1);
  const double b = q.dot(d), expected = -b - std::sqrt(b * b - (q.squaredNorm() - 0.0625));
  EXPECT_NEAR(scan.ranges[i], expected, 1e-5);
  // The closed door at x = 1 between y = 0.5 and 1.5: the beam at 45 deg hits it at (1, 0.85).
  const int j = static_cast<int>(std::lround((M_PI / 4 - scan.angle_min) / scan.angle_increment));
  const double aj = scan.angle_min + j * scan.angle_increment;
  EXPECT_NEAR(scan.ranges[j], 0.85 / std::cos(aj), 1e-5);
  ASSERT_TRUE(sim.setDoor("d", true).ok());  // opened (swings to y = 0.5, x 1..2): the beam goes past
  sim.scan(&scan);
  EXPECT_GT(scan.ranges[j], 1.5);
  // The depth camera sees the low box: the pixel straight ahead below the horizon that looks at
  // the box's front face (x = 2.2, depth 2.1) at height 0.1 m: v = cy + (1.0 - 0.1) * fy / 2.1.
  RgbdImage img;
  sim.renderCamera(&img);
  const CameraModel m = sim.cameraModel();
  const int v = static_cast<int>(std::lround(m.cy + 0.9 * m.fy / 2.1));
  ASSERT_LT(v, 480);
  EXPECT_NEAR(img.depth_mm[v * 640 + 320] / 1000.0, 2.1, 0.0011);
}

TEST(Textures, HitCoordinateIsTheSameFromAnyViewpoint) {
  Simulator sim;
  initOrDie(&sim, wallWorld(3.0), exactConfig());
  // Wall from (3, -4) to (3, 4): the point (3, 1.3) is 5.3 m along it, from wherever it is seen.
  const Eigen::Vector2d target(3.0, 1.3);
  std::vector<RayHit> hits;
  for (const Eigen::Vector2d& o : {Eigen::Vector2d(0, 0), Eigen::Vector2d(-2, 3), Eigen::Vector2d(1.5, -3)}) {
    sim.scene().castRay(o, target - o, 1.5, &hits);
    ASSERT_FALSE(hits.empty());
    EXPECT_NEAR(hits.front().z_in, 1.0, 1e-9);
    EXPECT_NEAR(hits.front().u, 5.3, 1e-9);
  }
}

TEST(Textures, PosterPixelsMoveWithTheWallNotWithTheCamera) {
  // The camera slides along the wall by exactly 20 px of image motion (dy = 20 z / fx): each
  // point of the poster must appear 20 px further right, with the same colour.
  SimulatorConfig c = levelConfig();
  Simulator a, b;
  initOrDie(&a, wallWorld(3.0), c);
  initOrDie(&b, wallWorld(3.0), c);
  const CameraModel m = a.cameraModel();
  const double dy = 20.0 * 2.9 / m.fx;
  ASSERT_TRUE(b.teleport(Pose2D(0.0, dy, 0.0)).ok());
  RgbdImage ia, ib;
  a.renderCamera(&ia);
  b.renderCamera(&ib);
  int compared = 0, textured = 0;
  double max_diff = 0.0;
  for (int v = 150; v < 330; v += 3) {
    for (int u = 30; u < 600; u += 3) {
      const uint8_t* pa = &ia.rgb[3 * (v * 640 + u)];
      const uint8_t* pb = &ib.rgb[3 * (v * 640 + u + 20)];
      for (int k = 0; k < 3; ++k) max_diff = std::max(max_diff, std::abs(double(pa[k]) - pb[k]));
      if (std::abs(pa[0] - 240.0 * 0.78) > 30) ++textured;  // not the plain wall
      ++compared;
    }
  }
  EXPECT_GT(textured, compared / 10);  // the poster fills part of the view
  EXPECT_LE(max_diff, 2.0);
  // Control: without the 20 px shift the same comparison fails (the poster is textured).
  double unshifted = 0.0;
  for (int v = 150; v < 330; v += 3)
    for (int u = 30; u < 600; u += 3)
      unshifted = std::max(unshifted, std::abs(double(ia.rgb[3 * (v * 640 + u)]) - ib.rgb[3 * (v * 640 + u)]));
  EXPECT_GT(unshifted, 40.0);
}

}  // namespace
}  // namespace sim
}  // namespace core
}  // namespace splam_mm
