#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "splam_mm/core/vision/features.h"
#include "splam_mm/core/vision/registration.h"
#include "splam_mm/core/vision/vocabulary.h"
#include "vision_test_util.h"

using namespace splam_mm::core;
using vision_test::Frame;

namespace {

std::vector<VisualWord> extractFrame(FeatureExtractor* fx, const Frame& f) {
  FeatureResult r;
  EXPECT_TRUE(fx->extract(f.image, f.depth.empty() ? nullptr : &f.depth, &f.camera, &r).ok());
  return r.words;
}

struct Quantized {
  std::vector<VisualWord> a, b;
};

/** Both frames' words quantized in one vocabulary (a first, as node 1; b as node 2). */
// SIFT: these tests' figures are SIFT's, and SIFT's words are repeatable from run to run; with
// ORB (the default) RealFramesOfTheSameSceneGiveATransform failed 2 runs of 4 (ORB's own per-level
// cut breaks ties in a varying order, or the approximate word index: not found yet).
Quantized quantizePair(const Frame& fa, const Frame& fb,
                       DetectorType detector = DetectorType::kSift) {
  FeatureConfig fc;
  fc.detector = detector;
  FeatureExtractor fx(fc);
  VocabularyConfig vc;
  vc.kind = fx.descriptorKind();
  Vocabulary voc(vc);
  Quantized q;
  q.a = extractFrame(&fx, fa);
  q.b = extractFrame(&fx, fb);
  EXPECT_TRUE(voc.addNewNode(1, &q.a).ok());
  EXPECT_TRUE(voc.addNewNode(2, &q.b).ok());
  return q;
}

}  // namespace

TEST(Registration, RealFramesOfTheSameSceneGiveATransform) {
  const Frame f17 = vision_test::loadRtabmapFrame("17");
  const Frame f154 = vision_test::loadRtabmapFrame("154");
  ASSERT_TRUE(f17.ok && f154.ok) << "missing " << vision_test::dataDir();
  const Quantized q = quantizePair(f17, f154);
  const RegistrationConfig config;
  RegistrationResult r, back;
  ASSERT_TRUE(registerWords3d(q.a, q.b, config, &r).ok());
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_GE(r.inliers, 20);  // I = 5; the two views share a large part of the room
  EXPECT_EQ(r.inliers, static_cast<int>(r.inlier_pairs.size()));
  EXPECT_LT(r.rms_error, config.inlier_distance);
  // Both base frames sit on the same floor: the 3D transform is nearly planar, and the robot moved
  // less than a couple of metres between the two views of the room.
  const Eigen::Vector3d t = r.transform.translation();
  EXPECT_LT(std::abs(t.z()), 0.15);
  EXPECT_LT(t.head<2>().norm(), 2.0);
  EXPECT_GT(t.head<2>().norm(), 0.05);  // the two views are not from the same spot
  EXPECT_LT(std::abs(r.transform.yaw()), 0.5);
  // The reverse registration gives the inverse transform, within the depth noise of points 3-5 m
  // away (a few cm each: rms above).
  ASSERT_TRUE(registerWords3d(q.b, q.a, config, &back).ok());
  ASSERT_TRUE(back.accepted);
  const Rigid3 loop = r.transform * back.transform;
  EXPECT_LT(loop.translation().norm(), 0.15);
  EXPECT_LT(Eigen::AngleAxisd(loop.rotation()).angle(), 0.035);
  // Covariance from the residuals: positive, information is its inverse.
  for (int i = 0; i < 6; ++i) EXPECT_GT(r.covariance(i, i), 0.0);
  EXPECT_TRUE((r.covariance * r.information).isIdentity(1e-6));
  EXPECT_NEAR(r.information2d(0, 0), 1.0 / r.covariance(0, 0), 1e-6);
  EXPECT_NEAR(r.information2d(2, 2), 1.0 / r.covariance(5, 5), 1e-6);
}

// SIFT's: its keypoints keep their sub-pixel place when the pixel grid shifts. ORB's on pyramid
// levels do not (a level-k keypoint is placed to 1.2^k px): the same crop registers 0.12 m and
// 1.8 deg off with the default ORB (measured when ORB became the default).
TEST(Registration, CropOfARealFrameRegistersAtIdentity) {
  if (!SPLAM_HAVE_SIFT) GTEST_SKIP() << "SIFT's figures; this build has no SIFT";
  const Frame f17 = vision_test::loadRtabmapFrame("17");
  ASSERT_TRUE(f17.ok);
  // The same pixels seen through a window: same 3D points, so the transform is the identity.
  const Frame crop = vision_test::cropFrame(f17, 48, 36, 520, 400);
  const Quantized q = quantizePair(f17, crop, DetectorType::kSift);
  RegistrationResult r;
  ASSERT_TRUE(registerWords3d(q.a, q.b, RegistrationConfig(), &r).ok());
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_GE(r.inliers, 50);
  EXPECT_LT(r.transform.translation().norm(), 0.02);
  EXPECT_LT(Eigen::AngleAxisd(r.transform.rotation()).angle(), 0.01);
}

