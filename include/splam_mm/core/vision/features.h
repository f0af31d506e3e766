// FeatureExtractor: keypoints and descriptors of an image (OpenCV), each turned into a VisualWord
// (word_id -1 until the Vocabulary quantizes it) with its 3D point from the registered depth:
// P_camera = [(x-cx)d/fx, (y-cy)d/fy, d], then P_base = camera.local_transform * P_camera.
// Keypoints without valid depth keep has_point = false but still vote for appearance.
//
// Bad input never fails the call: an empty/uniform image, mismatched RGB/depth sizes, depth given
// without valid intrinsics, or an undecodable image give a result without words and a warning.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/memory/node.h"
#include "splam_mm/core/vision/image.h"

namespace splam_mm {
namespace core {

enum class DetectorType { kSift = 0, kOrb, kGfttOrb, kAkaze };

// SPLAM_HAVE_SIFT (set by CMakeLists.txt): 1 when this build has SIFT (cv::SIFT of OpenCV >= 4.4, or
// cv::xfeatures2d::SIFT of opencv_contrib below 4.4), 0 otherwise (e.g. Ubuntu 20.04's OpenCV 4.2
// without contrib): then a SIFT request falls back to ORB with a warning.
#ifndef SPLAM_HAVE_SIFT
#define SPLAM_HAVE_SIFT 1
#endif
/** ORB (upright, FAST threshold 10, 15 px patch; see FeatureConfig): on the image folders of
 *  docs/evaluation.md it has the higher recall at 100% precision and takes a tenth of SIFT's time. */
constexpr DetectorType kDefaultDetector = DetectorType::kOrb;
/** Float descriptors (SIFT; stored one byte per dimension) or packed binary ones (ORB, AKAZE). */
enum class DescriptorKind { kFloat = 0, kBinary };

const char* detectorTypeName(DetectorType type);
/** "SIFT", "ORB", "GFTT_ORB" (or "GFTT+ORB"), "AKAZE", case-insensitive. */
Status parseDetectorType(const std::string& name, DetectorType* type);
constexpr DescriptorKind descriptorKindOf(DetectorType type) {
  return type == DetectorType::kSift ? DescriptorKind::kFloat : DescriptorKind::kBinary;
}

struct FeatureConfig {
  /** `features/detector` */
  DetectorType detector = kDefaultDetector;
  /** `features/max_features`: the strongest responses are kept. */
  int max_features = 400;
  /** `features/mask_from_depth`: detect only where the depth is valid (when depth is given). */
  bool mask_from_depth = false;
  /** `features/min_depth`, `features/max_depth` (m): valid depth range of 3D points; 0 = no bound.
   */
  double min_depth = 0.0;
  double max_depth = 0.0;
  /** `features/max_width` (px): a wider image is downscaled (area averaging, same aspect) to this
   *  width for detection and description, keypoints are mapped back to full-resolution pixels
   *  (their 3D points come from the full-resolution depth); 0 = always full resolution. SIFT's
   *  cost grows with the pixel count (~300 ms for 640x480 here, git history of README.md): with T = 0.2 s and a
   *  640x480 camera set 320. It also halves the number of SIFT features of a real frame. */
  int max_width = 0;
  /** `features/sift_contrast_threshold`, `features/sift_edge_threshold`: SIFT's (Lowe's) filters
   *  of weak and edge-like extrema (OpenCV's defaults 0.04 and 10). A lower contrast threshold
   *  finds more keypoints on low-contrast images (simulated walls and posters, git history of README.md). */
  double sift_contrast_threshold = 0.04;
  double sift_edge_threshold = 10.0;
  /** ORB (detector of ORB, descriptor of ORB and GFTT_ORB): `features/orb_fast_threshold` (grey
   *  levels; OpenCV's 20), `features/orb_edge_threshold` and `features/orb_patch_size` (px;
   *  OpenCV's 31 and 31), `features/orb_scale_factor` and `features/orb_levels` (the pyramid;
   *  OpenCV's 1.2 and 8). A 15 px patch and a 15 px border keep keypoints on small images and
   *  near the edges, the lower FAST threshold finds them on low-contrast walls (docs/evaluation.md,
   *  "Appearance loop closure on image folders"). */
  int orb_fast_threshold = 10;
  int orb_edge_threshold = 15;
  int orb_patch_size = 15;
  double orb_scale_factor = 1.2;
  int orb_levels = 8;
  /** `features/upright`: ORB and GFTT_ORB descriptors at angle 0 instead of each keypoint's own
   *  orientation (a ground robot's camera does not roll: the orientation only adds noise). */
  bool upright = true;
  /** GFTT_ORB: `features/gftt_quality` (of the strongest corner's response; RTAB-Map's 0.001)
   *  and `features/gftt_min_distance` (px). */
  double gftt_quality = 0.001;
  double gftt_min_distance = 7.0;
  Status validate() const;
};

struct FeatureResult {
  std::vector<VisualWord> words;  // word_id = -1, descriptor filled
  int with_point = 0;             // words with a 3D point
  std::vector<std::string> warnings;
};

class FeatureExtractor {
 public:
  /** The config must be valid (validate() first); an invalid one falls back to the defaults and
   *  every extract() reports it as a warning. */
  explicit FeatureExtractor(const FeatureConfig& config = FeatureConfig());
  ~FeatureExtractor();
  FeatureExtractor(const FeatureExtractor&) = delete;
  FeatureExtractor& operator=(const FeatureExtractor&) = delete;

  /** `depth` and `camera` may be null (appearance only). With depth, the camera must be valid and
   *  the depth the size of the image. */
  Status extract(const ImageU8& image, const DepthImage* depth, const CameraModel* camera,
                 FeatureResult* result);
  /** Decodes data.rgb_jpeg and data.depth_png (16-bit mm) and extracts with data.camera. */
  Status extract(const SensorData& data, FeatureResult* result);

  const FeatureConfig& config() const { return config_; }
  DescriptorKind descriptorKind() const { return descriptorKindOf(config_.detector); }

 private:
  struct Impl;
  FeatureConfig config_;
  std::string config_warning_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace core
}  // namespace splam_mm
