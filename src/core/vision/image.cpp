#include "splam_mm/core/vision/image.h"

#include <cmath>
#include <fstream>
#include <iterator>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace splam_mm {
namespace core {

bool ImageU8::isConsistent() const {
  return width > 0 && height > 0 && (channels == 1 || channels == 3 || channels == 4) &&
         data.size() == static_cast<size_t>(width) * height * channels;
}

bool DepthImage::isConsistent() const {
  return width > 0 && height > 0 && meters.size() == static_cast<size_t>(width) * height;
}

namespace {

cv::Mat decodeAny(const std::vector<uint8_t>& bytes, int flags) {
  if (bytes.empty()) return cv::Mat();
  try {
    return cv::imdecode(
        cv::Mat(1, static_cast<int>(bytes.size()), CV_8U, const_cast<uint8_t*>(bytes.data())),
        flags);
  } catch (const cv::Exception&) {
    return cv::Mat();
  }
}

}  // namespace

Status decodeImage(const std::vector<uint8_t>& bytes, ImageU8* image) {
  if (image == nullptr) return Status(StatusCode::kInvalidArgument, "decodeImage: null output");
  *image = ImageU8();
  if (bytes.empty()) return Status(StatusCode::kInvalidArgument, "empty image data");
  cv::Mat m = decodeAny(bytes, cv::IMREAD_ANYCOLOR | cv::IMREAD_ANYDEPTH);
  if (m.empty()) return Status(StatusCode::kCorrupt, "image data could not be decoded");
  if (m.depth() != CV_8U) {
    double lo = 0.0, hi = 0.0;
    cv::minMaxLoc(m.reshape(1), &lo, &hi);
    cv::Mat scaled;
    const double range = hi > lo ? hi - lo : 1.0;
    m.convertTo(scaled, CV_8U, 255.0 / range, -lo * 255.0 / range);
    m = scaled;
  }
  if (m.channels() == 2) {  // grey + alpha
    cv::Mat grey;
    cv::extractChannel(m, grey, 0);
    m = grey;
  }
  if (m.channels() != 1 && m.channels() != 3 && m.channels() != 4) {
    return Status(StatusCode::kCorrupt, "image has an unsupported number of channels");
  }
  if (!m.isContinuous()) m = m.clone();
  image->width = m.cols;
  image->height = m.rows;
  image->channels = m.channels();
  image->data.assign(m.data, m.data + m.total() * m.elemSize());
  return Status::Ok();
}

Status decodeDepth(const std::vector<uint8_t>& bytes, double units_per_meter, DepthImage* depth) {
  if (depth == nullptr) return Status(StatusCode::kInvalidArgument, "decodeDepth: null output");
  *depth = DepthImage();
  if (!(units_per_meter > 0.0) || !std::isfinite(units_per_meter)) {
    return Status(StatusCode::kInvalidArgument, "depth units per metre must be > 0");
  }
  if (bytes.empty()) return Status(StatusCode::kInvalidArgument, "empty depth data");
  cv::Mat m = decodeAny(bytes, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  if (m.empty()) return Status(StatusCode::kCorrupt, "depth data could not be decoded");
  if (m.channels() != 1) return Status(StatusCode::kCorrupt, "depth image must have one channel");
  cv::Mat f;
  if (m.depth() == CV_16U) {
    m.convertTo(f, CV_32F, 1.0 / units_per_meter);
  } else if (m.depth() == CV_32F) {
    f = m;
  } else {
    return Status(StatusCode::kCorrupt, "depth image must be 16-bit unsigned or 32-bit float");
  }
  if (!f.isContinuous()) f = f.clone();
  depth->width = f.cols;
  depth->height = f.rows;
  const float* p = f.ptr<float>();
  depth->meters.assign(p, p + f.total());
  return Status::Ok();
}

Status encodeDepthPngMm(const DepthImage& depth, std::vector<uint8_t>* bytes) {
  if (bytes == nullptr)
    return Status(StatusCode::kInvalidArgument, "encodeDepthPngMm: null output");
  if (!depth.isConsistent())
    return Status(StatusCode::kInvalidArgument, "inconsistent depth image");
  cv::Mat mm(depth.height, depth.width, CV_16U);
  for (int r = 0; r < depth.height; ++r) {
    for (int c = 0; c < depth.width; ++c) {
      const float d = depth.meters[static_cast<size_t>(r) * depth.width + c];
      const double v = std::isfinite(d) && d > 0.f ? std::round(d * 1000.0) : 0.0;
      mm.at<uint16_t>(r, c) = static_cast<uint16_t>(std::min(v, 65535.0));
    }
  }
  if (!cv::imencode(".png", mm, *bytes))
    return Status(StatusCode::kInternal, "PNG encoding failed");
  return Status::Ok();
}

Status readFileBytes(const std::string& path, std::vector<uint8_t>* bytes) {
  if (bytes == nullptr) return Status(StatusCode::kInvalidArgument, "readFileBytes: null output");
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status(StatusCode::kNotFound, "cannot open " + path);
  bytes->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) return Status(StatusCode::kIoError, "cannot read " + path);
  return Status::Ok();
}

Status readImageFile(const std::string& path, ImageU8* image) {
  std::vector<uint8_t> bytes;
  Status s = readFileBytes(path, &bytes);
  if (!s.ok()) return s;
  s = decodeImage(bytes, image);
  if (!s.ok()) return Status(s.code(), path + ": " + s.message());
  return s;
}

Status readDepthFile(const std::string& path, double units_per_meter, DepthImage* depth) {
  std::vector<uint8_t> bytes;
  Status s = readFileBytes(path, &bytes);
  if (!s.ok()) return s;
  s = decodeDepth(bytes, units_per_meter, depth);
  if (!s.ok()) return Status(s.code(), path + ": " + s.message());
  return s;
}

}  // namespace core
}  // namespace splam_mm
