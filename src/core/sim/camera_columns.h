// Which primitives each image column of a pitched camera can see, and in which rows: every
// primitive's bounding prism (Scene::bounds) is clipped to the space in front of the camera and
// projected into the normalised image, and the convex hull of the projected corners gives, per
// column, an interval of rows outside which no pixel's ray can meet the primitive (the rays of one
// column lie in one plane, the hull of a convex body's projection contains its image). The renderer
// then casts each pixel's ray only against the primitives whose interval holds the pixel's row, in
// the order of Scene::allPrimitives, so the result is the same as casting against every primitive.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "splam_mm/core/sim/scene.h"

namespace splam_mm {
namespace core {
namespace sim {

/** Rows [v0, v1] of one column where primitive `item` (index into ColumnLists::items()) may be seen. */
struct ColumnSpan {
  int item = 0;
  int v0 = 0, v1 = 0;
};

/** The camera of one frame: world position of its centre, horizontal forward and right unit
 *  vectors, pitch (rad, down) and the pinhole intrinsics. */
struct ColumnCamera {
  Eigen::Vector3d centre;
  Eigen::Vector2d forward, right;
  double pitch = 0.0;
  double fx = 1.0, fy = 1.0, cx = 0.0, cy = 0.0;
  int width = 0, height = 0;
};

class ColumnLists {
 public:
  /** Optical depth (m) below which parts of a primitive are clipped away (never rendered). */
  static constexpr double kNear = 1e-4;
  void build(const Scene& scene, const ColumnCamera& camera);
  const Scene::Candidates& items() const { return items_; }
  /** The spans of column u, by increasing min_distance of their primitive. */
  const std::vector<ColumnSpan>& column(int u) const { return columns_[u]; }

 private:
  void addPrimitive(const Scene& scene, const ColumnCamera& cam, int index);
  Scene::Candidates items_;
  std::vector<std::vector<ColumnSpan>> columns_;
  std::vector<Eigen::Vector2d> points_, lower_, upper_;  // scratch: projected corners and hull chains
};

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
