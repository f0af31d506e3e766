#include "laser/point_index.h"

#include <flann/flann.hpp>

#include <cmath>

namespace splam_mm {
namespace core {

struct PointIndex2D::Impl {
  std::vector<float> data;
  std::unique_ptr<flann::Index<flann::L2_Simple<float>>> index;
  flann::SearchParams params;
};

PointIndex2D::PointIndex2D(const std::vector<Eigen::Vector2f>& points) : impl_(new Impl) {
  impl_->data.resize(points.size() * 2);
  for (size_t i = 0; i < points.size(); ++i) {
    impl_->data[2 * i] = points[i].x();
    impl_->data[2 * i + 1] = points[i].y();
  }
  impl_->params.checks = flann::FLANN_CHECKS_UNLIMITED;
  impl_->params.cores = 1;
  if (points.empty()) return;
  flann::Matrix<float> m(impl_->data.data(), points.size(), 2);
  impl_->index.reset(new flann::Index<flann::L2_Simple<float>>(m, flann::KDTreeSingleIndexParams(10)));
  impl_->index->buildIndex();
}

PointIndex2D::~PointIndex2D() = default;

bool PointIndex2D::nearest(const Eigen::Vector2f& q, int* index, float* squared_distance) const {
  if (!impl_->index) return false;
  float query[2] = {q.x(), q.y()};
  int idx = -1;
  float dist = 0.f;
  flann::Matrix<float> qm(query, 1, 2);
  flann::Matrix<int> im(&idx, 1, 1);
  flann::Matrix<float> dm(&dist, 1, 1);
  if (!q.allFinite()) return false;
  impl_->index->knnSearch(qm, im, dm, 1, impl_->params);
  // FLANN leaves the result untouched (or garbage) when no distance is below its initial worst
  // (squared distances that overflow to inf): check before anyone indexes with it.
  const int n = static_cast<int>(impl_->data.size() / 2);
  if (idx < 0 || idx >= n || !std::isfinite(dist)) return false;
  *index = idx;
  *squared_distance = dist;
  return true;
}

std::vector<int> PointIndex2D::knn(const Eigen::Vector2f& q, int k) const {
  std::vector<int> out;
  if (!impl_->index || k <= 0 || !q.allFinite()) return out;
  k = std::min<int>(k, static_cast<int>(impl_->data.size() / 2));
  float query[2] = {q.x(), q.y()};
  std::vector<int> idx(k, -1);
  std::vector<float> dist(k, 0.f);
  flann::Matrix<float> qm(query, 1, 2);
  flann::Matrix<int> im(idx.data(), 1, k);
  flann::Matrix<float> dm(dist.data(), 1, k);
  impl_->index->knnSearch(qm, im, dm, k, impl_->params);
  const int n = static_cast<int>(impl_->data.size() / 2);
  for (int j = 0; j < k; ++j) {
    if (idx[j] >= 0 && idx[j] < n && std::isfinite(dist[j])) out.push_back(idx[j]);
  }
  return out;
}

}  // namespace core
}  // namespace splam_mm
