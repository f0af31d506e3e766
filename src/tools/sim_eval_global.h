// splam_sim_eval --global-every N: the Slam nodelet's background global-map optimization
// (src/nodelets/slam_nodelet_global.cpp) in the offline pipeline, so that its memory shows in the
// run: one thread of its own takes Engine::globalMapSnapshot and runs optimizeGlobalMap on it every
// N nodes and keeps the latest result. Lockstep: the caller waits for each round (deterministic).
#pragma once

#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <thread>

#include "splam_mm/core/engine.h"
#include "splam_mm/core/optimization/global_map.h"

namespace splam_mm {
namespace tools {

class SimEvalGlobalOptimizer {
 public:
  explicit SimEvalGlobalOptimizer(const core::Engine* engine) : engine_(engine) {
    thread_ = std::thread([this] { loop(); });
  }
  ~SimEvalGlobalOptimizer() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  /** One snapshot + optimization on the thread; returns once it is done. */
  void runOnce() {
    std::unique_lock<std::mutex> lock(mutex_);
    request_ = true;
    cv_.notify_all();
    cv_.wait(lock, [this] { return !request_; });
  }
  size_t cachedNodes() const { return cache_ ? cache_->size() : 0; }

 private:
  void optimize() {
    core::GlobalMapSnapshot snap;
    const core::EngineConfig& cfg = engine_->config();
    core::GlobalMapResult result;
    core::GlobalWarmStart warm;
    if (cfg.global_map.warm_start && cache_) {
      warm.poses = cache_.get();
      warm.leave_out = &rejected_;
      warm.kept = &kept_;
      warm.poses_are_optimum = whole_graph_;
    }
    if (engine_->globalMapSnapshot(&snap).ok() &&
        core::optimizeGlobalMap(snap, cfg.optimizer, cfg.global_map.backend, warm, &result).ok()) {
      cache_ = std::make_shared<const std::map<core::NodeId, core::Pose2D>>(std::move(result.poses));
      rejected_ = std::move(result.rejected);
      kept_ = std::move(result.kept);
      whole_graph_ = result.whole_graph;
    }
  }
  void loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      cv_.wait(lock, [this] { return stop_ || request_; });
      if (stop_) return;
      optimize();  // no malloc_trim here, as in the Slam nodelet: the engine's periodic one releases it
      request_ = false;
      cv_.notify_all();
    }
  }

  const core::Engine* engine_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false, request_ = false;
  std::shared_ptr<const std::map<core::NodeId, core::Pose2D>> cache_;
  std::set<core::LinkKey> rejected_;  // by the cache's safety check (optimizeGlobalMap's leave_out)
  std::vector<core::LinkKey> kept_;   // the cache's kept links: trusted by the next run
  bool whole_graph_ = false;          // the cache optimized every node: LM may start from it
  std::thread thread_;
};

}  // namespace tools
}  // namespace splam_mm
