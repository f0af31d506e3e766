// Reading the core's Config structs from ROS private parameters (voxblox style): each value's
// default is the struct's own in-class default, so there is one source of truth, validated once
// by the struct's validate().
#pragma once

#include <functional>
#include <string>

#include <ros/node_handle.h>

#include "splam_mm/core/engine.h"
#include "splam_mm/core/vision/cloud_map.h"

namespace splam_mm {
namespace bridge {

/** Sees every parameter read through readParam: its name (relative to the node handle) and the
 *  value readParam leaves, i.e. the Config default when the parameter is unset (bool as true/false,
 *  numbers as %.10g, floats as %.7g). For tests and tools: the check of docs/ros_api.md's defaults
 *  (test/docs/test_ros_api_defaults.cpp). None by default; not synchronized: set it before
 *  reading, clear it (an empty function) after. */
using ParamObserver = std::function<void(const std::string& name, const std::string& value)>;
void setParamObserver(ParamObserver observer);

namespace detail {
const ParamObserver& paramObserver();
std::string paramText(bool v);
std::string paramText(int v);
std::string paramText(double v);
std::string paramText(const std::string& v);
}  // namespace detail

/** Reads `name` into *value when set; the value already there is the default. */
template <typename T>
void readParam(const ros::NodeHandle& nh, const std::string& name, T* value) {
  nh.param(name, *value, *value);
  if (detail::paramObserver()) detail::paramObserver()(name, detail::paramText(*value));
}
void readParam(const ros::NodeHandle& nh, const std::string& name, float* value);

/** Every engine parameter of DESIGN.md §2 (and the rest of config/slam.yaml); then validate(). */
core::Status readEngineConfig(const ros::NodeHandle& nh, core::EngineConfig* config);
/** cloud/decimation, cloud/max_depth, cloud/voxel_size, octomap/resolution; then validate(). */
core::Status readCloudMapConfig(const ros::NodeHandle& nh, core::CloudMapConfig* config);

}  // namespace bridge
}  // namespace splam_mm
