#include "splam_mm/core/vision/features.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <tuple>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#ifdef SPLAM_SIFT_XFEATURES2D  // OpenCV < 4.4 with opencv_contrib (CMakeLists.txt)
#include <opencv2/xfeatures2d.hpp>
#endif

namespace splam_mm {
namespace core {

const char* detectorTypeName(DetectorType type) {
  switch (type) {
    case DetectorType::kSift:
      return "SIFT";
    case DetectorType::kOrb:
      return "ORB";
    case DetectorType::kGfttOrb:
      return "GFTT_ORB";
    case DetectorType::kAkaze:
      return "AKAZE";
  }
  return "UNKNOWN";
}

Status parseDetectorType(const std::string& name, DetectorType* type) {
  std::string n;
  for (char c : name) n += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (n == "SIFT")
    *type = DetectorType::kSift;
  else if (n == "ORB")
    *type = DetectorType::kOrb;
  else if (n == "GFTT_ORB" || n == "GFTT+ORB" || n == "GFTT/ORB")
    *type = DetectorType::kGfttOrb;
  else if (n == "AKAZE")
    *type = DetectorType::kAkaze;
  else
    return Status(StatusCode::kInvalidArgument, "features/detector: unknown detector '" + name +
                                                    "' (SIFT, ORB, GFTT_ORB, AKAZE)");
  return Status::Ok();
}

Status FeatureConfig::validate() const {
  if (max_features < 1) {
    return Status(StatusCode::kInvalidArgument, "features/max_features must be >= 1");
  }
  if (!(min_depth >= 0.0) || !(max_depth >= 0.0) || !std::isfinite(min_depth) ||
      !std::isfinite(max_depth)) {
    return Status(StatusCode::kInvalidArgument, "features/min_depth and max_depth must be >= 0");
  }
  if (max_width != 0 && max_width < 16) {
    return Status(StatusCode::kInvalidArgument, "features/max_width must be 0 (off) or >= 16 px");
  }
  if (!(sift_contrast_threshold > 0.0) || !std::isfinite(sift_contrast_threshold) ||
      !(sift_edge_threshold > 0.0) || !std::isfinite(sift_edge_threshold)) {
    return Status(StatusCode::kInvalidArgument,
                  "features/sift_contrast_threshold and sift_edge_threshold must be > 0");
  }
  if (orb_fast_threshold < 1 || orb_edge_threshold < 0 || orb_patch_size < 2 ||
      !(orb_scale_factor > 1.0) || !std::isfinite(orb_scale_factor) || orb_levels < 1) {
    return Status(StatusCode::kInvalidArgument,
                  "features/orb_*: fast_threshold >= 1, edge_threshold >= 0, patch_size >= 2, "
                  "scale_factor > 1, levels >= 1");
  }
  if (!(gftt_quality > 0.0 && gftt_quality < 1.0) || !(gftt_min_distance >= 0.0) ||
      !std::isfinite(gftt_min_distance)) {
    return Status(StatusCode::kInvalidArgument,
                  "features/gftt_quality must be in (0, 1), gftt_min_distance >= 0");
  }
  if (max_depth > 0.0 && max_depth <= min_depth) {
    return Status(StatusCode::kInvalidArgument, "features/max_depth must exceed min_depth");
  }
  return Status::Ok();
}

namespace {

/** SIFT where this build has it, else null (the caller falls back to ORB). */
cv::Ptr<cv::Feature2D> createSift(const FeatureConfig& c) {
#if defined(SPLAM_SIFT_XFEATURES2D)
  try {  // opencv_contrib built without OPENCV_ENABLE_NONFREE throws here
    return cv::xfeatures2d::SIFT::create(0, 3, c.sift_contrast_threshold, c.sift_edge_threshold);
  } catch (const cv::Exception&) {
    return nullptr;
  }
#elif SPLAM_HAVE_SIFT
  return cv::SIFT::create(0, 3, c.sift_contrast_threshold, c.sift_edge_threshold);
#else
  (void)c;
  return nullptr;
#endif
}

cv::Ptr<cv::ORB> createOrb(const FeatureConfig& c) {
  return cv::ORB::create(c.max_features, static_cast<float>(c.orb_scale_factor), c.orb_levels,
                         c.orb_edge_threshold, 0, 2, cv::ORB::HARRIS_SCORE, c.orb_patch_size,
                         c.orb_fast_threshold);
}

}  // namespace

struct FeatureExtractor::Impl {
  cv::Ptr<cv::Feature2D> detector;
  cv::Ptr<cv::Feature2D> descriptor;  // same as detector unless GFTT+ORB
  bool upright = false;                // descriptors at angle 0
  /** Keypoints (at most max_features, strongest first) and descriptors; false with a warning. */
  bool detect(const cv::Mat& grey, const cv::Mat& mask, int max_features,
              std::vector<cv::KeyPoint>* kps, cv::Mat* desc, FeatureResult* result);
};

FeatureExtractor::FeatureExtractor(const FeatureConfig& config) : config_(config), impl_(new Impl) {
  const Status s = config_.validate();
  if (!s.ok()) {
    config_warning_ = "invalid feature config (" + s.message() + "), defaults used";
    config_ = FeatureConfig();
  }
  if (config_.detector == DetectorType::kSift && !(impl_->detector = createSift(config_))) {
    config_warning_ = "features/detector SIFT is not available in this build (OpenCV " CV_VERSION
                      " without SIFT), ORB used";
    config_.detector = DetectorType::kOrb;
  }
  const int n = config_.max_features;
  switch (config_.detector) {
    // SIFT keeps every keypoint and extract() cuts to max_features: SIFT's own cut (nth_element
    // over keypoints gathered by parallel workers) breaks ties differently from run to run.
    case DetectorType::kSift:  // created above
      break;
    case DetectorType::kOrb:
      impl_->detector = createOrb(config_);
      impl_->upright = config_.upright;
      break;
    case DetectorType::kGfttOrb:  // single scale: a keypoint's descriptor comes from level 0
      impl_->detector = cv::GFTTDetector::create(n, config_.gftt_quality, config_.gftt_min_distance);
      impl_->descriptor = createOrb(config_);
      impl_->upright = config_.upright;
      break;
    case DetectorType::kAkaze:
      impl_->detector = cv::AKAZE::create();
      break;
  }
  if (!impl_->descriptor) impl_->descriptor = impl_->detector;
}

FeatureExtractor::~FeatureExtractor() = default;

namespace {

cv::Mat toGrey(const ImageU8& image) {
  cv::Mat m(image.height, image.width, CV_8UC(image.channels),
            const_cast<uint8_t*>(image.data.data()));
  cv::Mat grey;
  if (image.channels == 1)
    grey = m;
  else if (image.channels == 3)
    cv::cvtColor(m, grey, cv::COLOR_BGR2GRAY);
  else
    cv::cvtColor(m, grey, cv::COLOR_BGRA2GRAY);
  return grey;
}

bool depthUsable(float d, const FeatureConfig& c) {
  return std::isfinite(d) && d > 0.f && d >= c.min_depth &&
         (c.max_depth <= 0.0 || d <= c.max_depth);
}

/** Depth at a keypoint: the nearest pixel, else the smallest valid value of its 3x3 block. */
float depthAt(const DepthImage& depth, float x, float y, const FeatureConfig& c) {
  const int u = static_cast<int>(std::lround(x)), v = static_cast<int>(std::lround(y));
  auto at = [&](int uu, int vv) {
    if (uu < 0 || vv < 0 || uu >= depth.width || vv >= depth.height) return 0.f;
    return depth.meters[static_cast<size_t>(vv) * depth.width + uu];
  };
  const float d0 = at(u, v);
  if (depthUsable(d0, c)) return d0;
  float best = 0.f;
  for (int dv = -1; dv <= 1; ++dv) {
    for (int du = -1; du <= 1; ++du) {
      const float d = at(u + du, v + dv);
      if (depthUsable(d, c) && (best == 0.f || d < best)) best = d;
    }
  }
  return best;
}

void copyDescriptor(const cv::Mat& desc, int row, std::vector<uint8_t>* out) {
  out->resize(desc.cols);
  if (desc.type() == CV_8U) {
    std::copy(desc.ptr<uint8_t>(row), desc.ptr<uint8_t>(row) + desc.cols, out->begin());
    return;
  }
  const float* f = desc.ptr<float>(row);
  for (int i = 0; i < desc.cols; ++i) {
    (*out)[i] = static_cast<uint8_t>(std::min(255.f, std::max(0.f, std::round(f[i]))));
  }
}

/** Downscales grey (and a non-empty mask) to at most max_width columns (0: never); returns the
 *  factor full / reduced (1 when unchanged). */
double downscale(int max_width, cv::Mat* grey, cv::Mat* mask) {
  if (max_width <= 0 || grey->cols <= max_width) return 1.0;
  const double scale = static_cast<double>(grey->cols) / max_width;
  const cv::Size size(max_width, std::max(1, static_cast<int>(std::lround(grey->rows / scale))));
  cv::Mat small;
  cv::resize(*grey, small, size, 0, 0, cv::INTER_AREA);
  *grey = small;
  if (!mask->empty()) {
    cv::Mat m;
    cv::resize(*mask, m, size, 0, 0, cv::INTER_NEAREST);
    *mask = m;
  }
  return scale;
}

}  // namespace

namespace {

/** Checks the inputs; false (with a warning) when the node must stay without words. */
bool inputsUsable(const ImageU8& image, const DepthImage* depth, const CameraModel* camera,
                  FeatureResult* result) {
  if (image.empty() || !image.isConsistent()) {
    result->warnings.push_back("empty or inconsistent image: node without words");
    return false;
  }
  if (depth == nullptr || depth->empty()) return true;
  if (!depth->isConsistent()) {
    result->warnings.push_back("inconsistent depth image: node without words");
    return false;
  }
  if (depth->width != image.width || depth->height != image.height) {
    result->warnings.push_back("depth size " + std::to_string(depth->width) + "x" +
                               std::to_string(depth->height) + " differs from image size " +
                               std::to_string(image.width) + "x" + std::to_string(image.height) +
                               ": node without words");
    return false;
  }
  if (camera == nullptr || !camera->isValid() || !std::isfinite(camera->fx) ||
      !std::isfinite(camera->fy) || !std::isfinite(camera->cx) || !std::isfinite(camera->cy)) {
    result->warnings.push_back("depth given without valid camera intrinsics: node without words");
    return false;
  }
  return true;
}

cv::Mat depthMask(const DepthImage& depth, const FeatureConfig& config) {
  cv::Mat mask(depth.height, depth.width, CV_8U);
  for (int r = 0; r < depth.height; ++r) {
    for (int c = 0; c < depth.width; ++c) {
      const float d = depth.meters[static_cast<size_t>(r) * depth.width + c];
      mask.at<uint8_t>(r, c) = depthUsable(d, config) ? 255 : 0;
    }
  }
  return mask;
}

void fillWord(const cv::KeyPoint& k, const cv::Mat& desc, int row, const DepthImage* depth,
              const CameraModel* camera, const FeatureConfig& config, VisualWord* w) {
  w->keypoint.x = k.pt.x;
  w->keypoint.y = k.pt.y;
  w->keypoint.size = k.size;
  w->keypoint.angle = k.angle;
  w->keypoint.response = k.response;
  w->keypoint.octave = k.octave;
  copyDescriptor(desc, row, &w->descriptor);
  if (depth == nullptr) return;
  const float d = depthAt(*depth, k.pt.x, k.pt.y, config);
  if (d <= 0.f) return;
  const Eigen::Vector3d pc((k.pt.x - camera->cx) * d / camera->fx,
                           (k.pt.y - camera->cy) * d / camera->fy, d);
  w->point = (camera->local_transform * pc).cast<float>();
  w->has_point = w->point.allFinite();
}

}  // namespace

bool FeatureExtractor::Impl::detect(const cv::Mat& grey, const cv::Mat& mask, int max_features,
                                    std::vector<cv::KeyPoint>* kps, cv::Mat* desc,
                                    FeatureResult* result) {
  try {
    detector->detect(grey, *kps, mask);
    // A total order (OpenCV's parallel detectors return keypoints in a varying order), so that
    // the words and their ids are reproducible; then cut: retainBest would keep boundary ties.
    std::sort(kps->begin(), kps->end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
      return std::tie(b.response, a.pt.y, a.pt.x, a.size, a.angle, a.octave) <
             std::tie(a.response, b.pt.y, b.pt.x, b.size, b.angle, b.octave);
    });
    if (static_cast<int>(kps->size()) > max_features) kps->resize(max_features);
    if (upright) {
      for (cv::KeyPoint& k : *kps) k.angle = 0.f;  // ORB's compute keeps given angles
    }
    if (!kps->empty()) descriptor->compute(grey, *kps, *desc);
  } catch (const cv::Exception& e) {
    result->warnings.push_back(std::string("feature extraction failed: ") + e.what());
    return false;
  }
  if (kps->empty() || desc->rows != static_cast<int>(kps->size())) {
    result->warnings.push_back("no features found (empty or uniform image): node without words");
    return false;
  }
  return true;
}

Status FeatureExtractor::extract(const ImageU8& image, const DepthImage* depth,
                                 const CameraModel* camera, FeatureResult* result) {
  if (result == nullptr) return Status(StatusCode::kInvalidArgument, "extract: null result");
  *result = FeatureResult();
  if (!config_warning_.empty()) result->warnings.push_back(config_warning_);
  if (!inputsUsable(image, depth, camera, result)) return Status::Ok();
  const DepthImage* dp = depth != nullptr && !depth->empty() ? depth : nullptr;
  cv::Mat grey = toGrey(image);
  cv::Mat mask = dp && config_.mask_from_depth ? depthMask(*dp, config_) : cv::Mat();
  const double scale = downscale(config_.max_width, &grey, &mask);
  std::vector<cv::KeyPoint> kps;
  cv::Mat desc;
  if (!impl_->detect(grey, mask, config_.max_features, &kps, &desc, result)) return Status::Ok();
  if (scale != 1.0) {
    for (cv::KeyPoint& k : kps) {  // pixel centres: x_full + 0.5 = scale * (x + 0.5)
      k.pt.x = static_cast<float>(scale * (k.pt.x + 0.5) - 0.5);
      k.pt.y = static_cast<float>(scale * (k.pt.y + 0.5) - 0.5);
      k.size = static_cast<float>(k.size * scale);
    }
  }
  result->words.resize(kps.size());
  for (size_t i = 0; i < kps.size(); ++i) {
    fillWord(kps[i], desc, static_cast<int>(i), dp, camera, config_, &result->words[i]);
    if (result->words[i].has_point) ++result->with_point;
  }
  if (dp && result->with_point == 0) {
    result->warnings.push_back("no valid depth at any feature: words without 3D points");
  }
  return Status::Ok();
}

Status FeatureExtractor::extract(const SensorData& data, FeatureResult* result) {
  if (result == nullptr) return Status(StatusCode::kInvalidArgument, "extract: null result");
  ImageU8 image;
  Status s = decodeImage(data.rgb_jpeg, &image);
  if (!s.ok()) {
    *result = FeatureResult();
    result->warnings.push_back("rgb image: " + s.message() + ": node without words");
    return Status::Ok();
  }
  DepthImage depth;
  if (!data.depth_png.empty()) {
    s = decodeDepth(data.depth_png, 1000.0, &depth);
    if (!s.ok()) {
      *result = FeatureResult();
      result->warnings.push_back("depth image: " + s.message() + ": node without words");
      return Status::Ok();
    }
  }
  return extract(image, depth.empty() ? nullptr : &depth, &data.camera, result);
}

}  // namespace core
}  // namespace splam_mm
