// The 3D outputs of splam_mm/Slam: `cloud_map` (sensor_msgs/PointCloud2, XYZRGB, map frame, the
// local map's RGB-D points at their optimized poses, voxel-filtered), `octomap_occupied`
// (visualization_msgs/MarkerArray, the OctoMap's occupied cells: octomap_msgs is not packaged on
// Debian) and the service `save_octomap` (SaveOctoMap: the OctoMap as a .bt file).
//
// Threading: lazy like image_pipeline. After each SLAM iteration the worker only wakes this
// class's own map thread; that thread builds the outputs only while someone subscribes to them (or a
// save is asked), at most once every `map_3d_period` s (wall clock). It holds the engine lock only
// to copy the new nodes' encoded depth/colour and the optimized poses; decoding (kept per node),
// voxel filtering and the OctoMap's ray casting run without it. The save service waits for the map
// thread's answer (no heavy work in the callback).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <ros/ros.h>

#include <splam_mm/SaveOctoMap.h>

#include "splam_mm/core/engine.h"
#include "splam_mm/core/vision/cloud_map.h"

namespace splam_mm {
namespace nodelets {

class SlamMapOutputs {
 public:
  /** `engine` and `engine_mutex` belong to the nodelet and outlive this object. */
  SlamMapOutputs(const std::string& map_frame, std::mutex* engine_mutex, const std::unique_ptr<core::Engine>* engine);
  ~SlamMapOutputs();

  /** The cloud and octomap parameters and map_3d_period (private namespace); an error for a bad value. */
  core::Status readParams(const ros::NodeHandle& pnh);
  /** Advertises the topics and the service, starts the map thread. */
  void start(ros::NodeHandle& nh);
  /** Called by the SLAM worker after each processed iteration (cheap: a notification). */
  void onIteration();
  /** How many times the outputs were built (Info.map_3d_builds). */
  int64_t builds() const { return builds_; }

 private:
  struct NodeCloud {
    core::ColoredCloud cloud;  // base frame
    Eigen::Vector3f sensor = Eigen::Vector3f::Zero();
  };
  struct SaveRequest {
    std::string path;
    bool done = false;
    SaveOctoMap::Response response;
  };

  void run();
  bool due(bool want_cloud, bool want_octo, std::chrono::steady_clock::duration* wait);
  /** Copies what the build needs from the engine; false when it is not running. */
  bool snapshot(std::map<core::NodeId, core::Pose2D>* poses, std::map<core::NodeId, core::Node>* fresh);
  void build(bool want_cloud, bool want_octo, SaveRequest* save);
  bool saveOctoMap(SaveOctoMap::Request& req, SaveOctoMap::Response& res);

  std::string map_frame_;
  std::mutex* engine_mutex_;
  const std::unique_ptr<core::Engine>* engine_;
  core::CloudMapConfig config_;
  double period_ = 0.0;  // s, map_3d_period (bridge::MapOutputParams: defaults there)
  std::string default_path_;
  double save_timeout_ = 60.0;  // s

  std::mutex mutex_;  // everything below that the map thread shares
  std::condition_variable cv_;
  bool stop_ = false;
  int64_t iteration_ = 0, built_iteration_ = -1;
  uint32_t cloud_subs_ = 0, octo_subs_ = 0;  // at the last build
  std::chrono::steady_clock::time_point last_build_;
  std::shared_ptr<SaveRequest> save_;
  std::mutex save_mutex_;  // one save at a time
  std::atomic<int64_t> builds_{0};

  std::map<core::NodeId, NodeCloud> clouds_;  // map thread only: decoded once per node
  ros::Publisher cloud_pub_, octo_pub_;
  ros::ServiceServer save_srv_;
  std::thread thread_;
};

}  // namespace nodelets
}  // namespace splam_mm
