// The input layout of the fuzz_ros_frame target, shared with its seed writer fuzz_ros_frame_seed:
//   byte 0      mode: bit 0 ORB (else SIFT) features; bits 1-2: frames - 1 (1 to 4 engine
//   iterations) bytes 1-3   int8 odometry step per frame: dx (cm), dy (cm), dtheta (1/100 rad) then
//   up to four sections, each a little-endian uint32 byte count and that many bytes of one
//   ROS-serialized message (the bytes of a topic or a bag record): sensor_msgs/LaserScan, RGB
//   sensor_msgs/Image, depth sensor_msgs/Image, sensor_msgs/CameraInfo. A missing or empty section
//   is an absent message; a count past the end of the input takes the bytes that are left.
//
// WireShape: the shape of those messages walked over their bytes, every declared array or string
// length checked against the bytes left. roscpp_serialization resizes a vector to its declared
// length before it checks the buffer (and computes the byte count in 32 bits): four bytes declaring
// 2^30 floats allocate 4 GB in the library, not in splam_mm. The target deserializes only the
// messages whose shape fits their bytes (bytes after the message are ignored, as by roscpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace splam_mm_fuzz {

constexpr size_t kRosFrameHeaderBytes = 4;

class WireShape {
 public:
  WireShape(const uint8_t* data, size_t size) : p_(data), left_(size) {}
  bool laserScan() { return header() && skip(7 * 4) && array(4) && array(4); }
  bool image() { return header() && skip(8) && array(1) && skip(5) && array(1); }
  bool cameraInfo() { return header() && skip(8) && array(1) && array(8) && skip(30 * 8 + 8 + 17); }

 private:
  bool skip(uint64_t n) {
    if (n > left_) return false;
    p_ += n;
    left_ -= static_cast<size_t>(n);
    return true;
  }
  bool array(uint64_t element_bytes) {  // uint32 count, then count elements (a string: 1 byte each)
    uint32_t n = 0;
    if (left_ < 4) return false;
    std::memcpy(&n, p_, 4);
    return skip(4) && skip(n * element_bytes);
  }
  bool header() { return skip(12) && array(1); }  // seq, stamp (2 x uint32), frame_id
  const uint8_t* p_;
  size_t left_;
};

/** Appends a section (uint32 little-endian count, then the bytes). */
inline void appendSection(const std::vector<uint8_t>& bytes, std::vector<uint8_t>* out) {
  const uint32_t n = static_cast<uint32_t>(bytes.size());
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<uint8_t>(n >> (8 * i)));
  out->insert(out->end(), bytes.begin(), bytes.end());
}

}  // namespace splam_mm_fuzz
