#include "camera_columns.h"

#include <algorithm>
#include <cmath>

namespace splam_mm {
namespace core {
namespace sim {
namespace {

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

/** Andrew's monotone chain: the hull's lower (min y) and upper (max y) chains, both by increasing
 *  x, from points sorted by (x, y). */
void hullChains(const std::vector<Eigen::Vector2d>& pts, std::vector<Eigen::Vector2d>* lower,
                std::vector<Eigen::Vector2d>* upper) {
  lower->clear();
  upper->clear();
  for (const Eigen::Vector2d& p : pts) {
    while (lower->size() >= 2 && cross((*lower)[lower->size() - 2], lower->back(), p) <= 0.0) lower->pop_back();
    lower->push_back(p);
    while (upper->size() >= 2 && cross((*upper)[upper->size() - 2], upper->back(), p) >= 0.0) upper->pop_back();
    upper->push_back(p);
  }
}

/** The chain's y at x (xmin <= x <= xmax), walking *j forward as x grows; want_max picks the
 *  larger end of a vertical edge. */
double chainAt(const std::vector<Eigen::Vector2d>& chain, double x, bool want_max, size_t* j) {
  if (chain.size() == 1) return chain[0].y();
  while (*j + 2 < chain.size() && chain[*j + 1].x() < x) ++*j;
  const Eigen::Vector2d& a = chain[*j];
  const Eigen::Vector2d& b = chain[*j + 1];
  const double dx = b.x() - a.x();
  if (!(dx > 1e-12)) return want_max ? std::max(a.y(), b.y()) : std::min(a.y(), b.y());
  const double s = std::clamp((x - a.x()) / dx, 0.0, 1.0);
  return a.y() + s * (b.y() - a.y());
}

/** x clamped to [lo, hi] as an int; lo when x is NaN (a non-finite pose must not be UB). */
int clampedIndex(double x, int lo, int hi) {
  if (!(x >= lo)) return lo;
  return x > hi ? hi : static_cast<int>(x);
}

}  // namespace

void ColumnLists::build(const Scene& scene, const ColumnCamera& camera) {
  columns_.resize(camera.width);
  for (auto& c : columns_) c.clear();
  items_.items.clear();
  if (!camera.centre.allFinite() || !camera.forward.allFinite() || !std::isfinite(camera.pitch)) return;
  scene.allPrimitives(camera.centre.head<2>(), &items_);
  for (int i = 0; i < static_cast<int>(items_.items.size()); ++i) addPrimitive(scene, camera, i);
}

void ColumnLists::addPrimitive(const Scene& scene, const ColumnCamera& cam, int index) {
  Eigen::Vector2d corners[4];
  double bottom = 0.0, top = 0.0;
  const int n = scene.bounds(items_.items[index], corners, &bottom, &top);
  // Optical axes in the world: forward (pitched down), right, down (see CameraRenderer).
  const double cp = std::cos(cam.pitch), sp = std::sin(cam.pitch);
  const Eigen::Vector3d F(cp * cam.forward.x(), cp * cam.forward.y(), -sp);
  const Eigen::Vector3d R(cam.right.x(), cam.right.y(), 0.0);
  const Eigen::Vector3d D(-sp * cam.forward.x(), -sp * cam.forward.y(), -cp);
  Eigen::Vector3d q[8];
  double zf[8];
  for (int k = 0; k < 2 * n; ++k) {
    q[k] = Eigen::Vector3d(corners[k / 2].x(), corners[k / 2].y(), k % 2 ? top : bottom) - cam.centre;
    zf[k] = q[k].dot(F);
  }
  // The prism clipped to zf >= kNear is the hull of its corners in front and of the crossings of
  // the plane zf = kNear with the segments between corners; project them all.
  points_.clear();
  auto project = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector2d x(p.dot(R) / p.dot(F), p.dot(D) / p.dot(F));
    if (x.allFinite()) points_.push_back(x);
  };
  for (int a = 0; a < 2 * n; ++a) {
    if (zf[a] >= kNear) project(q[a]);
    for (int b = a + 1; b < 2 * n; ++b) {
      if ((zf[a] - kNear) * (zf[b] - kNear) >= 0.0) continue;
      const double s = (kNear - zf[a]) / (zf[b] - zf[a]);
      project(q[a] + s * (q[b] - q[a]));
    }
  }
  if (points_.empty()) return;  // wholly behind the camera
  std::sort(points_.begin(), points_.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  hullChains(points_, &lower_, &upper_);
  const double xmin = points_.front().x(), xmax = points_.back().x();
  // One pixel of margin on every side (pixel centres at integer coordinates).
  const int u0 = clampedIndex(std::ceil(xmin * cam.fx + cam.cx) - 1.0, 0, cam.width);
  const int u1 = clampedIndex(std::floor(xmax * cam.fx + cam.cx) + 1.0, -1, cam.width - 1);
  size_t jl = 0, ju = 0;
  for (int u = u0; u <= u1; ++u) {
    const double x = std::clamp((u - cam.cx) / cam.fx, xmin, xmax);
    const double ylo = chainAt(lower_, x, false, &jl), yhi = chainAt(upper_, x, true, &ju);
    const double v0 = std::floor(ylo * cam.fy + cam.cy) - 1.0, v1 = std::ceil(yhi * cam.fy + cam.cy) + 1.0;
    if (v1 < 0.0 || v0 > cam.height - 1) continue;
    ColumnSpan span;
    span.item = index;
    span.v0 = clampedIndex(v0, 0, cam.height - 1);
    span.v1 = clampedIndex(v1, 0, cam.height - 1);
    columns_[u].push_back(span);
  }
}

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
