// splam_mm/Slam: the global map above global_map/optimize_max_nodes, optimized on a thread of its
// own (issue 16). An exact optimization of a 24,002-node map takes ~9 s (splam_bench_planning), far
// over an iteration's T: the thread holds the engine lock only for the snapshot
// (Engine::globalMapSnapshot), optimizes outside it (core::optimizeGlobalMap) and keeps the latest
// result; get_map serves it combined with a current snapshot (core::combineGlobalMap). Each run
// after the first starts from the previous result (global_map/warm_start).
#include "slam_nodelet.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace splam_mm {
namespace nodelets {
namespace {

using SteadyClock = std::chrono::steady_clock;

// The optimizer thread's nice value: it uses the CPU the SLAM iterations leave (2 cores shared
// with the simulator and the planners in the long-term experiment).
constexpr int kOptimizerNice = 10;

double secondsSince(SteadyClock::time_point t) {
  return std::chrono::duration<double>(SteadyClock::now() - t).count();
}

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(s));
}

}  // namespace

void SlamNodelet::startGlobalOptimizer() {
  const core::GlobalMapConfig& gm = config_.global_map;
  if (gm.background_new_nodes == 0 && gm.background_period == 0.0) {
    NODELET_INFO("splam_mm/Slam: no background global-map optimization (global_map/background_new_nodes and "
                 "background_period are 0): above %d nodes get_map serves the assembled map",
                 gm.optimize_max_nodes);
    return;
  }
  {  // a database reopened above the size is optimized once at the start, before any iteration
    std::lock_guard<std::mutex> engine_lock(engine_mutex_);
    std::lock_guard<std::mutex> lock(global_mutex_);
    global_nodes_ = engine_ ? engine_->memory().totalNodes() : 0;
    global_wake_ = true;
    const core::Status s = engine_ ? engine_->storedGlobalCheck(&stored_check_, &have_stored_check_)
                                   : core::Status::Ok();
    if (!s.ok()) {
      NODELET_WARN("splam_mm/Slam: the stored global check was not read (%s): the first background optimization "
                   "checks every link", s.message().c_str());
      have_stored_check_ = false;
    } else if (have_stored_check_) {
      NODELET_INFO("splam_mm/Slam: the stored global-map result checked the links up to node %lld (%zu left out): "
                   "the first background optimization starts from it", static_cast<long long>(stored_check_.checked_through),
                   stored_check_.rejected.size());
    }
  }
  global_thread_ = std::thread([this] { optimizeGlobalLoop(); });
}

void SlamNodelet::stopGlobalOptimizer() {
  {
    std::lock_guard<std::mutex> lock(global_mutex_);
    global_stop_ = true;
  }
  global_interrupt_ = true;  // the optimization in progress ends at its next LM iteration (~1 s at 5k nodes)
  global_cv_.notify_all();
  if (global_thread_.joinable()) global_thread_.join();
}

void SlamNodelet::noteIteration(size_t global_nodes) {
  {
    std::lock_guard<std::mutex> lock(global_mutex_);
    ++nodes_added_;
    global_nodes_ = global_nodes;
    global_wake_ = true;
  }
  global_cv_.notify_one();
}

bool SlamNodelet::globalOptimizationDue(SteadyClock::time_point now) const {
  const core::GlobalMapConfig& gm = config_.global_map;
  if (global_nodes_ <= static_cast<size_t>(gm.optimize_max_nodes)) return false;
  if (!optimized_once_) return true;
  const uint64_t added = nodes_added_ - optimized_at_;
  if (gm.background_new_nodes > 0 && added >= static_cast<uint64_t>(gm.background_new_nodes)) return true;
  return gm.background_period > 0.0 && added > 0 && now - optimized_time_ >= seconds(gm.background_period);
}

