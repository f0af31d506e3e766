// Reading the core's Config structs from ROS private parameters (voxblox style): each value's
// default is the struct's own in-class default, so there is one source of truth, validated once
// by the struct's validate(). The Slam nodelet's own parameters (frames, topics, database) have
// their defaults in SlamNodeletParams and MapOutputParams below. Each reader takes a ParamSource
// (the node handle in the nodelets, a YAML file in test/bridge/test_config_yaml.cpp).
#pragma once

#include <string>

#include <ros/node_handle.h>

#include "splam_mm/bridge/param_source.h"
#include "splam_mm/core/engine.h"
#include "splam_mm/core/vision/cloud_map.h"

namespace splam_mm {
namespace bridge {

/** Reads `name` into *value when set; the value already there is the default (observed as the
 *  ParamSource readers are, param_source.h). */
template <typename T>
void readParam(const ros::NodeHandle& nh, const std::string& name, T* value) {
  readParam(RosParamSource(nh), name, value);
}
void readParam(const ros::NodeHandle& nh, const std::string& name, float* value);

/** The Slam nodelet's own parameters (config/slam.yaml's first block). */
struct SlamNodeletParams {
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  double tf_rate = 20.0;       // Hz, map -> odom republication
  double tf_tolerance = 0.1;   // s, wait for the odom / sensor tf at a scan's stamp
  std::string database_path = "splam_mm.db";  // LTM; relative: the node's working directory
  bool delete_database_on_start = false;
  bool subscribe_scan = true;
  bool subscribe_rgbd = false;
  bool approx_sync = true;
  double rgbd_tolerance = 0.2;  // s, an RGB-D frame joins a scan this close in time
  /** Publish `sim_ack` (std_msgs/Time) for the simulator's lockstep clock: the current time each
   *  time the nodelet is idle (no frame waiting, none in the engine) after an input or an iteration. */
  bool sim_ack = false;
};
void readSlamNodeletParams(const ParamSource& source, SlamNodeletParams* params);
/** tf_rate finite and > 0 (Hz), tf_tolerance and rgbd_tolerance finite and >= 0 (s), frames and
 *  database_path not empty: kInvalidArgument naming the parameter otherwise. */
core::Status validate(const SlamNodeletParams& params);

/** The Slam nodelet's 3D outputs: cloud_map, octomap_occupied, save_octomap. */
struct MapOutputParams {
  double map_3d_period = 2.0;               // s (wall clock): rebuilt at most this often, >= 0
  std::string octomap_path = "splam_mm.bt";  // save_octomap's file when its request gives none
  core::CloudMapConfig cloud;
};
/** map_3d_period, octomap/path, cloud/decimation, cloud/max_depth, cloud/voxel_size, octomap/resolution. */
core::Status readMapOutputParams(const ParamSource& source, MapOutputParams* params);

/** Every engine parameter of DESIGN.md §2 (and the rest of config/slam.yaml); then validate(). */
core::Status readEngineConfig(const ParamSource& source, core::EngineConfig* config);
/** cloud/decimation, cloud/max_depth, cloud/voxel_size, octomap/resolution; then validate(). */
core::Status readCloudMapConfig(const ParamSource& source, core::CloudMapConfig* config);

}  // namespace bridge
}  // namespace splam_mm
