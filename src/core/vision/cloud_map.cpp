#include "splam_mm/core/vision/cloud_map.h"

#include <cmath>

#include <octomap/OcTree.h>

#include "splam_mm/core/geometry/rigid3.h"
#include "splam_mm/core/vision/image.h"

namespace splam_mm {
namespace core {

Status CloudMapConfig::validate() const {
  if (decimation < 1) return Status(StatusCode::kInvalidArgument, "parameter cloud/decimation must be >= 1");
  if (!(max_depth > 0.0)) return Status(StatusCode::kInvalidArgument, "parameter cloud/max_depth must be > 0 (m)");
  if (!(octomap_resolution > 0.0)) {
    return Status(StatusCode::kInvalidArgument, "parameter octomap/resolution must be > 0 (m)");
  }
  return Status::Ok();
}

Status cloudOfNode(const Node& node, const CloudMapConfig& config, std::vector<Eigen::Vector3f>* cloud) {
  cloud->clear();
  Status s = config.validate();
  if (!s.ok()) return s;
  const CameraModel& cam = node.data.camera;
  if (node.data.depth_png.empty() || !cam.isValid()) return Status::Ok();
  DepthImage depth;
  if (!(s = decodeDepth(node.data.depth_png, 1000.0, &depth)).ok()) return s;
  const Eigen::Matrix4d t = cam.local_transform.matrix();
  for (int v = 0; v < depth.height; v += config.decimation) {
    for (int u = 0; u < depth.width; u += config.decimation) {
      const float d = depth.meters[static_cast<size_t>(v) * depth.width + u];
      if (!(d > 0.f) || d > config.max_depth) continue;
      const Eigen::Vector4d p((u - cam.cx) * d / cam.fx, (v - cam.cy) * d / cam.fy, d, 1.0);
      cloud->push_back((t * p).head<3>().cast<float>());
    }
  }
  return Status::Ok();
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

Status writeOctoMap(const std::vector<PlacedCloud>& clouds, const CloudMapConfig& config,
                    const std::string& path, size_t* occupied) {
  Status s = config.validate();
  if (!s.ok()) return s;
  octomap::OcTree tree(config.octomap_resolution);
  for (const PlacedCloud& c : clouds) {
    if (!c.cloud || c.cloud->empty()) continue;
    const Rigid3 t = Rigid3::fromPose2D(c.pose);
    octomap::Pointcloud scan;
    for (const auto& p : *c.cloud) {
      const Eigen::Vector3d q = t * p.cast<double>();
      scan.push_back(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()));
    }
    const Eigen::Vector3d o = t * c.sensor.cast<double>();
    tree.insertPointCloud(scan, octomap::point3d(o.x(), o.y(), o.z()), config.max_depth + 1.0);
  }
  tree.updateInnerOccupancy();
  if (occupied) {
    *occupied = 0;
    for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) *occupied += tree.isNodeOccupied(*it);
  }
  if (!tree.writeBinary(path)) return Status(StatusCode::kIoError, "cannot write octomap '" + path + "'");
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
