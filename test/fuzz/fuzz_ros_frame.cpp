// libFuzzer target: what the Slam nodelet does with the messages of one acquisition. The bytes are
// ROS-serialized messages in the layout of ros_frame_input.h (a LaserScan, and optionally an RGB
// Image, a depth Image and a CameraInfo); each is deserialized with ros::serialization as the bytes
// of a topic or a bag would be, converted by the bridge (bridge::fromMsg, depthFromMsg) as
// SlamNodelet::onScan and onRgbd do, and the frame is then processed by a fresh core::Engine (no
// long-term store, STM of 2 nodes, vision on) for 1 to 4 iterations, the odometry advancing by the
// input's step each time. A refused message, an error Status or a dropped frame is a pass; a crash,
// an uncaught exception, a sanitizer report, a hang or an allocation beyond -rss_limit_mb is a
// finding. Built and run by scripts/fuzz (seeds: fuzz_ros_frame_seed). SPLAM_FUZZ_VERBOSE=1 prints
// what each frame became (to check that the seeds reach the engine).
#include <ros/serialization.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/LaserScan.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "ros_frame_input.h"
#include "splam_mm/bridge/msg_conversions.h"
#include "splam_mm/core/engine.h"

namespace {

using namespace splam_mm;

/** The next section of the input (see ros_frame_input.h); false at the end of the input. */
bool nextSection(const uint8_t** data, size_t* size, const uint8_t** section, size_t* length) {
  if (*size < 4) return false;
  uint32_t n = 0;
  for (int i = 0; i < 4; ++i) n |= static_cast<uint32_t>((*data)[i]) << (8 * i);
  *data += 4;
  *size -= 4;
  *length = n < *size ? n : *size;
  *section = *data;
  *data += *length;
  *size -= *length;
  return true;
}

/** Deserializes a message whose bytes have the shape `fits`; false for a refused message. */
template <typename M>
bool deserialize(const uint8_t* bytes, size_t length, bool fits, M* msg) {
  if (length == 0 || !fits) return false;
  try {
    ros::serialization::IStream stream(const_cast<uint8_t*>(bytes), static_cast<uint32_t>(length));
    ros::serialization::deserialize(stream, *msg);
    return true;
  } catch (const ros::Exception&) {  // StreamOverrunException: a message cut short
    return false;
  }
}

core::EngineConfig config(uint8_t mode) {
  core::EngineConfig c;
  c.acquisition_period = 0.0;
  c.memory.stm_size = 2;
  c.features.detector = (mode & 1) ? core::DetectorType::kOrb : core::DetectorType::kSift;
  c.features.max_features = 100;
  // Throughput (ICP dominates under the sanitizers): fewer points, iterations and map nodes than
  // the defaults; the same code runs (a longer scan is decimated, as a UTM-30LX's is by default).
  c.scan_max_points = 120;
  c.neighbor_map_nodes = 2;
  c.icp.max_iterations = 15;
  return c;
}

/** The camera's optical frame in the base frame: 0.5 m up, looking along the base's x. */
core::Rigid3 opticalInBase() {
  const Eigen::Matrix3d r = (Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished();
  return core::Rigid3(Eigen::Quaterniond(r), Eigen::Vector3d(0.1, 0.0, 0.5));
}

/** The messages of one input that deserialize (false: absent or refused). */
struct Messages {
  sensor_msgs::LaserScan scan;
  sensor_msgs::Image rgb, depth;
  sensor_msgs::CameraInfo info;
  bool have_scan = false, have_rgb = false, have_depth = false, have_info = false;
};

void decode(const uint8_t* data, size_t size, Messages* m) {
  const uint8_t* bytes[4] = {nullptr, nullptr, nullptr, nullptr};
  size_t n[4] = {0, 0, 0, 0};
  for (int i = 0; i < 4 && nextSection(&data, &size, &bytes[i], &n[i]); ++i) {
  }
  using splam_mm_fuzz::WireShape;
  m->have_scan = deserialize(bytes[0], n[0], WireShape(bytes[0], n[0]).laserScan(), &m->scan);
  m->have_rgb = deserialize(bytes[1], n[1], WireShape(bytes[1], n[1]).image(), &m->rgb);
  m->have_depth = deserialize(bytes[2], n[2], WireShape(bytes[2], n[2]).image(), &m->depth);
  m->have_info = deserialize(bytes[3], n[3], WireShape(bytes[3], n[3]).cameraInfo(), &m->info);
}

/** The frame the Slam nodelet would post: SlamNodelet::onRgbd (the images, then the camera; depth
 *  dropped without usable intrinsics), then onScan (the laser 0.2 m ahead of the base, turned by
 *  the scan's seq: any angle). */
core::Frame toFrame(const Messages& m) {
  core::Frame frame;
  if (m.have_rgb && bridge::fromMsg(m.rgb, &frame.rgb).ok()) {
    if (!m.have_depth || !bridge::depthFromMsg(m.depth, &frame.depth).ok()) {
      frame.depth = core::DepthImage();
    }
    if (!m.have_info || !bridge::fromMsg(m.info, opticalInBase(), &frame.camera).ok()) {
      frame.depth = core::DepthImage();
    }
  } else {
    frame.rgb = core::ImageU8();
  }
  if (m.have_scan) {
    size_t invalid = 0;
    frame.scan =
        bridge::fromMsg(m.scan, core::Pose2D(0.2, 0.0, m.scan.header.seq * 1e-3), &invalid);
  }
  return frame;
}

/** SPLAM_FUZZ_VERBOSE set: one line per frame and the module times on stderr (to check seeds). */
void report(int i, const core::Frame& f, const core::Engine& engine,
            const core::EngineStatistics& st) {
  static const bool verbose = std::getenv("SPLAM_FUZZ_VERBOSE") != nullptr;
  if (!verbose) return;
  const core::Node* n = engine.memory().node(st.node_id);
  std::fprintf(stderr,
               "fuzz_ros_frame: frame %d: %s, node %lld, %zu scan points, %zu words, rgb %dx%d, "
               "depth %dx%d, camera %s\n",
               i, st.processed ? "processed" : st.dropped_reason.c_str(),
               static_cast<long long>(st.node_id), n ? n->data.scan.points.size() : size_t(0),
               n ? n->words.size() : size_t(0), f.rgb.width, f.rgb.height, f.depth.width,
               f.depth.height, f.camera.isValid() ? "valid" : "none");
  for (const auto& kv : st.time_ms)
    std::fprintf(stderr, "  %s %.1f ms\n", kv.first.c_str(), kv.second);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < splam_mm_fuzz::kRosFrameHeaderBytes) return 0;
  const uint8_t mode = data[0];
  const int frames = 1 + ((mode >> 1) & 3);
  int8_t step[3];
  std::memcpy(step, data + 1, 3);
  Messages m;
  decode(data + splam_mm_fuzz::kRosFrameHeaderBytes, size - splam_mm_fuzz::kRosFrameHeaderBytes,
         &m);
  core::Frame frame = toFrame(m);
  if (frame.scan.empty() && frame.rgb.empty()) return 0;  // the nodelet skips such a frame

  core::Engine engine(config(mode), nullptr);
  if (!engine.init(0.0).ok()) __builtin_trap();  // the config above is valid
  for (int i = 0; i < frames; ++i) {
    frame.stamp = i;
    frame.odom = core::Pose2D(i * step[0] * 0.01, i * step[1] * 0.01, i * step[2] * 0.01);
    report(i, frame, engine, engine.process(frame));
  }
  return 0;
}
