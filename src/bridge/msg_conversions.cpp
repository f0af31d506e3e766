#include "splam_mm/bridge/msg_conversions.h"

#include <cmath>

#include "splam_mm/core/laser/scan_filter.h"

namespace splam_mm {
namespace bridge {

core::LaserScan2D fromMsg(const sensor_msgs::LaserScan& scan, const core::Pose2D& laser_in_base,
                          size_t* invalid) {
  core::LaserScan2D out;
  out.laser_pose = laser_in_base;
  // A driver may declare any range_max (1e21 seen): beams beyond a 2D laser's physical range are
  // invalid, whatever the message says.
  const float range_max = core::clampLaserRange(scan.range_max);
  out.max_range = range_max;
  size_t bad = 0;
  if (!std::isfinite(scan.angle_min) || !std::isfinite(scan.angle_increment)) {
    if (invalid) *invalid = scan.ranges.size();  // no beam has a direction
    return out;
  }
  out.points.reserve(scan.ranges.size());
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const float r = scan.ranges[i];
    if (!std::isfinite(r) || r < scan.range_min || r >= range_max) {
      ++bad;
      continue;
    }
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    const Eigen::Vector2d p = laser_in_base.transformPoint(Eigen::Vector2d(r * std::cos(a), r * std::sin(a)));
    if (p.allFinite()) out.points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  if (invalid) *invalid = bad;
  return out;
}

void toMsg(const core::OccupancyGrid& grid, nav_msgs::OccupancyGrid* msg) {
  msg->info.resolution = static_cast<float>(grid.resolution);
  msg->info.width = static_cast<uint32_t>(grid.width);
  msg->info.height = static_cast<uint32_t>(grid.height);
  msg->info.origin.position.x = grid.origin_x;
  msg->info.origin.position.y = grid.origin_y;
  msg->info.origin.orientation.w = 1.0;
  msg->data.assign(grid.cells.begin(), grid.cells.end());
}

geometry_msgs::Transform toTransform(const core::Pose2D& p) {
  geometry_msgs::Transform t;
  t.translation.x = p.x;
  t.translation.y = p.y;
  t.rotation.z = std::sin(p.theta / 2);
  t.rotation.w = std::cos(p.theta / 2);
  return t;
}

core::Pose2D fromTransform(const geometry_msgs::Transform& t) {
  const auto& q = t.rotation;
  const double yaw = std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
  return core::Pose2D(t.translation.x, t.translation.y, yaw);
}

}  // namespace bridge
}  // namespace splam_mm

#include <algorithm>
#include <cstring>
#include <limits>

namespace splam_mm {
namespace bridge {
namespace {

/** Width and height fit the core images' int sizes. */
bool sizeFits(const sensor_msgs::Image& msg) {
  constexpr uint32_t kMax = static_cast<uint32_t>(std::numeric_limits<int>::max());
  return msg.width <= kMax && msg.height <= kMax;
}

}  // namespace

core::Status fromMsg(const sensor_msgs::Image& msg, core::ImageU8* image) {
  const std::string& e = msg.encoding;
  const int in_ch = e == "rgb8" || e == "bgr8" ? 3 : e == "rgba8" || e == "bgra8" ? 4 : e == "mono8" ? 1 : 0;
  if (in_ch == 0) {
    return core::Status(core::StatusCode::kInvalidArgument, "unsupported image encoding '" + e + "'");
  }
  if (!sizeFits(msg)) {
    return core::Status(core::StatusCode::kInvalidArgument, "image larger than 2^31 - 1 a side");
  }
  // 64-bit products: in 32 bits a width of 0x55555556 rgb8 made step 2 look like a full row (the
  // conversion then allocated 4 GB and read past the data).
  if (msg.step < static_cast<uint64_t>(msg.width) * in_ch ||
      msg.data.size() < static_cast<uint64_t>(msg.step) * msg.height) {
    return core::Status(core::StatusCode::kInvalidArgument, "image data shorter than its size");
  }
  image->width = static_cast<int>(msg.width);
  image->height = static_cast<int>(msg.height);
  image->channels = in_ch == 1 ? 1 : 3;
  image->data.resize(static_cast<size_t>(image->width) * image->height * image->channels);
  const bool swap = e == "rgb8" || e == "rgba8";
  for (uint32_t r = 0; r < msg.height; ++r) {
    const uint8_t* src = &msg.data[static_cast<size_t>(r) * msg.step];
    uint8_t* dst = &image->data[static_cast<size_t>(r) * msg.width * image->channels];
    for (uint32_t c = 0; c < msg.width; ++c, src += in_ch) {
      if (in_ch == 1) {
        *dst++ = src[0];
      } else {
        *dst++ = swap ? src[2] : src[0];
        *dst++ = src[1];
        *dst++ = swap ? src[0] : src[2];
      }
    }
  }
  return core::Status::Ok();
}

core::Status depthFromMsg(const sensor_msgs::Image& msg, core::DepthImage* depth) {
  const bool mm = msg.encoding == "16UC1" || msg.encoding == "mono16";
  const bool m = msg.encoding == "32FC1";
  if (!mm && !m) {
    return core::Status(core::StatusCode::kInvalidArgument, "unsupported depth encoding '" + msg.encoding + "'");
  }
  const size_t bytes = mm ? 2 : 4;
  if (!sizeFits(msg)) {
    return core::Status(core::StatusCode::kInvalidArgument,
                        "depth image larger than 2^31 - 1 a side");
  }
  if (msg.step < static_cast<uint64_t>(msg.width) * bytes ||
      msg.data.size() < static_cast<uint64_t>(msg.step) * msg.height) {
    return core::Status(core::StatusCode::kInvalidArgument, "depth data shorter than its size");
  }
  depth->width = static_cast<int>(msg.width);
  depth->height = static_cast<int>(msg.height);
  depth->meters.resize(static_cast<size_t>(msg.width) * msg.height);
  const bool swap = msg.is_bigendian != 0;
  for (uint32_t r = 0; r < msg.height; ++r) {
    for (uint32_t c = 0; c < msg.width; ++c) {
      const uint8_t* p = &msg.data[static_cast<size_t>(r) * msg.step + c * bytes];
      uint8_t b[4] = {p[0], p[1], bytes == 4 ? p[2] : uint8_t(0), bytes == 4 ? p[3] : uint8_t(0)};
      if (swap) std::reverse(b, b + bytes);
      float v;
      if (mm) {
        uint16_t u;
        std::memcpy(&u, b, 2);
        v = u * 0.001f;
      } else {
        std::memcpy(&v, b, 4);
      }
      depth->meters[static_cast<size_t>(r) * msg.width + c] = std::isfinite(v) && v > 0.f ? v : 0.f;
    }
  }
  return core::Status::Ok();
}

core::Status fromMsg(const sensor_msgs::CameraInfo& info, const core::Rigid3& camera_in_base,
                     core::CameraModel* camera) {
  camera->fx = info.K[0];
  camera->fy = info.K[4];
  camera->cx = info.K[2];
  camera->cy = info.K[5];
  camera->width = static_cast<int>(info.width);
  camera->height = static_cast<int>(info.height);
  camera->local_transform = camera_in_base;
  if (!camera->isValid()) {
    return core::Status(core::StatusCode::kInvalidArgument, "camera_info without focal lengths or size");
  }
  return core::Status::Ok();
}

core::Rigid3 rigidFromTransform(const geometry_msgs::Transform& t) {
  return core::Rigid3(Eigen::Quaterniond(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z),
                      Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z));
}

}  // namespace bridge
}  // namespace splam_mm
