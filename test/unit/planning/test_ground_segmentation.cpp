#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Geometry>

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

namespace {

// A 320x240 camera (hfov 62 deg) 1 m above the floor, pitched 0.2 rad down (the simulator's mount),
// looking along +x at a floor and a 0.3 m box at x in [2, 2.4], y in [-0.2, 0.2]; depth with the
// simulator's noise model (std 0.001 + 0.0019 z^2, seeded). Each pixel's true surface comes from
// the ray cast, independently of the segmentation.
enum class Surface { kNone, kFloor, kBox };

struct Rendered {
  DepthImage depth;
  CameraModel camera;
  std::vector<Surface> surface;
  std::vector<Eigen::Vector3f> truth;  // true hit point (base frame)
};

// Ray (origin o, direction d) against the axis-aligned box [lo, hi]: the entry distance or -1.
double hitBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  double t0 = 0.0, t1 = 1e9;
  for (int i = 0; i < 3; ++i) {
    if (std::fabs(d(i)) < 1e-12) {
      if (o(i) < lo(i) || o(i) > hi(i)) return -1.0;
      continue;
    }
    double a = (lo(i) - o(i)) / d(i), b = (hi(i) - o(i)) / d(i);
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return t0 <= t1 ? t0 : -1.0;
}

Rendered renderPitched(double noise_scale) {
  Rendered r;
  CameraModel& c = r.camera;
  c.width = 320;
  c.height = 240;
  c.fx = c.fy = 160.0 / std::tan(31.0 * M_PI / 180.0);
  c.cx = 159.5;
  c.cy = 119.5;
  Eigen::Matrix3d optical_to_level;  // optical x = -y, optical y = -z, optical z = x
  optical_to_level << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()).toRotationMatrix() * optical_to_level;
  c.local_transform = Rigid3(Eigen::Quaterniond(rotation), Eigen::Vector3d(0.1, 0, 1.0));
  r.depth.width = c.width;
  r.depth.height = c.height;
  r.depth.meters.assign(c.width * c.height, 0.0f);
  r.surface.assign(c.width * c.height, Surface::kNone);
  r.truth.assign(c.width * c.height, Eigen::Vector3f::Zero());
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Eigen::Vector3d o(0.1, 0, 1.0), lo(2.0, -0.2, 0.0), hi(2.4, 0.2, 0.3);
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      const Eigen::Vector3d ray_optical((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0);  // optical z = 1
      const Eigen::Vector3d d = rotation * ray_optical;
      const double t_floor = d.z() < 0 ? -o.z() / d.z() : -1.0, t_box = hitBox(o, d, lo, hi);
      double t = -1.0;
      Surface s = Surface::kNone;
      if (t_box > 0) t = t_box, s = Surface::kBox;
      else if (t_floor > 0) t = t_floor, s = Surface::kFloor;
      if (t <= 0 || t > 4.5) continue;  // t is the optical depth since ray_optical.z = 1
      const size_t i = static_cast<size_t>(v) * c.width + u;
      r.depth.meters[i] = static_cast<float>(t + noise_scale * (0.001 + 0.0019 * t * t) * gauss(rng));
      r.surface[i] = s;
      r.truth[i] = (o + t * d).cast<float>();
    }
  return r;
}

struct Counts {
  size_t floor = 0, floor_ground = 0, floor_obstacle = 0, box = 0, box_obstacle = 0;
};

// Classifies each decimated pixel's own point (recomputed here from its depth) by where it landed.
Counts countPitched(const Rendered& r, const GroundSegmentation& out, const GroundSegmentationConfig& config) {
  auto inside = [](const std::vector<Eigen::Vector3f>& set, const Eigen::Vector3f& p) {
    for (const auto& q : set)
      if ((q - p).squaredNorm() < 1e-10f) return true;
    return false;
  };
  Counts n;
  for (int v = 0; v < r.depth.height; v += config.decimation)
    for (int u = 0; u < r.depth.width; u += config.decimation) {
      const size_t i = static_cast<size_t>(v) * r.depth.width + u;
      const float d = r.depth.meters[i];
      if (r.surface[i] == Surface::kNone || d > config.max_depth) continue;
      const Eigen::Vector3f p = (r.camera.local_transform *
                                 Eigen::Vector3d((u - r.camera.cx) * d / r.camera.fx, (v - r.camera.cy) * d / r.camera.fy, d))
                                    .cast<float>();
      const Eigen::Vector3f& t = r.truth[i];
      if (r.surface[i] == Surface::kFloor) {
        // Floor farther than 0.15 m from the box's footprint: ground.
        if (t.x() > 1.85f && t.x() < 2.55f && std::fabs(t.y()) < 0.35f) continue;
        ++n.floor;
        n.floor_ground += inside(out.ground, p);
        n.floor_obstacle += inside(out.obstacles, p);
      } else if (t.z() >= config.min_obstacle_height + 0.02f) {  // box pixels clearly above that height
        ++n.box;
        n.box_obstacle += inside(out.obstacles, p);
      }
    }
  return n;
}

}  // namespace