// Woken at the start and by each iteration's end only: the snapshot then falls in the worker's
// idle time before the next frame (61-124 ms at 24,002 nodes, mostly SqliteStore::loadGraph; splam_bench_planning
// --background), and background_period is checked at the first iteration after it elapsed.
void SlamNodelet::optimizeGlobalLoop() {
  errno = 0;
  if (setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), kOptimizerNice) != 0) {
    NODELET_WARN("splam_mm/Slam: the global-map optimizer thread keeps the normal priority: %s", std::strerror(errno));
  }
  std::unique_lock<std::mutex> lock(global_mutex_);
  while (true) {
    global_cv_.wait(lock, [this] { return global_stop_ || global_wake_; });
    if (global_stop_) return;
    global_wake_ = false;
    const SteadyClock::time_point now = SteadyClock::now();
    if (!globalOptimizationDue(now)) continue;
    optimized_at_ = nodes_added_;
    optimized_time_ = now;
    optimized_once_ = true;
    lock.unlock();
    runGlobalOptimization();
    lock.lock();
  }
}

void SlamNodelet::runGlobalOptimization() {
  core::GlobalMapSnapshot snap;
  const SteadyClock::time_point t0 = SteadyClock::now();
  core::Status s;
  {
    std::lock_guard<std::mutex> lock(engine_mutex_);
    if (!engine_) return;
    s = engine_->globalMapSnapshot(&snap);
  }
  std::shared_ptr<GlobalCache> cache = std::make_shared<GlobalCache>();
  cache->snapshot_ms = 1e3 * secondsSince(t0);
  const SteadyClock::time_point t1 = SteadyClock::now();
  // The warm start's (global_map/warm_start). Held to the end, so that the result it is replaced
  // by below frees it here, outside global_mutex_.
  std::shared_ptr<const GlobalCache> previous;
  if (config_.global_map.warm_start) {
    std::lock_guard<std::mutex> lock(global_mutex_);
    previous = global_cache_;
  }
  if (s.ok()) {
    core::OptimizerConfig optimizer = config_.optimizer;
    optimizer.interrupt = &global_interrupt_;  // a shutdown does not wait for a 40 s optimization
    core::GlobalMapResult result;
    s = core::optimizeGlobalMap(snap, optimizer, config_.global_map.backend, warmStart(snap, previous.get()), &result);
    cache->poses = std::move(result.poses);
    cache->rejected = std::move(result.rejected);
    cache->kept = std::move(result.kept);
    cache->newest = result.newest;
    cache->checked_through = previous ? previous->checked_through
                                      : (usesStoredCheck() ? stored_check_.checked_through : core::kNoNode);
    cache->checked_links = result.checked_links;
    cache->runs = result.runs;
    cache->whole_graph = result.whole_graph;
  }
  if (global_interrupt_) return;
  if (!s.ok()) {
    NODELET_WARN_THROTTLE(30.0, "splam_mm/Slam: background global-map optimization failed: %s (the previous "
                                "result, if any, is kept)", s.message().c_str());
    return;
  }
  cache->optimize_s = secondsSince(t1);
  cache->nodes = snap.graph.nodes.size();
  cache->done = SteadyClock::now();
  NODELET_INFO_THROTTLE(30.0, "splam_mm/Slam: global map of %zu nodes optimized in the background: snapshot "
                              "%.1f ms (engine lock: wait and hold), optimization %.2f s outside it (%d solves; "
                              "%zu links checked, %zu left out)",
                        cache->nodes, cache->snapshot_ms, cache->optimize_s, cache->runs, cache->checked_links,
                        cache->rejected.size());
  {
    std::lock_guard<std::mutex> lock(global_mutex_);
    global_cache_ = std::move(cache);
  }
  snap = core::GlobalMapSnapshot();
  // The snapshot's and the optimization's buffers, which grow with the global map, are freed in
  // this thread's malloc arena; the engine's periodic trim (heap_trim_period, in the worker, every
  // arena) returns them to the system. Not trimmed here: malloc_trim holds each arena's lock while
  // it walks it, and this thread runs at nice 10 on a busy machine; four of the long-term run's
  // first nine 10 s SLAM stalls began as an optimization ended, where this trim ran (issue 16).
}

