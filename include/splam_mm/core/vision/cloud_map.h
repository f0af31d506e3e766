// 3D maps from the RGB-D data of the nodes (DESIGN.md §1 step 8): point clouds in the map frame and
// an OctoMap (written as a .bt file; OctoMap types stay out of this header).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/memory/node.h"

namespace splam_mm {
namespace core {

struct CloudMapConfig {
  /** `cloud/decimation`: one pixel of every decimation x decimation block. */
  int decimation = 8;
  /** `cloud/max_depth` (m): farther depth is ignored (noise grows with distance). */
  double max_depth = 4.0;
  /** `octomap/resolution` (m). */
  double octomap_resolution = 0.05;
  Status validate() const;
};

/** The node's depth points in its base frame (decoded from depth_png with its camera model). An
 *  empty cloud when the node has no depth or no valid camera. */
Status cloudOfNode(const Node& node, const CloudMapConfig& config, std::vector<Eigen::Vector3f>* cloud);

struct PlacedCloud {
  Pose2D pose;  // base pose in the map frame
  const std::vector<Eigen::Vector3f>* cloud = nullptr;  // base frame
  Eigen::Vector3f sensor = Eigen::Vector3f::Zero();     // camera position in the base frame
};

/** Every cloud moved to the map frame, concatenated. */
std::vector<Eigen::Vector3f> mapCloud(const std::vector<PlacedCloud>& clouds);

/** Builds an OctoMap (rays from each camera position) and writes it to `path` (.bt). Reports the
 *  number of occupied leaves. */
Status writeOctoMap(const std::vector<PlacedCloud>& clouds, const CloudMapConfig& config,
                    const std::string& path, size_t* occupied = nullptr);

}  // namespace core
}  // namespace splam_mm
