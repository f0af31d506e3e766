#include "splam_mm/core/planning/ground_segmentation.h"

#include <cmath>

#include <pcl/features/normal_3d.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

namespace splam_mm {
namespace core {

Status GroundSegmentationConfig::validate() const {
  if (!(ground_max_angle >= 0.0 && ground_max_angle <= M_PI / 2)) {
    return Status(StatusCode::kInvalidArgument, "obstacles/ground_max_angle must be in [0, pi/2]");
  }
  if (!(std::isfinite(max_height) && std::isfinite(max_ground_height) && max_ground_height < max_height)) {
    return Status(StatusCode::kInvalidArgument, "obstacles/max_ground_height must be < obstacles/max_height");
  }
  if (!(normal_radius > 0.0 && std::isfinite(normal_radius))) {
    return Status(StatusCode::kInvalidArgument, "obstacles/normal_radius must be > 0");
  }
  if (min_neighbors < 3) return Status(StatusCode::kInvalidArgument, "obstacles/min_neighbors must be >= 3");
  if (decimation < 1) return Status(StatusCode::kInvalidArgument, "obstacles/decimation must be >= 1");
  if (!(max_depth > 0.0)) return Status(StatusCode::kInvalidArgument, "obstacles/max_depth must be > 0");
  return Status::Ok();
}

Status depthToBasePoints(const DepthImage& depth, const CameraModel& camera, const GroundSegmentationConfig& config,
                         std::vector<Eigen::Vector3f>* points) {
  points->clear();
  Status st = config.validate();
  if (!st.ok()) return st;
  if (depth.empty() || !depth.isConsistent() || !camera.isValid()) {
    return Status(StatusCode::kInvalidArgument, "depth image or camera model is empty or inconsistent");
  }
  for (int v = 0; v < depth.height; v += config.decimation) {
    for (int u = 0; u < depth.width; u += config.decimation) {
      const float d = depth.meters[static_cast<size_t>(v) * depth.width + u];
      if (!(d > 0.0f) || d > config.max_depth) continue;
      const Eigen::Vector3d optical((u - camera.cx) * d / camera.fx, (v - camera.cy) * d / camera.fy, d);
      points->push_back((camera.local_transform * optical).cast<float>());
    }
  }
  return Status::Ok();
}

Status segmentGround(const std::vector<Eigen::Vector3f>& points, const GroundSegmentationConfig& config,
                     GroundSegmentation* out) {
  *out = GroundSegmentation();
  Status st = config.validate();
  if (!st.ok()) return st;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : points) {
    if (p.allFinite() && p.z() <= config.max_height) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  if (cloud->empty()) return Status::Ok();
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  estimation.setInputCloud(cloud);
  estimation.setSearchMethod(tree);
  estimation.setRadiusSearch(config.normal_radius);
  pcl::PointCloud<pcl::Normal> normals;
  estimation.compute(normals);
  const double min_cos = std::cos(config.ground_max_angle);
  std::vector<int> neighbors;
  std::vector<float> distances;
  for (size_t i = 0; i < cloud->size(); ++i) {
    const pcl::PointXYZ& p = (*cloud)[i];
    const Eigen::Vector3f point(p.x, p.y, p.z);
    const bool low = p.z <= config.max_ground_height;
    const float nz = normals[i].normal_z;
    bool reliable = std::isfinite(nz);
    if (reliable) reliable = tree->radiusSearch(p, config.normal_radius, neighbors, distances) >= config.min_neighbors;
    const bool vertical_normal = reliable && std::fabs(nz) >= min_cos;
    const bool ground = low && (vertical_normal || !reliable);
    (ground ? out->ground : out->obstacles).push_back(point);
  }
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
