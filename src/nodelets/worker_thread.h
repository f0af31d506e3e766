// The worker thread of a nodelet and its shutdown, shared by splam_mm/ObstacleDetection and
// splam_mm/Patrol: the worker waits on cv() under the nodelet's own mutex; stop() raises the stop
// flag under that mutex (a worker between its predicate check and its wait cannot miss the
// wake-up), wakes it and joins it. Idempotent; the destructor stops too, but a nodelet calls stop()
// first in its own destructor, before the members the worker uses are destroyed.
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <utility>

namespace splam_mm {
namespace nodelets {

class WorkerThread {
 public:
  explicit WorkerThread(std::mutex& mutex) : mutex_(mutex) {}
  WorkerThread(const WorkerThread&) = delete;
  WorkerThread& operator=(const WorkerThread&) = delete;
  ~WorkerThread() { stop(); }

  template <class Body>
  void start(Body&& body) {
    thread_ = std::thread(std::forward<Body>(body));
  }
  void stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
  }
  bool stopping() const { return stop_; }
  void notify() { cv_.notify_all(); }
  std::condition_variable& cv() { return cv_; }

 private:
  std::mutex& mutex_;
  std::atomic<bool> stop_{false};
  std::condition_variable cv_;
  std::thread thread_;
};

}  // namespace nodelets
}  // namespace splam_mm
