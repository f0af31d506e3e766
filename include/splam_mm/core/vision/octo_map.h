// OctoMap of the map's RGB-D points (octomap::OcTree behind a pointer, so that OctoMap's headers
// stay out of every public header): built from placed clouds, read as occupied cells for display,
// written as a .bt file. Not thread-safe; build it on one thread.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/geometry/pose2d.h"
#include "splam_mm/core/vision/cloud_map.h"

namespace splam_mm {
namespace core {

/** One occupied leaf of the tree (after pruning, a leaf above the finest depth stands for a
 *  uniformly occupied cube of 8^(max depth - depth) finest cells). */
struct OccupiedCell {
  Eigen::Vector3f center = Eigen::Vector3f::Zero();  // m, map frame
  float size = 0.f;                                  // m, side of the cube
  int depth = 0;                                     // 0 (root) .. treeDepth()
};

class OctoMap {
 public:
  /** `resolution` (m) must be > 0 (validated by CloudMapConfig). */
  explicit OctoMap(double resolution);
  ~OctoMap();
  OctoMap(const OctoMap&) = delete;
  OctoMap& operator=(const OctoMap&) = delete;

  /** Inserts the points of a base-frame cloud at `pose` as rays from the sensor (free space along
   *  each ray, occupied at its end), rays longer than max_range (m) are cut. */
  void insert(const Pose2D& pose, const std::vector<Eigen::Vector3f>& cloud, const Eigen::Vector3f& sensor,
              double max_range);
  void insert(const Pose2D& pose, const ColoredCloud& cloud, const Eigen::Vector3f& sensor, double max_range);
  /** Updates the inner nodes and prunes uniform subtrees: call after the last insert. */
  void finish();

  std::vector<OccupiedCell> occupiedCells() const;
  size_t occupiedLeaves() const;
  size_t leaves() const;
  double resolution() const;
  /** The finest depth (16 in OctoMap). */
  int treeDepth() const;
  /** Side of a cell at `depth` (m): resolution * 2^(treeDepth - depth). */
  double cellSize(int depth) const;
  /** Writes the binary (.bt) form. */
  Status write(const std::string& path) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace core
}  // namespace splam_mm
