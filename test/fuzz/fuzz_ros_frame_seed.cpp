// Seed writer of the fuzz_ros_frame target (not a fuzzer): inputs in the layout of
// ros_frame_input.h, from the real data at run time: LaserScan records of the shared rosbag as
// they are stored in it (their serialized bytes), the TUM fr1/xyz and rtabmap RGB-D frames
// shrunk to 64x48 or 96x72 (rgb8 / bgr8 / mono8 and 16UC1 / 32FC1 depth) with their intrinsics
// scaled to that size, and a synthetic corridor scan (361 beams over 180 deg). Run by scripts/fuzz.
// usage: fuzz_ros_frame_seed DATA_DIR OUT_DIR
#include <ros/serialization.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/LaserScan.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "ros_frame_input.h"

namespace {

using Bytes = std::vector<uint8_t>;

template <typename M>
Bytes serialize(const M& msg) {
  Bytes out(ros::serialization::serializationLength(msg));
  ros::serialization::OStream stream(out.data(), static_cast<uint32_t>(out.size()));
  ros::serialization::serialize(stream, msg);
  return out;
}

/** A straight corridor 2 m wide seen from its middle: 361 beams over 180 deg, 0.1-30 m. */
sensor_msgs::LaserScan corridor() {
  sensor_msgs::LaserScan s;
  s.header.frame_id = "laser";
  s.angle_min = static_cast<float>(-M_PI / 2);
  s.angle_max = static_cast<float>(M_PI / 2);
  s.angle_increment = static_cast<float>(M_PI / 360);
  s.range_min = 0.1f;
  s.range_max = 30.f;
  for (int i = 0; i <= 360; ++i) {
    const double a = s.angle_min + i * s.angle_increment;
    const double side = std::abs(std::sin(a));
    s.ranges.push_back(side < 1.0 / 30 ? 30.f
                                       : static_cast<float>(1.0 / side));  // 30: no return ahead
  }
  return s;
}

/** The header fields (name=value) of a bag record. */
std::map<std::string, std::string> bagFields(const uint8_t* p, uint32_t n) {
  std::map<std::string, std::string> fields;
  for (uint32_t i = 0; i + 4 <= n;) {
    uint32_t len = 0;
    std::memcpy(&len, p + i, 4);
    i += 4;
    if (len > n - i) break;
    const std::string f(reinterpret_cast<const char*>(p + i), len);
    i += len;
    const size_t eq = f.find('=');
    if (eq != std::string::npos) fields[f.substr(0, eq)] = f.substr(eq + 1);
  }
  return fields;
}

/** Walks the records of a bag (format 2.0, uncompressed chunks): connections on `topic` into
 *  *conns, the data of their message records into *out (at most n). */
void bagRecords(const uint8_t* p, size_t size, const std::string& topic, size_t n,
                std::set<std::string>* conns, std::vector<Bytes>* out) {
  for (size_t i = 0; i + 8 <= size && out->size() < n;) {
    uint32_t header_len = 0, data_len = 0;
    std::memcpy(&header_len, p + i, 4);
    if (header_len > size - i - 8) return;
    std::memcpy(&data_len, p + i + 4 + header_len, 4);
    const size_t data = i + 8 + header_len;
    if (data_len > size - data) return;
    std::map<std::string, std::string> h = bagFields(p + i + 4, header_len);
    const std::string op = h["op"];
    if (op == "\x05" && h["compression"] == "none")
      bagRecords(p + data, data_len, topic, n, conns, out);
    if (op == "\x07" && h["topic"] == topic) conns->insert(h["conn"]);
    if (op == "\x02" && conns->count(h["conn"])) out->emplace_back(p + data, p + data + data_len);
    i = data + data_len;
  }
}

/** The first `n` messages on `topic` of a bag, their bytes as stored in it. */
std::vector<Bytes> bagMessages(const std::string& path, const std::string& topic, size_t n) {
  std::ifstream f(path, std::ios::binary);
  const Bytes bag((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const std::string magic = "#ROSBAG V2.0\n";
  std::vector<Bytes> out;
  if (bag.size() < magic.size() || std::memcmp(bag.data(), magic.data(), magic.size()) != 0)
    return out;
  std::set<std::string> conns;
  bagRecords(bag.data() + magic.size(), bag.size() - magic.size(), topic, n, &conns, &out);
  return out;
}

sensor_msgs::Image imageMsg(const cv::Mat& m, const std::string& encoding) {
  sensor_msgs::Image msg;
  msg.header.frame_id = "camera_rgb_optical_frame";
  msg.height = static_cast<uint32_t>(m.rows);
  msg.width = static_cast<uint32_t>(m.cols);
  msg.encoding = encoding;
  msg.step = static_cast<uint32_t>(m.cols * m.elemSize());
  msg.data.resize(msg.step * msg.height);
  for (int r = 0; r < m.rows; ++r) std::memcpy(&msg.data[r * msg.step], m.ptr(r), msg.step);
  return msg;
}

struct RgbdSeed {
  Bytes rgb, depth, info;
};

/** One RGB-D frame at 64x48 (variant 1: 96x72, ORB's 31-pixel border needs more than 48 rows):
 *  depth_scale depth units per metre in the PNG; f, cx, cy at 640x480. */
bool rgbdSeed(const std::string& rgb_path, const std::string& depth_path, double depth_scale,
              double f, double cx, double cy, int variant, RgbdSeed* out) {
  cv::Mat bgr = cv::imread(rgb_path, cv::IMREAD_COLOR),
          d = cv::imread(depth_path, cv::IMREAD_ANYDEPTH);
  if (bgr.empty() || d.empty() || d.type() != CV_16UC1) return false;
  const int width = variant == 1 ? 96 : 64, height = width * 3 / 4;
  const double k = static_cast<double>(width) / bgr.cols;
  cv::resize(bgr, bgr, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  cv::resize(d, d, cv::Size(width, height), 0, 0, cv::INTER_NEAREST);
  cv::Mat mm, metres;
  d.convertTo(mm, CV_16UC1, 1000.0 / depth_scale);
  d.convertTo(metres, CV_32FC1, 1.0 / depth_scale);
  if (variant == 0) {
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    out->rgb = serialize(imageMsg(rgb, "rgb8"));
    out->depth = serialize(imageMsg(mm, "16UC1"));
  } else if (variant == 1) {
    out->rgb = serialize(imageMsg(bgr, "bgr8"));
    out->depth = serialize(imageMsg(metres, "32FC1"));
  } else {
    cv::Mat grey;
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    out->rgb = serialize(imageMsg(grey, "mono8"));
    out->depth = serialize(imageMsg(mm, "16UC1"));
  }
  sensor_msgs::CameraInfo info;
  info.header.frame_id = "camera_rgb_optical_frame";
  info.width = static_cast<uint32_t>(width);
  info.height = static_cast<uint32_t>(height);
  info.distortion_model = "plumb_bob";
  info.D.assign(5, 0.0);
  info.K = {f * k, 0, cx * k, 0, f * k, cy * k, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {f * k, 0, cx * k, 0, 0, f * k, cy * k, 0, 0, 0, 1, 0};
  out->info = serialize(info);
  return true;
}

/** mode (see ros_frame_input.h), then the sections. */
bool writeSeed(const std::string& path, uint8_t mode, const Bytes& scan, const RgbdSeed* rgbd) {
  Bytes in = {mode, 10, 0, 5};  // 0.1 m and 0.05 rad per frame
  splam_mm_fuzz::appendSection(scan, &in);
  if (rgbd) {
    splam_mm_fuzz::appendSection(rgbd->rgb, &in);
    splam_mm_fuzz::appendSection(rgbd->depth, &in);
    splam_mm_fuzz::appendSection(rgbd->info, &in);
  }
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  const bool ok = std::fwrite(in.data(), 1, in.size(), f) == in.size();
  return std::fclose(f) == 0 && ok;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: fuzz_ros_frame_seed DATA_DIR OUT_DIR\n");
    return 2;
  }
  const std::string data = argv[1], out = std::string(argv[2]) + "/";
  const std::vector<Bytes> scans =
      bagMessages(data + "/rosbag/laser_scan_matcher_demo.bag", "/scan", 2);
  const std::string tum = data + "/rgbd_frames/tum_fr1xyz/",
                    rtab = data + "/rgbd_frames/rtabmap_gtest_rgbd/";
  RgbdSeed tum_rgb, tum_bgr, rtab_mono;
  if (scans.size() < 2 ||
      !rgbdSeed(tum + "rgb/1305031102.211214.png", tum + "depth/1305031102.226738.png", 5000, 517.3,
                318.6, 255.3, 0, &tum_rgb) ||
      !rgbdSeed(tum + "rgb/1305031102.211214.png", tum + "depth/1305031102.226738.png", 5000, 517.3,
                318.6, 255.3, 1, &tum_bgr) ||
      !rgbdSeed(rtab + "rgb/17.jpg", rtab + "depth/17.png", 1000, 525, 319.5, 239.5, 2,
                &rtab_mono)) {
    std::fprintf(stderr,
                 "fuzz_ros_frame_seed: cannot read the bag's scans or the RGB-D frames under %s\n",
                 data.c_str());
    return 1;
  }
  const Bytes hall = serialize(corridor());
  // Modes: bit 0 ORB (else SIFT), bits 1-2 frames - 1.
  const bool ok =
      writeSeed(out + "seed_bag_scan", 0x02, scans[0], nullptr) &&             // SIFT, 2 frames
      writeSeed(out + "seed_bag_scan_tum_rgb8", 0x06, scans[1], &tum_rgb) &&   // SIFT, 4 frames
      writeSeed(out + "seed_corridor_tum_bgr8", 0x03, hall, &tum_bgr) &&       // ORB, 2 frames
      writeSeed(out + "seed_corridor_rtabmap_mono8", 0x00, hall, &rtab_mono);  // SIFT, 1 frame
  if (!ok) std::fprintf(stderr, "fuzz_ros_frame_seed: cannot write under %s\n", out.c_str());
  return ok ? 0 : 1;
}
