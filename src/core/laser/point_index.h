// PointIndex2D: nearest-neighbour queries over 2D points (FLANN single KD-tree, exact search,
// deterministic). Internal to the core: keeps FLANN out of public headers.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

namespace splam_mm {
namespace core {

class PointIndex2D {
 public:
  explicit PointIndex2D(const std::vector<Eigen::Vector2f>& points);
  ~PointIndex2D();
  PointIndex2D(const PointIndex2D&) = delete;
  PointIndex2D& operator=(const PointIndex2D&) = delete;

  /** Index and squared distance of the nearest point; false when the index is empty. */
  bool nearest(const Eigen::Vector2f& q, int* index, float* squared_distance) const;
  /** Up to k nearest points (indices), closest first. */
  std::vector<int> knn(const Eigen::Vector2f& q, int k) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace core
}  // namespace splam_mm
