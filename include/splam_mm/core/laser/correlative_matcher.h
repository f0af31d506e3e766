// CorrelativeMatcher: capture-range scan matching (Olson 2009, "Real-time correlative scan
// matching", single resolution) for proximity / loop candidates whose odometry guess is too far
// for ICP's local minimum.
//
// The reference points are rasterized into a likelihood grid (cell = `resolution`; each cell holds
// exp(-d^2 / (2 sigma^2)), d the distance to the nearest reference point within 3 sigma). Every pose
// T = guess + (dx, dy, dtheta) with dx, dy in [-window_translation, +window_translation] (steps of
// one cell) and dtheta in [-window_rotation, +window_rotation] (steps of angular_step) is scored by
// the mean grid value of the (subsampled) moving points moved by T; the best pose is returned,
// as a match if its score is high enough and no translation far from it scores almost as well.
// Same convention as Icp2D: T is the pose of the moving scan's base frame in the reference's.
// The caller refines the result by ICP (the grid's resolution limits its precision).
#pragma once

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/geometry/pose2d.h"
#include "splam_mm/core/memory/node.h"

namespace splam_mm {
namespace core {

struct CorrelativeConfig {
  /** `proximity/correlative/mode`: 0 off, 1 only when ICP from the graph's guess is not accepted,
   *  2 always (the correlative result initializes the ICP). */
  int mode = 1;
  /** `proximity/correlative/window_translation` (m): +- search range of x and y around the guess. */
  double window_translation = 1.0;
  /** `proximity/correlative/window_rotation` (rad): +- search range of theta (20 deg). */
  double window_rotation = 0.35;
  /** `proximity/correlative/resolution` (m): grid cell and translation step. */
  double resolution = 0.05;
  /** `proximity/correlative/angular_step` (rad): rotation step (1 deg; the ICP refines it). */
  double angular_step = 0.0175;
  /** `proximity/correlative/sigma` (m): standard deviation of the likelihood field. */
  double sigma = 0.05;
  /** `proximity/correlative/max_points`: moving points used (evenly subsampled). */
  int max_points = 100;
  /** `proximity/correlative/min_score`: best mean likelihood (0..1) below which there is no match. */
  double min_score = 0.3;
  /** `proximity/correlative/ambiguity_radius` (m) and `max_ambiguity`: the best score among
   *  translations farther than the radius from the best one, over the best score, must not exceed
   *  max_ambiguity (a corridor scores almost as well all along it: no reliable match). */
  double ambiguity_radius = 0.3;
  double max_ambiguity = 0.9;

  Status validate() const;
};

struct CorrelativeResult {
  Pose2D transform;      // best pose of moving in reference
  double score = 0.0;    // mean likelihood of the moving points at `transform` (0..1)
  double ambiguity = 0.0;  // second peak (beyond ambiguity_radius) / best score
  int poses_scored = 0;  // size of the search
  bool matched = false;  // score >= min_score and ambiguity <= max_ambiguity
};

class CorrelativeMatcher {
 public:
  using Config = CorrelativeConfig;
  explicit CorrelativeMatcher(const Config& config = Config()) : config_(config) {}

  /** Errors (kInvalidArgument): invalid config, a non-finite guess or point, an empty scan. */
  Status match(const LaserScan2D& reference, const LaserScan2D& moving, const Pose2D& guess,
               CorrelativeResult* result) const;

  const Config& config() const { return config_; }

 private:
  Config config_;
};

}  // namespace core
}  // namespace splam_mm
