// 3D maps from the RGB-D data of the nodes (DESIGN.md §1 step 8): point clouds in the map frame
// (plain or coloured, voxel-filtered) and an OctoMap (see octo_map.h; OctoMap types stay out of
// the headers).
#pragma once

#include <cstdint>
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
  /** `cloud/max_depth` (m): farther depth is ignored (noise grows with distance); also the
   *  OctoMap's maximum ray length (+1 m). */
  double max_depth = 4.0;
  /** `cloud/voxel_size` (m): the map cloud keeps one point per voxel (mean position and colour of
   *  its points); 0 keeps every point. */
  double voxel_size = 0.05;
  /** `octomap/resolution` (m). */
  double octomap_resolution = 0.05;
  Status validate() const;
};

/** The node's depth points in its base frame (decoded from depth_png with its camera model). An
 *  empty cloud when the node has no depth or no valid camera. */
Status cloudOfNode(const Node& node, const CloudMapConfig& config, std::vector<Eigen::Vector3f>* cloud);

struct ColoredPoint {
  Eigen::Vector3f p = Eigen::Vector3f::Zero();  // m
  uint8_t r = 0, g = 0, b = 0;
};
using ColoredCloud = std::vector<ColoredPoint>;

/** Grey (kNoColour) of the points of a node that has depth but no colour image. */
constexpr uint8_t kNoColour = 200;

/** cloudOfNode with the colour of each point's pixel in rgb_jpeg (scaled when the colour image
 *  and the depth image differ in size; grey kNoColour when there is no colour image). */
Status coloredCloudOfNode(const Node& node, const CloudMapConfig& config, ColoredCloud* cloud);

/** One point per voxel of side `voxel_size` (m; cells [k s, (k+1) s) on each axis): the mean
 *  position and the mean colour (rounded) of its points, voxels in increasing (x, y, z) index
 *  order. voxel_size <= 0 returns the cloud unchanged. */
ColoredCloud voxelFilter(const ColoredCloud& cloud, double voxel_size);

struct PlacedCloud {
  Pose2D pose;  // base pose in the map frame
  const std::vector<Eigen::Vector3f>* cloud = nullptr;  // base frame
  Eigen::Vector3f sensor = Eigen::Vector3f::Zero();     // camera position in the base frame
};

struct PlacedColoredCloud {
  Pose2D pose;                          // base pose in the map frame
  const ColoredCloud* cloud = nullptr;  // base frame
  Eigen::Vector3f sensor = Eigen::Vector3f::Zero();  // camera position in the base frame
};

/** Every cloud moved to the map frame, concatenated. */
std::vector<Eigen::Vector3f> mapCloud(const std::vector<PlacedCloud>& clouds);
/** The same for coloured clouds, then voxelFilter(voxel_size). */
ColoredCloud mapColoredCloud(const std::vector<PlacedColoredCloud>& clouds, double voxel_size);

/** Builds an OctoMap (rays from each camera position) and writes it to `path` (.bt). Reports the
 *  number of occupied leaves. */
Status writeOctoMap(const std::vector<PlacedCloud>& clouds, const CloudMapConfig& config,
                    const std::string& path, size_t* occupied = nullptr);

}  // namespace core
}  // namespace splam_mm
