// SimBagWriter: a short simulated run written as a bag has the topics, message counts, stamps and
// frames of the Simulator nodelet, read back with the rosbag API. Counts follow from the rates:
// 2 s at 100 Hz physics = ticks 1..200; laser 10 Hz -> 20 scans, camera 15 Hz -> floor(200 * 0.15)
// = 30 frames, odometry on even ticks -> 100.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>

#include "splam_mm/bridge/sim_bag_writer.h"
#include "splam_mm/core/sim/world_loader.h"

namespace splam_mm {
namespace bridge {
namespace {
namespace sim = core::sim;

const char* kWorld = R"(world:
  name: bagtest
  ceiling_height: 2.6
  floor_texture: floor
  ceiling_texture: ceiling
  wall_texture: white
textures:
  white: {type: plain, color: [240, 240, 240]}
  floor: {type: noise, color: [100, 100, 100], amplitude: 10, size: [1, 1], seed: 1}
  ceiling: {type: plain, color: [250, 250, 250]}
walls:
  - {polyline: [[-5, -5], [5, -5], [5, 5], [-5, 5], [-5, -5]]}
start_pose: [0, 0, 0]
)";

struct Recorded {
  std::map<std::string, int> counts;
  sim::RgbdImage last_image;
  double last_image_time = 0.0;
  core::Pose2D last_odom;
};

Recorded record(const std::string& path) {
  sim::World world;
  EXPECT_TRUE(sim::parseWorld(kWorld, "bagtest.yaml", &world).ok());
  sim::SimulatorConfig config;
  config.camera.width = 80;
  config.camera.height = 60;
  sim::Simulator s;
  EXPECT_TRUE(s.init(world, config).ok());
  SimBagWriter bag;
  EXPECT_TRUE(bag.open(path, s).ok());
  Recorded r;
  sim::LaserScanData scan;
  while (s.tick() < 200) {
    s.setCommand(0.3, 0.2);
    const sim::StepEvents e = s.step();
    if (s.tick() % 2 == 0) bag.odometry(s.time()), r.last_odom = s.odometry();
    if (e.scan) s.scan(&scan), bag.scan(s.time(), scan);
    if (e.camera) {
      s.renderCamera(&r.last_image);
      bag.frame(s.time(), r.last_image);
      r.last_image_time = s.time();
    }
  }
  EXPECT_TRUE(bag.close().ok());
  return r;
}

TEST(SimBag, TopicsCountsStampsAndFrames) {
  const std::string path = "/tmp/splam_test_sim_bag_" + std::to_string(::getpid()) + ".bag";
  const Recorded rec = record(path);
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag);
  std::map<std::string, int> counts;
  std::map<std::string, std::string> types;
  std::map<std::string, double> last_stamp;
  sensor_msgs::Image last_depth;
  std::map<double, int> frame_parts;  // stamp -> rgb + depth + info seen
  bool static_latched = false;
  for (const rosbag::MessageInstance& m : view) {
    const std::string& topic = m.getTopic();
    ++counts[topic];
    types[topic] = m.getDataType();
    const double bag_time = m.getTime().toSec();
    EXPECT_GE(bag_time, last_stamp[topic]) << topic;  // per topic, in time order
    last_stamp[topic] = bag_time;
    if (auto scan = m.instantiate<sensor_msgs::LaserScan>()) {
      EXPECT_EQ(scan->header.frame_id, "laser");
      EXPECT_DOUBLE_EQ(scan->header.stamp.toSec(), bag_time);
    } else if (auto img = m.instantiate<sensor_msgs::Image>()) {
      EXPECT_EQ(img->header.frame_id, "camera_rgb_optical_frame");
      EXPECT_DOUBLE_EQ(img->header.stamp.toSec(), bag_time);
      ++frame_parts[bag_time];
      if (topic == "/depth/image") last_depth = *img;
    } else if (auto info = m.instantiate<sensor_msgs::CameraInfo>()) {
      EXPECT_EQ(info->width, 80u);
      EXPECT_DOUBLE_EQ(info->header.stamp.toSec(), bag_time);
      ++frame_parts[bag_time];
    } else if (auto odom = m.instantiate<nav_msgs::Odometry>()) {
      EXPECT_EQ(odom->child_frame_id, "base_link");
      EXPECT_EQ(odom->header.frame_id, topic == "/odom" ? "odom" : "world");
    } else if (auto tf = m.instantiate<tf2_msgs::TFMessage>()) {
      if (topic == "/tf_static") {
        ASSERT_EQ(tf->transforms.size(), 3u);
        EXPECT_EQ(tf->transforms[1].child_frame_id, "camera_link");
        EXPECT_EQ(tf->transforms[2].header.frame_id, "camera_link");
        EXPECT_EQ(tf->transforms[2].child_frame_id, "camera_rgb_optical_frame");
        // The mount's pitch (0.2 rad down by default) is in base_link -> camera_link.
        const auto& q = tf->transforms[1].transform.rotation;
        EXPECT_NEAR(2.0 * std::asin(q.y), sim::CameraConfig().pitch, 1e-9);
        EXPECT_NEAR(tf->transforms[1].transform.translation.z, 1.0, 1e-12);
        const auto header = m.getConnectionHeader();
        static_latched = header && header->count("latching") && header->at("latching") == "1";
      } else {
        ASSERT_EQ(tf->transforms.size(), 1u);
        EXPECT_EQ(tf->transforms[0].header.frame_id, "odom");
        EXPECT_EQ(tf->transforms[0].child_frame_id, "base_link");
      }
    }
  }
  EXPECT_EQ(counts["/scan"], 20);
  EXPECT_EQ(counts["/rgb/image"], 30);
  EXPECT_EQ(counts["/depth/image"], 30);
  EXPECT_EQ(counts["/rgb/camera_info"], 30);
  EXPECT_EQ(counts["/odom"], 100);
  EXPECT_EQ(counts["/tf"], 100);
  EXPECT_EQ(counts["/ground_truth"], 100);
  EXPECT_EQ(counts["/tf_static"], 1);
  EXPECT_EQ(counts.size(), 8u);
  EXPECT_TRUE(static_latched);
  EXPECT_EQ(types["/depth/image"], "sensor_msgs/Image");
  EXPECT_EQ(types["/ground_truth"], "nav_msgs/Odometry");
  for (const auto& kv : frame_parts) EXPECT_EQ(kv.second, 3) << "frame at " << kv.first;
  // Stamps: 1 s + simulation time; the last scan at 2.0 s, the last frame at the last camera tick.
  EXPECT_NEAR(last_stamp["/scan"], 3.0, 1e-9);
  EXPECT_NEAR(last_stamp["/rgb/image"], 1.0 + rec.last_image_time, 1e-9);
  // The last depth image round-trips (16UC1 mm, row-major).
  ASSERT_EQ(last_depth.encoding, "16UC1");
  ASSERT_EQ(last_depth.data.size(), 2u * rec.last_image.depth_mm.size());
  for (size_t i = 0; i < rec.last_image.depth_mm.size(); i += 97) {
    uint16_t mm;
    std::memcpy(&mm, &last_depth.data[2 * i], 2);
    EXPECT_EQ(mm, rec.last_image.depth_mm[i]);
  }
  bag.close();
  std::remove(path.c_str());
}

TEST(SimBag, UnwritablePathIsAnError) {
  sim::World world;
  ASSERT_TRUE(sim::parseWorld(kWorld, "bagtest.yaml", &world).ok());
  sim::Simulator s;
  ASSERT_TRUE(s.init(world, sim::SimulatorConfig()).ok());
  SimBagWriter bag;
  EXPECT_FALSE(bag.open("/nonexistent_dir/x.bag", s).ok());
  bag.odometry(0.1);  // not open: ignored, no crash
  EXPECT_FALSE(bag.close().ok());
}

}  // namespace
}  // namespace bridge
}  // namespace splam_mm
