// Plain image containers of the vision module, so that public headers stay free of OpenCV types.
// Decoding accepts whatever OpenCV's imdecode reads (JPEG, PNG, BMP, ...); failures are a Status,
// never an exception.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "splam_mm/core/common/status.h"

namespace splam_mm {
namespace core {

/** 8-bit image, row-major, channels interleaved (1 = grey, 3 = BGR, 4 = BGRA). */
struct ImageU8 {
  int width = 0, height = 0, channels = 0;
  std::vector<uint8_t> data;  // width * height * channels bytes
  bool empty() const { return width <= 0 || height <= 0 || data.empty(); }
  bool isConsistent() const;  // sizes agree with data and channels is 1, 3 or 4
};

/** Depth registered to the colour image, metres; 0 or NaN where unknown. */
struct DepthImage {
  int width = 0, height = 0;
  std::vector<float> meters;  // width * height values, row-major
  bool empty() const { return width <= 0 || height <= 0 || meters.empty(); }
  bool isConsistent() const;
};

/** Decodes an encoded colour or grey image (any depth is converted to 8 bits). */
Status decodeImage(const std::vector<uint8_t>& bytes, ImageU8* image);
/** Decodes a depth image: 16-bit unsigned (units_per_meter per metre, 1000 for millimetres, 5000
 *  for TUM) or 32-bit float (metres, units_per_meter ignored). */
Status decodeDepth(const std::vector<uint8_t>& bytes, double units_per_meter, DepthImage* depth);
/** Encodes a 16-bit PNG in millimetres (SensorData::depth_png). */
Status encodeDepthPngMm(const DepthImage& depth, std::vector<uint8_t>* bytes);
Status readImageFile(const std::string& path, ImageU8* image);
Status readDepthFile(const std::string& path, double units_per_meter, DepthImage* depth);
/** Reads a whole file into memory. */
Status readFileBytes(const std::string& path, std::vector<uint8_t>* bytes);

}  // namespace core
}  // namespace splam_mm
