// Integration (ROS-free): ORB features of two rendered views of the same poster, lifted to 3D with
// the registered depth, register by 3D RANSAC (a small rigid Umeyama RANSAC, then a fit on the
// inliers) to the true relative camera pose within 5 cm / 2 deg. The relative pose is worked out
// from the two robot poses and the camera mount, independently of the renderer.
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "sim_test_util.h"

namespace splam_mm {
namespace core {
namespace sim {
namespace {

struct View {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  RgbdImage image;
};

View renderAndExtract(const Pose2D& pose, cv::Ptr<cv::ORB> orb, const SimulatorConfig& config) {
  Simulator sim;
  test::initOrDie(&sim, test::wallWorld(3.0), config);
  EXPECT_TRUE(sim.teleport(pose).ok());
  View v;
  sim.renderCamera(&v.image);
  cv::Mat rgb(v.image.height, v.image.width, CV_8UC3, v.image.rgb.data()), gray;
  cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
  orb->detectAndCompute(gray, cv::noArray(), v.keypoints, v.descriptors);
  return v;
}

bool point3d(const View& v, const CameraModel& m, const cv::KeyPoint& k, cv::Point3f* p) {
  const int u = static_cast<int>(std::lround(k.pt.x)), r = static_cast<int>(std::lround(k.pt.y));
  const uint16_t mm = v.image.depth_mm[r * v.image.width + u];
  if (mm == 0) return false;
  const double d = mm / 1000.0;
  *p = cv::Point3f((k.pt.x - m.cx) * d / m.fx, (k.pt.y - m.cy) * d / m.fy, d);
  return true;
}

/** Rigid RANSAC: Umeyama on 3 random correspondences, inliers within `threshold` m; the indices
 *  of the largest consensus set. Seeded. */
std::vector<int> rigidRansac(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst, double threshold,
                             int iterations) {
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(src.cols()) - 1);
  std::vector<int> best;
  for (int it = 0; it < iterations; ++it) {
    Eigen::Matrix3d s3, d3;
    for (int k = 0; k < 3; ++k) {
      const int i = pick(rng);
      s3.col(k) = src.col(i);
      d3.col(k) = dst.col(i);
    }
    const Eigen::Matrix4d t = Eigen::umeyama(s3, d3, false);
    if (!t.allFinite()) continue;
    std::vector<int> in;
    for (int i = 0; i < src.cols(); ++i) {
      const Eigen::Vector3d p = t.block<3, 3>(0, 0) * src.col(i) + t.block<3, 1>(0, 3);
      if ((p - dst.col(i)).norm() < threshold) in.push_back(i);
    }
    if (in.size() > best.size()) best.swap(in);
  }
  return best;
}

/** Registers two views taken with `config`'s camera (its mount may be pitched: the truth below
 *  uses the full 3D mount). */
void checkTwoViews(const SimulatorConfig& config, size_t min_keypoints) {
  cv::Ptr<cv::ORB> orb = cv::ORB::create(1000);
  const Pose2D pa(0.0, 0.3, 0.05), pb(0.45, -0.25, -0.15);  // 0.71 m and 11.5 deg apart
  const View a = renderAndExtract(pa, orb, config), b = renderAndExtract(pb, orb, config);
  ASSERT_GT(a.keypoints.size(), min_keypoints);
  ASSERT_GT(b.keypoints.size(), min_keypoints);
  const CameraModel m = config.camera.model();

  cv::BFMatcher matcher(cv::NORM_HAMMING, true);
  std::vector<cv::DMatch> matches;
  matcher.match(a.descriptors, b.descriptors, matches);
  std::vector<cv::Point3f> from, to;  // points of view b mapped onto view a: X_a = T_ab X_b
  for (const cv::DMatch& mt : matches) {
    cv::Point3f pa3, pb3;
    if (point3d(a, m, a.keypoints[mt.queryIdx], &pa3) && point3d(b, m, b.keypoints[mt.trainIdx], &pb3)) {
      to.push_back(pa3);
      from.push_back(pb3);
    }
  }
  ASSERT_GT(from.size(), 30u);
  Eigen::Matrix3Xd src(3, from.size()), dst(3, from.size());
  for (size_t i = 0; i < from.size(); ++i) {
    src.col(i) = Eigen::Vector3d(from[i].x, from[i].y, from[i].z);
    dst.col(i) = Eigen::Vector3d(to[i].x, to[i].y, to[i].z);
  }
  const std::vector<int> inliers = rigidRansac(src, dst, 0.05, 500);
  ASSERT_GE(inliers.size(), 20u);
  Eigen::Matrix3Xd s_in(3, inliers.size()), d_in(3, inliers.size());
  for (size_t i = 0; i < inliers.size(); ++i) {
    s_in.col(i) = src.col(inliers[i]);
    d_in.col(i) = dst.col(inliers[i]);
  }
  const Eigen::Matrix4d est = Eigen::umeyama(s_in, d_in, false);

  // Truth: T_ab = (base_a * cam)^-1 * (base_b * cam) in the optical frames.
  const Rigid3 cam = m.local_transform;
  const Rigid3 truth = (Rigid3::fromPose2D(pa) * cam).inverse() * (Rigid3::fromPose2D(pb) * cam);
  const Eigen::Matrix4d err = truth.matrix().inverse() * est;
  const double trans_err = err.block<3, 1>(0, 3).norm();
  const double rot_err = Eigen::AngleAxisd(Eigen::Matrix3d(err.block<3, 3>(0, 0))).angle();
  std::printf("registration: %zu/%zu inliers, error %.4f m, %.3f deg\n", inliers.size(), from.size(), trans_err,
              rot_err * 180.0 / M_PI);
  EXPECT_LT(trans_err, 0.05) << "inliers " << inliers.size() << "/" << from.size();
  EXPECT_LT(rot_err * 180.0 / M_PI, 2.0);
  // The views differ enough that identity would fail the same check.
  EXPECT_GT(truth.translation().norm(), 0.5);
}

// Default (noisy) sensors: the registration must cope with the depth and colour noise.
TEST(Registration, TwoViewsOfAPosterGiveTheTrueRelativePose) {
  SimulatorConfig level;
  level.camera.pitch = 0.0;  // the whole poster (0.6..2.1 m high) in view
  checkTwoViews(level, 200);
}

TEST(Registration, TwoViewsWithThePitchedCameraGiveTheTrueRelativePose) {
  // The default mount looks 0.2 rad down: more floor, the poster's top cut off.
  ASSERT_GT(SimulatorConfig().camera.pitch, 0.1);
  checkTwoViews(SimulatorConfig(), 100);
}

}  // namespace
}  // namespace sim
}  // namespace core
}  // namespace splam_mm
