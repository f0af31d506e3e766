// Helpers for memory tests: hand-built nodes and temporary database paths.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <string>

#include "splam_mm/core/memory/node.h"

namespace splam_mm {
namespace core {
namespace test {

inline Node makeNode(double x, double y, double theta, std::vector<WordId> words = {}) {
  Node n;
  n.pose = Pose2D(x, y, theta);
  n.stamp = x;
  for (WordId w : words) {
    VisualWord v;
    v.word_id = w;
    v.keypoint.x = static_cast<float>(w);
    v.point = Eigen::Vector3f(1.f, 2.f, static_cast<float>(w));
    v.has_point = true;
    v.descriptor = {uint8_t(w), 7, 9};
    n.words.push_back(v);
  }
  n.data.rgb_jpeg = {0xff, 0xd8, 1, 2, 3};
  n.data.depth_png = {0x89, 'P', 'N', 'G', 4, 5};
  n.data.scan.points = {Eigen::Vector2f(1.f, 0.f), Eigen::Vector2f(0.f, 2.5f)};
  n.data.scan.laser_pose = Pose2D(0.145, 0.0, 0.0);
  n.data.scan.max_range = 4.f;
  n.data.camera.fx = 525;
  n.data.camera.fy = 525;
  n.data.camera.cx = 319.5;
  n.data.camera.cy = 239.5;
  n.data.camera.width = 640;
  n.data.camera.height = 480;
  return n;
}

/** A unique path in the system temp folder, removed (with WAL files) on destruction. */
class TempDb {
 public:
  explicit TempDb(const std::string& tag) {
    path_ = "/tmp/splam_test_" + tag + "_" + std::to_string(::getpid()) + "_" +
            std::to_string(counter()++) + ".db";
    remove();
  }
  ~TempDb() { remove(); }
  const std::string& path() const { return path_; }

 private:
  static int& counter() {
    static int c = 0;
    return c;
  }
  void remove() {
    for (const char* suffix : {"", "-wal", "-shm"}) std::remove((path_ + suffix).c_str());
  }
  std::string path_;
};

}  // namespace test
}  // namespace core
}  // namespace splam_mm
