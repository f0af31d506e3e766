// Simulated sensors: a URG-04LX-like 2D laser and a registered RGB-D camera rendered by ray casting
// the 2.5D scene. Mount poses are in the robot's base frame (base_link: x forward, y left, z up).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/geometry/pose2d.h"
#include "splam_mm/core/memory/node.h"
#include "splam_mm/core/sim/scene.h"

namespace splam_mm {
namespace core {
namespace sim {

struct LaserConfig {
  double fov_deg = 240.0;      // centred on the laser's x axis
  int beams = 683;
  double range_min = 0.02;     // m
  double range_max = 4.0;      // m (URG-04LX; 5.6 m in its extended mode)
  double rate = 10.0;          // Hz
  double noise_std = 0.01;     // m, Gaussian range noise
  double x = 0.15, y = 0.0, z = 0.4, yaw = 0.0;  // mount in base_link (m, rad); z is the scan plane
  Status validate() const;
  double angleMin() const;        // rad
  double angleIncrement() const;  // rad
};

/** One scan, sensor_msgs/LaserScan-like: beam i at angle_min + i * angle_increment (rad, laser
 *  frame, counter-clockwise), range in m, +inf where nothing was hit within range_max (REP-117). */
struct LaserScanData {
  double angle_min = 0.0, angle_increment = 0.0;
  float range_min = 0.f, range_max = 0.f;
  std::vector<float> ranges;
};

class LaserSimulator {
 public:
  LaserSimulator(const LaserConfig& config, uint32_t seed) : config_(config), rng_(seed) {}
  /** Scans the scene from the robot at base_pose (world frame). */
  void scan(const Scene& scene, const Pose2D& base_pose, LaserScanData* out);
  const LaserConfig& config() const { return config_; }

 private:
  LaserConfig config_;
  std::mt19937 rng_;
  std::normal_distribution<float> normal_{0.f, 1.f};
};

struct CameraConfig {
  int width = 640, height = 480;  // px
  /** Intrinsics: fx = fy from the horizontal field of view unless fx > 0; the principal point is
   *  the image centre ((w-1)/2, (h-1)/2) unless cx, cy >= 0. Pixel centres at integer coordinates. */
  double hfov_deg = 62.0;
  double fx = 0.0, fy = 0.0, cx = -1.0, cy = -1.0;
  /** Mount in base_link (m, rad): camera_link at (x, y, z), turned by yaw about z, then pitched
   *  by `pitch` about its y axis (positive: looking down, like the AZIMUT-3's Kinect). 0.2 rad:
   *  0.35 sees more floor but too few features for appearance loop closure (git history of README.md). */
  double x = 0.1, y = 0.0, z = 1.0, yaw = 0.0, pitch = 0.2;
  double rate = 15.0;              // Hz (15..30)
  double depth_min = 0.5, depth_max = 4.5;      // m; outside -> 0 (no depth)
  /** Depth noise std (m) = depth_noise_a + depth_noise_b * z^2 (grows with distance z). */
  double depth_noise_a = 0.001, depth_noise_b = 0.0019;
  double rgb_noise = 2.0;          // std of per-pixel colour noise (levels of 255)
  double render_distance = 40.0;   // m, farther surfaces are not drawn (background grey)
  /** Threads that render a frame's columns (1..16). Each column draws its noise from its own
   *  stream (the frame's draw and the column index), so the image is the same for any count. */
  int render_threads = 2;
  Status validate() const;
  /** Intrinsics and the optical frame's pose in base_link (z forward, x right, y down). */
  CameraModel model() const;
  /** camera_link (x forward, y left, z up) in base_link: the mount (x, y, z, yaw, pitch). */
  Rigid3 mount() const;
  /** The optical frame in camera_link (a fixed rotation, REP-103). */
  static Rigid3 opticalInLink();
};

/** A rendered frame: RGB (row-major, 3 bytes per pixel) and registered depth (mm, 0 = none). */
struct RgbdImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
  std::vector<uint16_t> depth_mm;
};

class ColumnLists;

class CameraRenderer {
 public:
  CameraRenderer(const CameraConfig& config, uint32_t seed);
  ~CameraRenderer();
  CameraRenderer(const CameraRenderer&) = delete;
  CameraRenderer& operator=(const CameraRenderer&) = delete;
  /** Renders the scene from the robot at base_pose (world frame); exposure multiplies brightness.
   *  Level camera: one 2D cast per column; pitched: each pixel's ray against the primitives whose
   *  projection covers its row in its column (ColumnLists). */
  void render(const Scene& scene, const Pose2D& base_pose, double exposure, RgbdImage* out);
  /** The reference for tests: the same image (same noise draws) with each pixel's ray cast against
   *  every primitive of its column's wedge of directions, at any pitch. Slower. */
  void renderReference(const Scene& scene, const Pose2D& base_pose, double exposure, RgbdImage* out);
  const CameraConfig& config() const { return config_; }
  const CameraModel& model() const { return model_; }

 private:
  struct Row {
    double den = 1.0;    // horizontal length of the pixel's ray per metre of optical depth
    double slope = 0.0;  // metres of descent per metre of horizontal travel (tan of the depression)
  };
  void writePixel(double depth, const float rgb[3], float shade, float gain, uint32_t* rng_state,
                  int u, int v, RgbdImage* out) const;
  CameraConfig config_;
  CameraModel model_;
  std::mt19937 rng_;
  std::vector<float> gauss_;  // table of N(0, 1) samples, indexed by a per-pixel xorshift
  std::vector<Row> rows_;     // per image row, from the pitch and the intrinsics
  enum class Mode { kReference, kColumnLists };
  struct Frame;  // the camera's pose and the casting mode of one frame (camera.cpp)
  void renderWith(Mode mode, const Scene& scene, const Pose2D& base_pose, double exposure, RgbdImage* out);
  /** One rendering thread's buffers. */
  struct Scratch {
    std::vector<RayHit> hits;
    Scene::Candidates candidates;
  };
  void renderColumns(const Scene& scene, const Frame& f, uint32_t frame_state, std::atomic<int>* next,
                     Scratch* scratch, RgbdImage* out);
  void renderColumn(const Scene& scene, const Frame& f, int u, uint32_t* rng_state, Scratch* scratch,
                    RgbdImage* out);
  std::vector<Scratch> scratch_;
  std::unique_ptr<ColumnLists> columns_;
};

/** The base pose of a sensor mounted at (x, y, yaw) on a robot at base_pose. */
Pose2D sensorPose(const Pose2D& base_pose, double x, double y, double yaw);

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