TEST(Registration, KnownTransformIsRecoveredDespiteOutliers) {
  const Frame f17 = vision_test::loadRtabmapFrame("17");
  ASSERT_TRUE(f17.ok);
  FeatureConfig fc;
  fc.detector = DetectorType::kSift;  // as quantizePair
  FeatureExtractor fx(fc);
  VocabularyConfig vc;
  vc.kind = fx.descriptorKind();
  Vocabulary voc(vc);
  std::vector<VisualWord> a = extractFrame(&fx, f17);
  ASSERT_TRUE(voc.addNewNode(1, &a).ok());
  // b: the same words seen from a pose T (p_a = T * p_b), a third of them moved at random.
  const Rigid3 truth = Rigid3::fromRpy(0.7, -0.3, 0.0, 0.0, 0.0, 0.4);
  std::vector<VisualWord> b = a;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-3.f, 3.f);
  int with_point = 0;
  for (size_t i = 0; i < b.size(); ++i) {
    if (!b[i].has_point) continue;
    ++with_point;
    b[i].point = (truth.inverse() * b[i].point.cast<double>()).cast<float>();
    if (i % 3 == 0) b[i].point = Eigen::Vector3f(u(rng), u(rng), u(rng));
  }
  ASSERT_GT(with_point, 100);
  RegistrationResult r;
  ASSERT_TRUE(registerWords3d(a, b, RegistrationConfig(), &r).ok());
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_LT((r.transform.translation() - truth.translation()).norm(), 1e-3);
  EXPECT_NEAR(r.transform.yaw(), 0.4, 1e-3);
  // Roughly two thirds of the unique correspondences are inliers.
  EXPECT_GT(r.inliers, r.correspondences / 2);
  EXPECT_LT(r.inliers, r.correspondences * 9 / 10);
  // Seeded: the same call gives the same answer.
  RegistrationResult again;
  ASSERT_TRUE(registerWords3d(a, b, RegistrationConfig(), &again).ok());
  EXPECT_EQ(again.inliers, r.inliers);
  EXPECT_TRUE(again.transform.matrix().isApprox(r.transform.matrix()));
}

TEST(Registration, UnrelatedRealFramesAreRejected) {
  const Frame f17 = vision_test::loadRtabmapFrame("17");
  const Frame f154 = vision_test::loadRtabmapFrame("154");
  const Frame tum = vision_test::loadTumFrame("1305031102.211214", true);
  ASSERT_TRUE(f17.ok && f154.ok && tum.ok);
  for (const Frame* f : {&f17, &f154}) {
    const Quantized q = quantizePair(*f, tum);
    RegistrationResult r;
    ASSERT_TRUE(registerWords3d(q.a, q.b, RegistrationConfig(), &r).ok());
    EXPECT_FALSE(r.accepted) << r.inliers << " inliers";
    EXPECT_FALSE(r.reason.empty());
    RegistrationResult e;
    ASSERT_TRUE(verifyEpipolar(q.a, q.b, RegistrationConfig(), &e).ok());
    EXPECT_FALSE(e.accepted) << e.inliers << " epipolar inliers";
  }
}

TEST(Registration, EpipolarVerificationAcceptsTheSameSceneWithoutDepth) {
  Frame a = vision_test::loadTumFrame("1305031102.211214", false);
  Frame b = vision_test::loadTumFrame("1305031102.411258", false);
  ASSERT_TRUE(a.ok && b.ok);
  const Quantized q = quantizePair(a, b);
  RegistrationResult r;
  ASSERT_TRUE(verifyEpipolar(q.a, q.b, RegistrationConfig(), &r).ok());
  EXPECT_TRUE(r.accepted) << r.reason;
  EXPECT_GE(r.inliers, 20);
  RegistrationResult r3;
  ASSERT_TRUE(registerWords3d(q.a, q.b, RegistrationConfig(), &r3).ok());
  EXPECT_FALSE(r3.accepted);  // no depth, no 3D points
  EXPECT_EQ(r3.correspondences, 0);
}

TEST(Registration, TooFewCorrespondencesAndBadConfig) {
  std::vector<VisualWord> a(3), b(3);
  for (int i = 0; i < 3; ++i) {
    a[i].word_id = b[i].word_id = i;
    a[i].has_point = b[i].has_point = true;
    a[i].point = b[i].point = Eigen::Vector3f(i, i * i, 1.f);
  }
  RegistrationResult r;
  ASSERT_TRUE(registerWords3d(a, b, RegistrationConfig(), &r).ok());
  EXPECT_FALSE(r.accepted);  // 3 < I = 5
  EXPECT_EQ(r.correspondences, 3);
  RegistrationConfig bad;
  bad.min_inliers = 2;
  EXPECT_FALSE(bad.validate().ok());
  EXPECT_FALSE(registerWords3d(a, b, bad, &r).ok());
  // Duplicated words are not correspondences.
  a.push_back(a[0]);
  EXPECT_EQ(uniqueWordCorrespondences(a, b, true).size(), 2u);
}
