// Helpers of the vision tests: seeded synthetic descriptors and the real RGB-D frames of
// SPLAM_DATA_DIR/rgbd_frames (read in place).
#pragma once

#include <algorithm>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "splam_mm/core/memory/node.h"
#include "splam_mm/core/vision/image.h"

namespace vision_test {

using splam_mm::core::CameraModel;
using splam_mm::core::DepthImage;
using splam_mm::core::ImageU8;
using splam_mm::core::VisualWord;

inline std::string dataDir() { return std::string(SPLAM_DATA_DIR) + "/rgbd_frames/"; }

/** A random SIFT-like descriptor (128 bytes, uniform 0..255). */
inline std::vector<uint8_t> randomDescriptor(std::mt19937* rng, int bytes = 128) {
  std::uniform_int_distribution<int> u(0, 255);
  std::vector<uint8_t> d(bytes);
  for (auto& v : d) v = static_cast<uint8_t>(u(*rng));
  return d;
}

/** `d` with each byte moved by at most +-amplitude (clamped). */
inline std::vector<uint8_t> perturb(const std::vector<uint8_t>& d, std::mt19937* rng,
                                    int amplitude = 3) {
  std::uniform_int_distribution<int> u(-amplitude, amplitude);
  std::vector<uint8_t> out(d);
  for (auto& v : out) v = static_cast<uint8_t>(std::min(255, std::max(0, v + u(*rng))));
  return out;
}

inline std::vector<VisualWord> wordsFrom(const std::vector<std::vector<uint8_t>>& descriptors) {
  std::vector<VisualWord> w(descriptors.size());
  for (size_t i = 0; i < descriptors.size(); ++i) w[i].descriptor = descriptors[i];
  return w;
}

struct Frame {
  ImageU8 image;
  DepthImage depth;
  CameraModel camera;
  bool ok = false;
};

/** Reads an rtabmap_gtest_rgbd frame ("17" or "154"): JPEG, 16-bit depth (mm), calibration. */
Frame loadRtabmapFrame(const std::string& name);
/** Reads a TUM fr1/xyz frame; with_depth pairs it with the only depth image (scale 5000). */
Frame loadTumFrame(const std::string& rgb_stamp, bool with_depth);
/** Keeps the window (x, y, w, h) of a frame; the camera's principal point moves with it. */
Frame cropFrame(const Frame& f, int x, int y, int w, int h);

}  // namespace vision_test
