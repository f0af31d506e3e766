// Node: one location of the map (DESIGN.md §1 step 1). Header-only data; no OpenCV types so that
// every component can include it cheaply. Images are kept encoded (JPEG / 16-bit PNG) as stored.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "splam_mm/core/geometry/pose2d.h"
#include "splam_mm/core/geometry/rigid3.h"
#include "splam_mm/core/memory/link.h"

namespace splam_mm {
namespace core {

using WordId = int32_t;

struct KeyPoint {
  float x = 0.f, y = 0.f;  // pixel coordinates (column, row)
  float size = 0.f;        // diameter (px)
  float angle = -1.f;      // deg, -1 when not applicable
  float response = 0.f;
  int32_t octave = 0;
};

/** One feature of a node, quantized to a vocabulary word. */
struct VisualWord {
  WordId word_id = -1;
  KeyPoint keypoint;
  /** 3D point in the base frame (m) from the registered depth; meaningful only if has_point. */
  Eigen::Vector3f point = Eigen::Vector3f::Zero();
  bool has_point = false;
  /** The feature's own descriptor: for float descriptors (SIFT) one byte per dimension (OpenCV's
   *  SIFT values are integers in 0..255), for binary ones (ORB) the packed bits. May be empty. */
  std::vector<uint8_t> descriptor;
};

/** Pinhole model of the registered RGB-D camera. */
struct CameraModel {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // px
  int width = 0, height = 0;                      // px
  /** Pose of the camera optical frame (z forward, x right, y down) in the base frame. */
  Rigid3 local_transform;
  bool isValid() const { return fx > 0.0 && fy > 0.0 && width > 0 && height > 0; }
};

/** A 2D laser scan converted to points. */
struct LaserScan2D {
  /** Hit points in the base frame (m), ready for registration between nodes; invalid ranges are
   *  already removed. */
  std::vector<Eigen::Vector2f> points;
  /** Pose of the laser in the base frame: the origin of every ray (for free space in grids). */
  Pose2D laser_pose;
  float max_range = 0.f;  // m; 0 when unknown
  bool empty() const { return points.empty(); }
};

/** Raw sensor data: the heavy part of a node, stored apart from the graph in LTM. */
struct SensorData {
  std::vector<uint8_t> rgb_jpeg;   // encoded colour (or grey) image
  std::vector<uint8_t> depth_png;  // encoded 16-bit depth in millimetres, registered to rgb
  LaserScan2D scan;
  CameraModel camera;
  bool empty() const { return rgb_jpeg.empty() && depth_png.empty() && scan.empty(); }
};

struct Node {
  NodeId id = kNoNode;
  MapId map_id = 0;
  int32_t weight = 0;
  double stamp = 0.0;  // s
  std::string label;   // empty when unlabeled
  /** Odometry pose in the odom frame of its session (m, rad). */
  Pose2D pose;
  /** Last optimized pose in the map frame (m, rad), handed over by the engine (Memory::setMapPoses)
   *  and stored when the node leaves WM; `has_map_pose` false until then. */
  bool has_map_pose = false;
  Pose2D map_pose;
  std::vector<VisualWord> words;
  SensorData data;
  /** False when the node was loaded without its sensor data. */
  bool has_data = true;
  /** Links of this node keyed by the other node id, each expressed from this node (from == id).
   *  The other end may be in LTM. Several types between one pair are not allowed: one link each. */
  std::map<NodeId, Link> links;
};

}  // namespace core
}  // namespace splam_mm