bool SlamNodelet::usesStoredCheck() const {
  return config_.global_map.warm_start && have_stored_check_;
}

// From the in-memory result, else (a session's first run) from the database's: its stored poses
// are the snapshot's assembled guess, its check covers the links up to checked_through.
core::GlobalWarmStart SlamNodelet::warmStart(const core::GlobalMapSnapshot& snap, const GlobalCache* previous) {
  core::GlobalWarmStart warm;
  if (previous) {
    warm.poses = &previous->poses;
    warm.leave_out = &previous->rejected;
    warm.kept = &previous->kept;
    warm.checked_through = previous->checked_through;
    warm.poses_are_optimum = previous->whole_graph;
  } else if (usesStoredCheck()) {
    stored_rejected_.clear();
    stored_rejected_.insert(stored_check_.rejected.begin(), stored_check_.rejected.end());
    warm.poses = &snap.assembled;
    warm.leave_out = &stored_rejected_;
    warm.checked_through = stored_check_.checked_through;
  }
  return warm;
}

void SlamNodelet::storeGlobalResult() {
  std::shared_ptr<const GlobalCache> cache;
  {
    std::lock_guard<std::mutex> lock(global_mutex_);
    cache = global_cache_;
  }
  if (!engine_ || !cache) return;
  size_t stored = 0;
  const SteadyClock::time_point t0 = SteadyClock::now();
  core::GlobalCheckRecord check;
  check.checked_through = cache->newest;
  check.rejected.assign(cache->rejected.begin(), cache->rejected.end());
  const core::Status s = engine_->storeGlobalMapPoses(cache->poses, &stored, &check);
  if (!s.ok()) {
    NODELET_WARN("splam_mm/Slam: the background global-map result was not stored (%s): the next session's "
                 "global map starts from the poses stored as nodes left WM", s.message().c_str());
    return;
  }
  NODELET_INFO("splam_mm/Slam: stored the background optimization of %zu nodes as the map poses of %zu LTM "
               "nodes in %.0f ms, with its check (links up to node %lld, %zu left out)", cache->nodes, stored,
               1e3 * secondsSince(t0), static_cast<long long>(check.checked_through), check.rejected.size());
}

core::Status SlamNodelet::serveGlobalMap(bool optimized, std::unique_lock<std::mutex>* engine_lock,
                                         core::GraphSnapshot* graph, std::map<core::NodeId, core::Pose2D>* poses,
                                         std::string* note) {
  core::GlobalMapSnapshot snap;
  core::Status s = engine_->globalMapSnapshot(&snap);
  const core::GlobalMapConfig& gm = config_.global_map;
  const bool small = snap.graph.nodes.size() <= static_cast<size_t>(gm.optimize_max_nodes);
  if (s.ok() && optimized && small) {  // in the call, as Engine::globalMap: fast at this size
    s = core::optimizeGlobalMap(snap, config_.optimizer, gm.backend, poses);
  }
  engine_lock->unlock();
  if (s.ok() && optimized && !small) {
    std::shared_ptr<const GlobalCache> cache;
    {
      std::lock_guard<std::mutex> lock(global_mutex_);
      cache = global_cache_;
    }
    if (cache) {
      core::CombineStats st;
      *poses = core::combineGlobalMap(cache->poses, snap, &st);
      char text[200];
      std::snprintf(text, sizeof(text),
                    "background optimization of %zu nodes, %.1f s old; %zu newer nodes as assembled", cache->nodes,
                    secondsSince(cache->done), st.from_snapshot);
      *note = text;
    } else {
      const bool off = gm.background_new_nodes == 0 && gm.background_period == 0.0;
      *note = off ? "as assembled (background optimization off)" : "as assembled (no background optimization yet)";
    }
  }
  if (poses->empty()) *poses = std::move(snap.assembled);  // not optimized, no cache, or a failure
  *graph = std::move(snap.graph);
  return s;
}

}  // namespace nodelets
}  // namespace splam_mm
