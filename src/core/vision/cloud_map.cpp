#include "splam_mm/core/vision/cloud_map.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "splam_mm/core/geometry/rigid3.h"
#include "splam_mm/core/vision/image.h"
#include "splam_mm/core/vision/octo_map.h"

namespace splam_mm {
namespace core {
namespace {

/** Back-projects the node's decimated depth pixels: base-frame points and their pixel (u, v). */
Status backProject(const Node& node, const CloudMapConfig& config, std::vector<Eigen::Vector3f>* cloud,
                   std::vector<Eigen::Vector2i>* pixels, int* width, int* height) {
  cloud->clear();
  pixels->clear();
  Status s = config.validate();
  if (!s.ok()) return s;
  const CameraModel& cam = node.data.camera;
  if (node.data.depth_png.empty() || !cam.isValid()) return Status::Ok();
  DepthImage depth;
  if (!(s = decodeDepth(node.data.depth_png, 1000.0, &depth)).ok()) return s;
  *width = depth.width;
  *height = depth.height;
  const Eigen::Matrix4d t = cam.local_transform.matrix();
  for (int v = 0; v < depth.height; v += config.decimation) {
    for (int u = 0; u < depth.width; u += config.decimation) {
      const float d = depth.meters[static_cast<size_t>(v) * depth.width + u];
      if (!(d > 0.f) || d > config.max_depth) continue;
      const Eigen::Vector4d p((u - cam.cx) * d / cam.fx, (v - cam.cy) * d / cam.fy, d, 1.0);
      cloud->push_back((t * p).head<3>().cast<float>());
      pixels->emplace_back(u, v);
    }
  }
  return Status::Ok();
}

}  // namespace

Status CloudMapConfig::validate() const {
  if (decimation < 1) return Status(StatusCode::kInvalidArgument, "parameter cloud/decimation must be >= 1");
  if (!(max_depth > 0.0)) return Status(StatusCode::kInvalidArgument, "parameter cloud/max_depth must be > 0 (m)");
  if (!(voxel_size >= 0.0)) {
    return Status(StatusCode::kInvalidArgument, "parameter cloud/voxel_size must be >= 0 (m)");
  }
  if (!(octomap_resolution > 0.0)) {
    return Status(StatusCode::kInvalidArgument, "parameter octomap/resolution must be > 0 (m)");
  }
  return Status::Ok();
}

Status cloudOfNode(const Node& node, const CloudMapConfig& config, std::vector<Eigen::Vector3f>* cloud) {
  std::vector<Eigen::Vector2i> pixels;
  int w = 0, h = 0;
  return backProject(node, config, cloud, &pixels, &w, &h);
}

Status coloredCloudOfNode(const Node& node, const CloudMapConfig& config, ColoredCloud* cloud) {
  cloud->clear();
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector2i> pixels;
  int w = 0, h = 0;
  Status s = backProject(node, config, &points, &pixels, &w, &h);
  if (!s.ok() || points.empty()) return s;
  ImageU8 rgb;
  if (!node.data.rgb_jpeg.empty() && !(s = decodeImage(node.data.rgb_jpeg, &rgb)).ok()) return s;
  cloud->resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    ColoredPoint& c = (*cloud)[i];
    c.p = points[i];
    if (rgb.empty()) {
      c.r = c.g = c.b = kNoColour;
      continue;
    }
    const int u = std::min(rgb.width - 1, pixels[i].x() * rgb.width / w);
    const int v = std::min(rgb.height - 1, pixels[i].y() * rgb.height / h);
    const uint8_t* px = &rgb.data[(static_cast<size_t>(v) * rgb.width + u) * rgb.channels];
    if (rgb.channels == 1) {
      c.r = c.g = c.b = px[0];
    } else {  // BGR or BGRA
      c.b = px[0];
      c.g = px[1];
      c.r = px[2];
    }
  }
  return Status::Ok();
}

ColoredCloud voxelFilter(const ColoredCloud& cloud, double voxel_size) {
  if (!(voxel_size > 0.0)) return cloud;
  struct Sum {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    double r = 0, g = 0, b = 0;
    size_t n = 0;
  };
  std::map<std::tuple<int64_t, int64_t, int64_t>, Sum> voxels;
  for (const ColoredPoint& c : cloud) {
    if (!c.p.allFinite()) continue;
    const auto key = std::make_tuple(static_cast<int64_t>(std::floor(c.p.x() / voxel_size)),
                                     static_cast<int64_t>(std::floor(c.p.y() / voxel_size)),
                                     static_cast<int64_t>(std::floor(c.p.z() / voxel_size)));
    Sum& s = voxels[key];
    s.p += c.p.cast<double>();
    s.r += c.r;
    s.g += c.g;
    s.b += c.b;
    ++s.n;
  }
  ColoredCloud out;
  out.reserve(voxels.size());
  for (const auto& kv : voxels) {
    const Sum& s = kv.second;
    const double n = static_cast<double>(s.n);
    ColoredPoint c;
    c.p = (s.p / n).cast<float>();
    c.r = static_cast<uint8_t>(std::lround(s.r / n));
    c.g = static_cast<uint8_t>(std::lround(s.g / n));
    c.b = static_cast<uint8_t>(std::lround(s.b / n));
    out.push_back(c);
  }
  return out;
}

std::vector<Eigen::Vector3f> mapCloud(const std::vector<PlacedCloud>& clouds) {
  std::vector<Eigen::Vector3f> out;
  for (const PlacedCloud& c : clouds) {
    if (!c.cloud) continue;
    const Rigid3 t = Rigid3::fromPose2D(c.pose);
    for (const auto& p : *c.cloud) out.push_back((t * p.cast<double>()).cast<float>());
  }
  return out;
}

ColoredCloud mapColoredCloud(const std::vector<PlacedColoredCloud>& clouds, double voxel_size) {
  ColoredCloud out;
  for (const PlacedColoredCloud& c : clouds) {
    if (!c.cloud) continue;
    const Rigid3 t = Rigid3::fromPose2D(c.pose);
    for (ColoredPoint p : *c.cloud) {
      p.p = (t * p.p.cast<double>()).cast<float>();
      out.push_back(p);
    }
  }
  return voxelFilter(out, voxel_size);
}

Status writeOctoMap(const std::vector<PlacedCloud>& clouds, const CloudMapConfig& config,
                    const std::string& path, size_t* occupied) {
  Status s = config.validate();
  if (!s.ok()) return s;
  OctoMap tree(config.octomap_resolution);
  for (const PlacedCloud& c : clouds) {
    if (c.cloud) tree.insert(c.pose, *c.cloud, c.sensor, config.max_depth + 1.0);
  }
  tree.finish();
  if (occupied) *occupied = tree.occupiedLeaves();
  return tree.write(path);
}

}  // namespace core
}  // namespace splam_mm
