#include "splam_mm/core/planning/ground_segmentation.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Eigenvalues>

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
  if (!(min_obstacle_height >= 0.0 && min_obstacle_height <= max_ground_height)) {
    return Status(StatusCode::kInvalidArgument, "obstacles/min_obstacle_height must be in [0, max_ground_height]");
  }
  if (!(normal_radius > 0.0 && std::isfinite(normal_radius))) {
    return Status(StatusCode::kInvalidArgument, "obstacles/normal_radius must be > 0");
  }
  if (min_neighbors < 3) return Status(StatusCode::kInvalidArgument, "obstacles/min_neighbors must be >= 3");
  if (decimation < 1) return Status(StatusCode::kInvalidArgument, "obstacles/decimation must be >= 1");
  if (!(max_depth > 0.0)) return Status(StatusCode::kInvalidArgument, "obstacles/max_depth must be > 0");
  if (normal_step < 1) return Status(StatusCode::kInvalidArgument, "obstacles/normal_step must be >= 1");
  if (!(max_depth_jump > 0.0)) return Status(StatusCode::kInvalidArgument, "obstacles/max_depth_jump must be > 0");
  return Status::Ok();
}

namespace {

/** The organized grid of base-frame points of one depth image, each pixel's point computed once
 *  (a normal window visits a pixel about (2 normal_step + 1)^2 / decimation^2 times). */
class DepthGrid {
 public:
  DepthGrid(const DepthImage& depth, const CameraModel& camera, const GroundSegmentationConfig& config)
      : depth_(depth), config_(config), points_(static_cast<size_t>(depth.width) * depth.height) {
    for (int v = 0; v < depth.height; ++v) {
      for (int u = 0; u < depth.width; ++u) {
        if (!valid(u, v)) continue;
        const double d = at(u, v);
        const Eigen::Vector3d optical((u - camera.cx) * d / camera.fx, (v - camera.cy) * d / camera.fy, d);
        points_[index(u, v)] = (camera.local_transform * optical).cast<float>();
      }
    }
  }

  bool valid(int u, int v) const {
    if (u < 0 || v < 0 || u >= depth_.width || v >= depth_.height) return false;
    const float d = at(u, v);
    return d > 0.0f && d <= config_.max_depth;
  }
  float at(int u, int v) const { return depth_.meters[index(u, v)]; }
  /** The base-frame point of a valid pixel. */
  const Eigen::Vector3f& point(int u, int v) const { return points_[index(u, v)]; }
  /** Unit normal of the pixels within normal_step of (u, v) on the same surface (no depth edge
   *  between them and the centre): the smallest-eigenvalue direction of their covariance (a
   *  least-squares plane); false with fewer than min_neighbors of them. */
  bool normal(int u, int v, Eigen::Vector3f* n) const {
    const int s = config_.normal_step;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    int count = 0;
    const float centre = at(u, v);
    const double jump = config_.max_depth_jump * centre;
    for (int nv = std::max(0, v - s); nv <= std::min(depth_.height - 1, v + s); ++nv) {
      for (int nu = std::max(0, u - s); nu <= std::min(depth_.width - 1, u + s); ++nu) {
        if (!valid(nu, nv) || !(std::fabs(at(nu, nv) - centre) <= jump)) continue;  // across an edge
        const Eigen::Vector3d q = point(nu, nv).cast<double>();
        sum += q;
        outer += q * q.transpose();
        ++count;
      }
    }
    if (count < config_.min_neighbors) return false;
    const Eigen::Vector3d mean = sum / count;
    const Eigen::Matrix3d covariance = outer / count - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
    if (solver.info() != Eigen::Success || !(solver.eigenvalues()(1) > 1e-12)) return false;  // collinear
    *n = solver.eigenvectors().col(0).cast<float>();
    return n->allFinite();
  }

 private:
  size_t index(int u, int v) const { return static_cast<size_t>(v) * depth_.width + u; }
  const DepthImage& depth_;
  const GroundSegmentationConfig& config_;
  std::vector<Eigen::Vector3f> points_;  // valid pixels only; base frame (m)
};

/** Ground if low and (vertical normal or no reliable normal); else an obstacle unless below min_obstacle_height. */
void classify(const Eigen::Vector3f& p, bool reliable, float nz, const GroundSegmentationConfig& config,
              GroundSegmentation* out) {
  const bool low = p.z() <= config.max_ground_height;
  const bool vertical_normal = reliable && std::fabs(nz) >= std::cos(config.ground_max_angle);
  if (low && (vertical_normal || !reliable)) out->ground.push_back(p);
  else if (p.z() >= config.min_obstacle_height) out->obstacles.push_back(p);
}

}  // namespace

Status segmentDepthImage(const DepthImage& depth, const CameraModel& camera, const GroundSegmentationConfig& config,
                         GroundSegmentation* out) {
  *out = GroundSegmentation();
  Status st = config.validate();
  if (!st.ok()) return st;
  if (depth.empty() || !depth.isConsistent() || !camera.isValid()) {
    return Status(StatusCode::kInvalidArgument, "depth image or camera model is empty or inconsistent");
  }
  const DepthGrid grid(depth, camera, config);
  for (int v = 0; v < depth.height; v += config.decimation) {
    for (int u = 0; u < depth.width; u += config.decimation) {
      if (!grid.valid(u, v)) continue;
      const Eigen::Vector3f p = grid.point(u, v);
      if (!p.allFinite() || p.z() > config.max_height) continue;
      if (p.z() > config.max_ground_height) {  // an obstacle whatever its normal (classify)
        out->obstacles.push_back(p);
        continue;
      }
      Eigen::Vector3f n;
      const bool reliable = grid.normal(u, v, &n);
      classify(p, reliable, reliable ? n.z() : 0.0f, config, out);
    }
  }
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
  std::vector<int> neighbors;
  std::vector<float> distances;
  for (size_t i = 0; i < cloud->size(); ++i) {
    const pcl::PointXYZ& p = (*cloud)[i];
    const float nz = normals[i].normal_z;
    bool reliable = std::isfinite(nz);
    if (reliable) reliable = tree->radiusSearch(p, config.normal_radius, neighbors, distances) >= config.min_neighbors;
    classify(Eigen::Vector3f(p.x, p.y, p.z), reliable, nz, config, out);
  }
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
