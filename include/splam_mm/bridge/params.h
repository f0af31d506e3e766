// Reading the core's Config structs from ROS private parameters (voxblox style): each value's
// default is the struct's own in-class default, so there is one source of truth, validated once
// by the struct's validate().
#pragma once

#include <string>

#include <ros/node_handle.h>

#include "splam_mm/core/engine.h"
#include "splam_mm/core/vision/cloud_map.h"

namespace splam_mm {
namespace bridge {

/** Reads `name` into *value when set; the value already there is the default. */
template <typename T>
void readParam(const ros::NodeHandle& nh, const std::string& name, T* value) {
  nh.param(name, *value, *value);
}
void readParam(const ros::NodeHandle& nh, const std::string& name, float* value);

/** Every engine parameter of DESIGN.md §2 (and the rest of config/slam.yaml); then validate(). */
core::Status readEngineConfig(const ros::NodeHandle& nh, core::EngineConfig* config);
/** cloud/decimation, cloud/max_depth, cloud/voxel_size, octomap/resolution; then validate(). */
core::Status readCloudMapConfig(const ros::NodeHandle& nh, core::CloudMapConfig* config);

}  // namespace bridge
}  // namespace splam_mm
