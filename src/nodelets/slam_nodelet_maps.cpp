// splam_mm/Slam's 3D outputs (see slam_map_outputs.h for the threading).
#include "slam_map_outputs.h"

#include <set>
#include <vector>

#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/MarkerArray.h>

#include "splam_mm/bridge/map_conversions.h"
#include "splam_mm/bridge/params.h"
#include "splam_mm/core/vision/octo_map.h"

namespace splam_mm {
namespace nodelets {

SlamMapOutputs::SlamMapOutputs(const std::string& map_frame, std::mutex* engine_mutex,
                               const std::unique_ptr<core::Engine>* engine)
    : map_frame_(map_frame), engine_mutex_(engine_mutex), engine_(engine) {}

SlamMapOutputs::~SlamMapOutputs() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

core::Status SlamMapOutputs::readParams(const ros::NodeHandle& pnh) {
  bridge::MapOutputParams p;
  const bridge::RosParamSource source(pnh);
  core::Status s = bridge::readMapOutputParams(source, &p);
  if (s.ok()) s = source.status();
  period_ = p.map_3d_period;
  default_path_ = p.octomap_path;
  config_ = p.cloud;
  return s;
}

void SlamMapOutputs::start(ros::NodeHandle& nh) {
  const ros::SubscriberStatusCallback wake = [this](const ros::SingleSubscriberPublisher&) { cv_.notify_all(); };
  cloud_pub_ = nh.advertise<sensor_msgs::PointCloud2>("cloud_map", 1, wake, ros::SubscriberStatusCallback(),
                                                      ros::VoidConstPtr(), true);
  octo_pub_ = nh.advertise<visualization_msgs::MarkerArray>("octomap_occupied", 1, wake,
                                                            ros::SubscriberStatusCallback(), ros::VoidConstPtr(), true);
  save_srv_ = nh.advertiseService("save_octomap", &SlamMapOutputs::saveOctoMap, this);
  thread_ = std::thread([this] { run(); });
}

void SlamMapOutputs::onIteration() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++iteration_;
  }
  cv_.notify_all();
}

bool SlamMapOutputs::due(bool want_cloud, bool want_octo, std::chrono::steady_clock::duration* wait) {
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(std::max(period_, 0.05)));
  *wait = period;
  if (save_) return true;
  if (!want_cloud && !want_octo) return false;
  const bool new_subscriber = cloud_pub_.getNumSubscribers() > cloud_subs_ || octo_pub_.getNumSubscribers() > octo_subs_;
  if (iteration_ == built_iteration_ && !new_subscriber) return false;
  const auto since = std::chrono::steady_clock::now() - last_build_;
  if (built_iteration_ >= 0 && since < std::chrono::duration<double>(period_)) {
    *wait = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(period_)) -
            since;
    return false;
  }
  return true;
}

void SlamMapOutputs::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    const bool want_cloud = cloud_pub_.getNumSubscribers() > 0;
    const bool want_octo = octo_pub_.getNumSubscribers() > 0;
    std::chrono::steady_clock::duration wait;
    if (!due(want_cloud, want_octo, &wait)) {
      cv_.wait_for(lock, wait);
      continue;
    }
    std::shared_ptr<SaveRequest> save = save_;
    built_iteration_ = iteration_;
    cloud_subs_ = cloud_pub_.getNumSubscribers();
    octo_subs_ = octo_pub_.getNumSubscribers();
    last_build_ = std::chrono::steady_clock::now();
    lock.unlock();
    build(want_cloud, want_octo, save.get());
    lock.lock();
    if (save) {
      save->done = true;
      if (save_ == save) save_.reset();
      cv_.notify_all();
    }
  }
}

