#include "splam_mm/core/vision/octo_map.h"

#include <octomap/OcTree.h>

#include "splam_mm/core/geometry/rigid3.h"

namespace splam_mm {
namespace core {

struct OctoMap::Impl {
  explicit Impl(double resolution) : tree(resolution) {}
  octomap::OcTree tree;

  template <typename Points, typename Get>
  void insert(const Pose2D& pose, const Points& cloud, const Eigen::Vector3f& sensor, double max_range,
              Get get) {
    if (cloud.empty()) return;
    const Rigid3 t = Rigid3::fromPose2D(pose);
    octomap::Pointcloud scan;
    scan.reserve(cloud.size());
    for (const auto& p : cloud) {
      const Eigen::Vector3f& b = get(p);
      if (!b.allFinite()) continue;
      const Eigen::Vector3d q = t * b.cast<double>();
      scan.push_back(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()));
    }
    const Eigen::Vector3d o = t * sensor.cast<double>();
    // discretize: one ray per end voxel (points of a node often share voxels); lazy: finish() updates.
    tree.insertPointCloud(scan, octomap::point3d(o.x(), o.y(), o.z()), max_range, true, true);
  }
};

OctoMap::OctoMap(double resolution) : impl_(new Impl(resolution)) {}
OctoMap::~OctoMap() = default;

void OctoMap::insert(const Pose2D& pose, const std::vector<Eigen::Vector3f>& cloud, const Eigen::Vector3f& sensor,
                     double max_range) {
  impl_->insert(pose, cloud, sensor, max_range, [](const Eigen::Vector3f& p) -> const Eigen::Vector3f& { return p; });
}

void OctoMap::insert(const Pose2D& pose, const ColoredCloud& cloud, const Eigen::Vector3f& sensor, double max_range) {
  impl_->insert(pose, cloud, sensor, max_range, [](const ColoredPoint& p) -> const Eigen::Vector3f& { return p.p; });
}

void OctoMap::finish() {
  impl_->tree.updateInnerOccupancy();
  impl_->tree.prune();
}

std::vector<OccupiedCell> OctoMap::occupiedCells() const {
  std::vector<OccupiedCell> cells;
  const octomap::OcTree& tree = impl_->tree;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    OccupiedCell c;
    c.center = Eigen::Vector3f(it.getX(), it.getY(), it.getZ());
    c.size = static_cast<float>(it.getSize());
    c.depth = static_cast<int>(it.getDepth());
    cells.push_back(c);
  }
  return cells;
}

size_t OctoMap::occupiedLeaves() const {
  size_t n = 0;
  for (auto it = impl_->tree.begin_leafs(); it != impl_->tree.end_leafs(); ++it) n += impl_->tree.isNodeOccupied(*it);
  return n;
}

size_t OctoMap::leaves() const { return impl_->tree.getNumLeafNodes(); }
double OctoMap::resolution() const { return impl_->tree.getResolution(); }
int OctoMap::treeDepth() const { return static_cast<int>(impl_->tree.getTreeDepth()); }
double OctoMap::cellSize(int depth) const {
  const int d = depth < 0 ? 0 : (depth > treeDepth() ? treeDepth() : depth);
  return impl_->tree.getNodeSize(static_cast<unsigned>(d));
}

Status OctoMap::write(const std::string& path) const {
  // The binary form keeps the maximum-likelihood state of each leaf; finish() already pruned the tree.
  if (!impl_->tree.writeBinaryConst(path)) {
    return Status(StatusCode::kIoError, "cannot write octomap '" + path + "'");
  }
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
