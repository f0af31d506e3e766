// Pitched camera: the ray caster against geometry worked out by hand (floor depth h / sin(pitch)
// at the image centre, a low box 1 m ahead that a level camera misses), and the mount's frames.
#include <cmath>

#include <gtest/gtest.h>

#include "sim_test_util.h"

namespace splam_mm {
namespace core {
namespace sim {
namespace {

constexpr double kPitch = 0.35;  // rad, looking down

SimulatorConfig pitchedConfig(double pitch, int width, int height) {
  SimulatorConfig c = test::exactConfig();
  c.camera.pitch = pitch;
  c.camera.width = width;
  c.camera.height = height;
  return c;
}

/** The ray of pixel (u, v) in base_link: origin and direction with optical z component 1, from
 *  the mount written out by hand (camera_link at (0.1, 0, 1), pitched down by `pitch`). */
void pixelRay(const CameraModel& m, double pitch, int u, int v, Eigen::Vector3d* o, Eigen::Vector3d* d) {
  const double xn = (u - m.cx) / m.fx, yn = (v - m.cy) / m.fy;
  const Eigen::Vector3d forward(std::cos(pitch), 0.0, -std::sin(pitch));
  const Eigen::Vector3d right(0.0, -1.0, 0.0);
  const Eigen::Vector3d down(-std::sin(pitch), 0.0, -std::cos(pitch));
  *o = Eigen::Vector3d(0.1, 0.0, 1.0);
  *d = forward + xn * right + yn * down;
}

TEST(CameraPitch, FloorDepthAtTheImageCentreIsHeightOverSinPitch) {
  // Odd size: pixel (80, 60) is the principal point. Nothing but floor ahead within 4.5 m.
  Simulator sim;
  test::initOrDie(&sim, test::wallWorld(4.9), pitchedConfig(kPitch, 161, 121));
  RgbdImage img;
  sim.renderCamera(&img);
  const CameraModel m = sim.cameraModel();
  ASSERT_DOUBLE_EQ(m.cx, 80.0);
  ASSERT_DOUBLE_EQ(m.cy, 60.0);
  EXPECT_NEAR(img.depth_mm[60 * 161 + 80] / 1000.0, 1.0 / std::sin(kPitch), 0.0006);
  // The floor's depth depends on the row only: h / (sin p + yn cos p), also at the image's edges.
  for (int v : {70, 100, 120}) {
    const double yn = (v - m.cy) / m.fy;
    const double expected = 1.0 / (std::sin(kPitch) + yn * std::cos(kPitch));
    for (int u : {0, 40, 80, 160}) EXPECT_NEAR(img.depth_mm[v * 161 + u] / 1000.0, expected, 0.0006) << u << "," << v;
  }
}

TEST(CameraPitch, SeesALowBoxOneMetreAheadThatALevelCameraMisses) {
  // A 0.3 m high box (below the laser plane) whose front face is at x = 1.1, 1 m from the camera.
  const std::string extra = "obstacles:\n  - {center: [1.4, 0], size: [0.6, 1.0], height: 0.3, texture: wood}\n";
  int hits_pitched = 0;
  for (double pitch : {kPitch, 0.0}) {
    Simulator sim;
    test::initOrDie(&sim, test::wallWorld(4.9, extra), pitchedConfig(pitch, 320, 240));
    RgbdImage img;
    sim.renderCamera(&img);
    const CameraModel m = sim.cameraModel();
    int on_face = 0;
    for (int v = 0; v < img.height; ++v) {
      for (int u = 100; u < 220; u += 10) {
        Eigen::Vector3d o, d;
        pixelRay(m, pitch, u, v, &o, &d);
        if (d.x() <= 0.0) continue;
        const double lambda = (1.1 - o.x()) / d.x();  // optical depth where the ray crosses x = 1.1
        const Eigen::Vector3d p = o + lambda * d;
        if (p.z() < 0.0 || p.z() >= 0.3 || std::abs(p.y()) > 0.5) continue;
        ++on_face;
        EXPECT_NEAR(img.depth_mm[v * img.width + u] / 1000.0, lambda, 0.0006) << u << "," << v;
      }
    }
    if (pitch != 0.0) {
      hits_pitched = on_face;
    } else {
      EXPECT_EQ(on_face, 0);  // the level camera's lowest ray is above the box's face at 1 m
    }
  }
  EXPECT_GT(hits_pitched, 200);
}

TEST(CameraPitch, MountAndOpticalFrames) {
  CameraConfig c;
  c.pitch = kPitch;
  c.yaw = 0.2;
  const CameraModel m = c.model();
  // The optical axis (z) points forward (rotated by yaw) and down by the pitch.
  const Eigen::Vector3d axis = m.local_transform.rotation() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(axis.z(), -std::sin(kPitch), 1e-12);
  EXPECT_NEAR(std::atan2(axis.y(), axis.x()), 0.2, 1e-12);
  // Image x (right) stays horizontal: no roll.
  const Eigen::Vector3d x = m.local_transform.rotation() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x.z(), 0.0, 1e-12);
  // base_link -> camera_link -> optical composes to the model's transform.
  const Rigid3 composed = c.mount() * CameraConfig::opticalInLink();
  EXPECT_LT((composed.matrix() - m.local_transform.matrix()).norm(), 1e-12);
  EXPECT_NEAR(m.local_transform.translation().z(), 1.0, 1e-12);
}

TEST(CameraPitch, TooSteepOrNonFinitePitchIsRefused) {
  CameraConfig c;
  c.pitch = 1.5;
  EXPECT_FALSE(c.validate().ok());
  c.pitch = std::nan("");
  EXPECT_FALSE(c.validate().ok());
  c.pitch = -0.3;  // looking up is allowed
  EXPECT_TRUE(c.validate().ok()) << c.validate().toString();
}

}  // namespace
}  // namespace sim
}  // namespace core
}  // namespace splam_mm
