#include "vision_test_util.h"

#include <opencv2/core/persistence.hpp>

#include "splam_mm/core/geometry/rigid3.h"

namespace vision_test {

using splam_mm::core::readDepthFile;
using splam_mm::core::readImageFile;
using splam_mm::core::Rigid3;

Frame loadRtabmapFrame(const std::string& name) {
  Frame f;
  const std::string base = dataDir() + "rtabmap_gtest_rgbd/";
  if (!readImageFile(base + "rgb/" + name + ".jpg", &f.image).ok()) return f;
  if (!readDepthFile(base + "depth/" + name + ".png", 1000.0, &f.depth).ok()) return f;
  cv::FileStorage fs(base + "calib/" + name + ".yaml", cv::FileStorage::READ);
  if (!fs.isOpened()) return f;
  // Plain YAML maps (rows, cols, data), not OpenCV matrices.
  std::vector<double> k, lt;
  fs["camera_matrix"]["data"] >> k;
  fs["local_transform"]["data"] >> lt;
  if (k.size() != 9 || lt.size() != 12) return f;
  f.camera.fx = k[0];
  f.camera.fy = k[4];
  f.camera.cx = k[2];
  f.camera.cy = k[5];
  f.camera.width = static_cast<int>(fs["image_width"]);
  f.camera.height = static_cast<int>(fs["image_height"]);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = lt[r * 4 + c];
  f.camera.local_transform = Rigid3::fromMatrix(m);
  f.ok = true;
  return f;
}

Frame loadTumFrame(const std::string& rgb_stamp, bool with_depth) {
  Frame f;
  const std::string base = dataDir() + "tum_fr1xyz/";
  if (!readImageFile(base + "rgb/" + rgb_stamp + ".png", &f.image).ok()) return f;
  if (with_depth && !readDepthFile(base + "depth/1305031102.226738.png", 5000.0, &f.depth).ok()) {
    return f;
  }
  f.camera.fx = 517.3;
  f.camera.fy = 516.5;
  f.camera.cx = 318.6;
  f.camera.cy = 255.3;
  f.camera.width = f.image.width;
  f.camera.height = f.image.height;
  f.ok = true;
  return f;
}

Frame cropFrame(const Frame& f, int x, int y, int w, int h) {
  Frame out = f;
  out.image.width = w;
  out.image.height = h;
  out.image.data.assign(static_cast<size_t>(w) * h * f.image.channels, 0);
  const int ch = f.image.channels;
  for (int r = 0; r < h; ++r) {
    const uint8_t* src =
        f.image.data.data() + (static_cast<size_t>(r + y) * f.image.width + x) * ch;
    std::copy(src, src + static_cast<size_t>(w) * ch,
              out.image.data.begin() + static_cast<size_t>(r) * w * ch);
  }
  if (!f.depth.empty()) {
    out.depth.width = w;
    out.depth.height = h;
    out.depth.meters.assign(static_cast<size_t>(w) * h, 0.f);
    for (int r = 0; r < h; ++r) {
      for (int c = 0; c < w; ++c) {
        out.depth.meters[static_cast<size_t>(r) * w + c] =
            f.depth.meters[static_cast<size_t>(r + y) * f.depth.width + c + x];
      }
    }
  }
  out.camera.cx = f.camera.cx - x;
  out.camera.cy = f.camera.cy - y;
  out.camera.width = w;
  out.camera.height = h;
  return out;
}

}  // namespace vision_test
