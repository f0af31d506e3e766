// Integration (ROS-free): the splam_mm pipeline (SIFT words, vocabulary, registerWordsPnp) on two
// rendered views of the same poster: the first view's 3D points against the second view's
// keypoints, without any depth in the second view, give the true relative pose of the two robot
// bases within 5 cm / 2 deg; the truth comes from the two teleport poses alone.
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "sim_test_util.h"
#include "splam_mm/core/vision/features.h"
#include "splam_mm/core/vision/registration.h"
#include "splam_mm/core/vision/vocabulary.h"

namespace splam_mm {
namespace core {
namespace sim {
namespace {

std::vector<VisualWord> renderWords(const Pose2D& pose, const SimulatorConfig& config,
                                    FeatureExtractor* fx, CameraModel* camera) {
  Simulator sim;
  test::initOrDie(&sim, test::wallWorld(3.0), config);
  EXPECT_TRUE(sim.teleport(pose).ok());
  RgbdImage img;
  sim.renderCamera(&img);
  ImageU8 bgr;
  bgr.width = img.width;
  bgr.height = img.height;
  bgr.channels = 3;
  bgr.data.resize(img.rgb.size());
  for (size_t k = 0; k + 2 < img.rgb.size(); k += 3) {
    bgr.data[k] = img.rgb[k + 2];
    bgr.data[k + 1] = img.rgb[k + 1];
    bgr.data[k + 2] = img.rgb[k];
  }
  DepthImage depth;
  depth.width = img.width;
  depth.height = img.height;
  for (uint16_t mm : img.depth_mm) depth.meters.push_back(mm * 0.001f);
  *camera = sim.cameraModel();
  FeatureResult r;
  EXPECT_TRUE(fx->extract(bgr, &depth, camera, &r).ok());
  return r.words;
}

void checkPnp(const SimulatorConfig& config) {
  const Pose2D pa(0.0, 0.3, 0.05), pb(0.45, -0.25, -0.15);  // 0.71 m and 11.5 deg apart
  // SIFT's figures (0.03 m, 0.7 deg). ORB, the default, places keypoints of pyramid level k to
  // 1.2^k px: 0.06-0.46 m and 1-10 deg here, stock or tuned (measured when ORB became the
  // default); the engine refines visual loop closures by ICP (refine_loop_closures).
  if (!SPLAM_HAVE_SIFT) GTEST_SKIP() << "SIFT's figures; this build has no SIFT";
  FeatureConfig fc;
  fc.detector = DetectorType::kSift;
  FeatureExtractor fx(fc);
  VocabularyConfig vc;
  vc.kind = fx.descriptorKind();
  Vocabulary voc(vc);
  CameraModel ca, cb;
  std::vector<VisualWord> a = renderWords(pa, config, &fx, &ca);
  std::vector<VisualWord> b = renderWords(pb, config, &fx, &cb);
  ASSERT_TRUE(voc.addNewNode(1, &a).ok());
  ASSERT_TRUE(voc.addNewNode(2, &b).ok());
  for (VisualWord& w : b) w.has_point = false;  // the query view's depth is not used
  RegistrationConfig rc;
  rc.estimation = EstimationType::kPnp;
  RegistrationResult r;
  ASSERT_TRUE(registerWordsPnp(a, b, cb, rc, &r).ok());
  ASSERT_TRUE(r.accepted) << r.reason;
  // Truth: the pose of base b in base a (p_a = T * p_b), from the teleport poses.
  const Rigid3 truth = Rigid3::fromPose2D(pa).inverse() * Rigid3::fromPose2D(pb);
  const Rigid3 err = truth.inverse() * r.transform;
  const double rot_deg = Eigen::AngleAxisd(err.rotation()).angle() * 180.0 / M_PI;
  std::printf("pnp: %d/%d inliers, rms %.2f px, error %.4f m, %.3f deg\n", r.inliers,
              r.correspondences, r.rms_error, err.translation().norm(), rot_deg);
  EXPECT_GE(r.inliers, 20);
  EXPECT_LT(err.translation().norm(), 0.05);
  EXPECT_LT(rot_deg, 2.0);
  EXPECT_GT(truth.translation().norm(), 0.5);  // identity would fail the same check
}

TEST(RegistrationPnp, TwoViewsOfAPosterGiveTheTrueRelativePose) {
  SimulatorConfig level;
  level.camera.pitch = 0.0;
  checkPnp(level);
}

TEST(RegistrationPnp, TwoViewsWithThePitchedCameraGiveTheTrueRelativePose) {
  checkPnp(SimulatorConfig());  // default noisy sensors, 0.2 rad pitch
}

}  // namespace
}  // namespace sim
}  // namespace core
}  // namespace splam_mm