bool SlamMapOutputs::snapshot(std::map<core::NodeId, core::Pose2D>* poses, std::map<core::NodeId, core::Node>* fresh) {
  std::lock_guard<std::mutex> lock(*engine_mutex_);
  const core::Engine* e = engine_->get();
  if (!e) return false;
  const core::Memory& m = e->memory();
  const core::GraphSnapshot local = m.localMap();
  for (const auto& kv : local.nodes) {
    const auto pose = e->poses().find(kv.first);
    const core::Node* n = m.node(kv.first);
    if (pose == e->poses().end() || !n) continue;
    (*poses)[kv.first] = pose->second;
    if (clouds_.count(kv.first)) continue;
    if (!n->has_data || n->data.depth_png.empty()) {
      clouds_[kv.first] = NodeCloud();  // nothing to decode, now or later
      continue;
    }
    core::Node& copy = (*fresh)[kv.first];  // only what the cloud needs
    copy.id = n->id;
    copy.data.depth_png = n->data.depth_png;
    copy.data.rgb_jpeg = n->data.rgb_jpeg;
    copy.data.camera = n->data.camera;
  }
  return true;
}

void SlamMapOutputs::build(bool want_cloud, bool want_octo, SaveRequest* save) {
  std::map<core::NodeId, core::Pose2D> poses;
  std::map<core::NodeId, core::Node> fresh;
  if (!snapshot(&poses, &fresh)) {
    if (save) save->response.status = 1, save->response.message = "the SLAM engine is not running";
    return;
  }
  for (const auto& kv : fresh) {
    NodeCloud& c = clouds_[kv.first];
    const core::Status s = core::coloredCloudOfNode(kv.second, config_, &c.cloud);
    if (!s.ok()) ROS_WARN_THROTTLE(5.0, "splam_mm/Slam: cloud of node %lld: %s", static_cast<long long>(kv.first),
                                s.message().c_str());
    c.sensor = kv.second.data.camera.local_transform.translation().cast<float>();
  }
  for (auto it = clouds_.begin(); it != clouds_.end();) it = poses.count(it->first) ? std::next(it) : clouds_.erase(it);
  std::vector<core::PlacedColoredCloud> placed;
  for (const auto& kv : clouds_) {
    if (!kv.second.cloud.empty()) placed.push_back({poses.at(kv.first), &kv.second.cloud, kv.second.sensor});
  }
  const ros::Time stamp = ros::Time::now();
  if (want_cloud) {
    sensor_msgs::PointCloud2 msg;
    bridge::toMsg(core::mapColoredCloud(placed, config_.voxel_size), &msg);
    msg.header.stamp = stamp;
    msg.header.frame_id = map_frame_;
    cloud_pub_.publish(msg);
  }
  if (want_octo || save) {
    core::OctoMap tree(config_.octomap_resolution);
    for (const auto& p : placed) tree.insert(p.pose, *p.cloud, p.sensor, config_.max_depth + 1.0);
    tree.finish();
    if (want_octo) {
      std::vector<double> sizes;
      for (int d = 0; d <= tree.treeDepth(); ++d) sizes.push_back(tree.cellSize(d));
      octo_pub_.publish(bridge::toMarkers(tree.occupiedCells(), sizes, map_frame_, stamp));
    }
    if (save) {
      const core::Status s = tree.write(save->path);
      save->response.status = s.ok() ? 0 : static_cast<int32_t>(s.code());
      save->response.occupied_leaves = static_cast<int64_t>(tree.occupiedLeaves());
      save->response.nodes = static_cast<int64_t>(placed.size());
      save->response.message = s.ok() ? "octomap " + save->path + " written: " +
                                            std::to_string(save->response.occupied_leaves) + " occupied leaves from " +
                                            std::to_string(placed.size()) + " nodes"
                                      : s.message();
    }
  }
  ++builds_;
}

bool SlamMapOutputs::saveOctoMap(SaveOctoMap::Request& req, SaveOctoMap::Response& res) {
  std::lock_guard<std::mutex> one(save_mutex_);
  auto request = std::make_shared<SaveRequest>();
  request->path = req.path.empty() ? default_path_ : req.path;
  std::unique_lock<std::mutex> lock(mutex_);
  save_ = request;
  cv_.notify_all();
  const bool done = cv_.wait_for(lock, std::chrono::duration<double>(save_timeout_),
                                 [&] { return request->done || stop_; });
  if (!done || !request->done) {
    res.status = 1;
    res.message = stop_ ? "the nodelet is stopping" : "the map thread did not answer in time";
    return true;
  }
  res = request->response;
  return true;
}

}  // namespace nodelets
}  // namespace splam_mm