TEST(GroundSegmentation, PitchedCameraDepthImageFloorIsGroundBoxIsObstacle) {
  GroundSegmentationConfig config;  // Z = 0.1 rad, U = 0.4 m, decimation 4, normal_step 4
  for (double noise : {0.0, 1.0}) {
    const Rendered r = renderPitched(noise);
    GroundSegmentation out;
    ASSERT_TRUE(segmentDepthImage(r.depth, r.camera, config, &out).ok());
    const Counts n = countPitched(r, out, config);
    ASSERT_GT(n.floor, 1000u);
    ASSERT_GT(n.box, 50u);
    // Noise-free: every floor pixel is ground and every box pixel is an obstacle; with the
    // simulator's noise at most 1 % of the floor is lost.
    if (noise == 0.0) {
      EXPECT_EQ(n.floor_ground, n.floor);
    } else {
      EXPECT_GE(n.floor_ground, 0.99 * n.floor) << n.floor_ground << " of " << n.floor;
    }
    EXPECT_EQ(n.box_obstacle, n.box);
    // The old pipeline (PCA over radius neighbourhoods of the decimated points), for comparison.
    std::vector<Eigen::Vector3f> points;
    ASSERT_TRUE(depthToBasePoints(r.depth, r.camera, config, &points).ok());
    GroundSegmentation pca;
    ASSERT_TRUE(segmentGround(points, config, &pca).ok());
    const Counts m = countPitched(r, pca, config);
    std::printf("noise x%.0f: grid normals: floor ground %zu / %zu, box obstacle %zu / %zu; "
                "radius PCA: floor ground %zu / %zu, box obstacle %zu / %zu\n",
                noise, n.floor_ground, n.floor, n.box_obstacle, n.box, m.floor_ground, m.floor, m.box_obstacle, m.box);
  }
  // Bad input: an image whose size does not match its data, a zero camera.
  Rendered r = renderPitched(0.0);
  config.min_obstacle_height = -1.0;
  EXPECT_FALSE(config.validate().ok());
  config = GroundSegmentationConfig();
  GroundSegmentation out;
  r.depth.meters.pop_back();
  EXPECT_EQ(segmentDepthImage(r.depth, r.camera, config, &out).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(segmentDepthImage(DepthImage(), r.camera, config, &out).code(), StatusCode::kInvalidArgument);
  config.normal_step = 0;
  EXPECT_FALSE(config.validate().ok());
}

// The patrol with obstacle detection blocked (issue 7): far floor pixels whose grid normal the depth
// noise tilts beyond Z were obstacles (about 1.5 per frame in the simulator, z within 0.02 m of the
// floor), and a depth-layer mark stays until the floor under it is seen again, so they accumulated
// in the corridor. Points below obstacles/min_obstacle_height are never obstacles: no floor pixel
// may become one at the simulator's noise (the pixels of the 0.3 m box stay obstacles).
TEST(GroundSegmentation, NoisyFarFloorNeverBecomesAnObstacle) {
  GroundSegmentationConfig config;
  size_t floor = 0, floor_obstacles = 0, box = 0, box_obstacles = 0;
  {
    const Rendered r = renderPitched(1.0);
    GroundSegmentation out;
    ASSERT_TRUE(segmentDepthImage(r.depth, r.camera, config, &out).ok());
    const Counts n = countPitched(r, out, config);
    floor += n.floor;
    floor_obstacles += n.floor_obstacle;
    box += n.box;
    box_obstacles += n.box_obstacle;
  }
  ASSERT_GT(floor, 1000u);
  EXPECT_EQ(floor_obstacles, 0u) << "floor pixels classified as obstacles, of " << floor;
  EXPECT_EQ(box_obstacles, box);
  std::printf("floor pixels as obstacles: %zu of %zu; box pixels as obstacles: %zu of %zu\n", floor_obstacles, floor,
              box_obstacles, box);
}
