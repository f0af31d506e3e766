#include "splam_mm/bridge/sim_bag_writer.h"

#include <boost/make_shared.hpp>
#include <rosbag/bag.h>
#include <tf2_msgs/TFMessage.h>

#include "splam_mm/bridge/sim_conversions.h"

namespace splam_mm {
namespace bridge {
namespace sim = core::sim;

SimBagWriter::SimBagWriter() = default;
SimBagWriter::~SimBagWriter() {
  if (bag_) close();
}

core::Status SimBagWriter::open(const std::string& path, const sim::Simulator& s, const SimBagFrames& frames) {
  sim_ = &s;
  frames_ = frames;
  error_.clear();
  bag_ = std::make_unique<rosbag::Bag>();
  try {
    bag_->open(path, rosbag::bagmode::Write);
    const sim::SimulatorConfig& c = s.config();
    const ros::Time t(frames_.start_time);
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(toTransformMsg(core::Rigid3::fromRpy(c.laser.x, c.laser.y, c.laser.z, 0, 0, c.laser.yaw),
                                           t, frames_.base, frames_.laser));
    tf.transforms.push_back(toTransformMsg(c.camera.mount(), t, frames_.base, frames_.camera_link));
    tf.transforms.push_back(toTransformMsg(sim::CameraConfig::opticalInLink(), t, frames_.camera_link, frames_.camera));
    // Latched, as tf2_ros' static broadcaster: rosbag play re-publishes it latched. A given
    // connection header replaces rosbag's own, so it carries the type fields too.
    auto header = boost::make_shared<ros::M_string>();
    (*header)["topic"] = "/tf_static";
    (*header)["type"] = ros::message_traits::datatype<tf2_msgs::TFMessage>();
    (*header)["md5sum"] = ros::message_traits::md5sum<tf2_msgs::TFMessage>();
    (*header)["message_definition"] = ros::message_traits::definition<tf2_msgs::TFMessage>();
    (*header)["callerid"] = "/splam_sim_record";
    (*header)["latching"] = "1";
    bag_->write("/tf_static", t, tf, header);
  } catch (const rosbag::BagException& e) {
    bag_.reset();
    return core::Status(core::StatusCode::kIoError, "cannot write bag " + path + ": " + e.what());
  }
  return core::Status::Ok();
}

void SimBagWriter::odometry(double time) {
  if (!bag_) return;
  const ros::Time t(frames_.start_time + time);
  double v = 0.0, w = 0.0;
  sim_->odometryVelocity(&v, &w);
  try {
    const nav_msgs::Odometry odom = toOdometryMsg(sim_->odometry(), v, w, t, frames_.odom, frames_.base);
    bag_->write("/odom", t, odom);
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(toTransformMsg(core::Rigid3::fromPose2D(sim_->odometry()), t, frames_.odom, frames_.base));
    bag_->write("/tf", t, tf);
    bag_->write("/ground_truth", t, toOdometryMsg(sim_->groundTruth(), sim_->trueLinearVelocity(),
                                                  sim_->trueAngularVelocity(), t, frames_.world, frames_.base));
  } catch (const rosbag::BagException& e) {
    error_ = e.what();
  }
}

void SimBagWriter::scan(double time, const sim::LaserScanData& scan) {
  if (!bag_) return;
  const ros::Time t(frames_.start_time + time);
  try {
    bag_->write("/scan", t, toScanMsg(scan, sim_->config().laser.rate, t, frames_.laser));
  } catch (const rosbag::BagException& e) {
    error_ = e.what();
  }
}

void SimBagWriter::frame(double time, const sim::RgbdImage& image) {
  if (!bag_) return;
  const ros::Time t(frames_.start_time + time);
  try {
    bag_->write("/rgb/image", t, toRgbMsg(image, t, frames_.camera));
    bag_->write("/depth/image", t, toDepthMsg(image, t, frames_.camera));
    bag_->write("/rgb/camera_info", t, toCameraInfo(sim_->cameraModel(), t, frames_.camera));
  } catch (const rosbag::BagException& e) {
    error_ = e.what();
  }
}

core::Status SimBagWriter::close() {
  if (!bag_) return core::Status(core::StatusCode::kInvalidArgument, "bag not open");
  try {
    bag_->close();
  } catch (const rosbag::BagException& e) {
    if (error_.empty()) error_ = e.what();
  }
  bag_.reset();
  if (!error_.empty()) return core::Status(core::StatusCode::kIoError, "writing the bag: " + error_);
  return core::Status::Ok();
}

}  // namespace bridge
}  // namespace splam_mm
